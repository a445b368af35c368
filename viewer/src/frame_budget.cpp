#include "fog/viewer/frame_budget.hpp"

#include <algorithm>
#include <cmath>

namespace fog::viewer {

FrameBudget::FrameBudget(FrameBudgetOptions options)
    : options_(options), budget_(std::clamp(options.initial_points, options.min_points, options.max_points)) {}

size_t FrameBudget::update(double frame_ms, size_t points_drawn) {
  if (!(frame_ms > 0) || !std::isfinite(frame_ms)) return budget_;
  smoothed_ms_ = first_ ? frame_ms : (1 - options_.smoothing) * smoothed_ms_ + options_.smoothing * frame_ms;
  first_ = false;
  if (++since_change_ <= options_.settle_frames) return budget_;
  const double target = options_.target_frame_ms;
  const double ratio = smoothed_ms_ / target;
  double scale = 1.0;
  if (ratio > 1 + options_.dead_band) {
    // Points cost roughly in proportion; the fixed part of the frame makes this an under-cut, so
    // the budget approaches the target from above over a few frames instead of overshooting.
    scale = std::max(options_.max_shrink, 1.0 / ratio);
  } else if (ratio < 1 - options_.dead_band) {
    // Only grow when the budget is what limits the view: a scene with fewer points than the
    // budget is drawn in full already.
    if (points_drawn + points_drawn / 8 < budget_) return budget_;
    scale = std::min(options_.max_grow, 1.0 / ratio);
  } else {
    return budget_;
  }
  const double next = std::clamp(double(budget_) * scale, double(options_.min_points), double(options_.max_points));
  if (static_cast<size_t>(next) != budget_) {
    budget_ = static_cast<size_t>(next);
    since_change_ = 0;
    // The low-passed time still holds the old budget's frames: start it from the time the new
    // budget is expected to take.
    smoothed_ms_ *= scale;
  }
  return budget_;
}

}  // namespace fog::viewer
