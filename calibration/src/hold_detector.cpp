#include "fog/calibration/hold_detector.hpp"

#include <algorithm>
#include <cmath>

namespace fog::calibration {

void HoldDetector::reset() {
  sum_ = Vec3::Zero();
  sum_sq_ = 0;
  count_ = 0;
}

double HoldDetector::spread_m() const {
  if (count_ == 0) return 0;
  const Vec3 m = mean();
  return std::sqrt(std::max(sum_sq_ / count_ - m.squaredNorm(), 0.0));
}

double HoldDetector::progress(Time t) const {
  if (count_ == 0) return 0;
  return std::clamp(to_seconds(t - start_) / options_.hold_s, 0.0, 1.0);
}

std::optional<HeldPoint> HoldDetector::update(Time t, const std::optional<Vec3>& point) {
  if (!point) {
    if (count_ > 0 && to_seconds(t - last_seen_) > options_.dropout_s) reset();
    return std::nullopt;
  }
  // A jump away from where the point was being held starts a new hold there.
  if (count_ > 0 &&
      ((*point - mean()).norm() > options_.still_radius_m || to_seconds(t - last_seen_) > options_.dropout_s)) {
    reset();
  }
  if (count_ == 0) start_ = t;
  last_seen_ = t;
  sum_ += *point;
  sum_sq_ += point->squaredNorm();
  ++count_;
  if (count_ >= options_.min_samples && to_seconds(t - start_) >= options_.hold_s) {
    const HeldPoint held{mean(), spread_m(), count_};
    reset();
    return held;
  }
  return std::nullopt;
}

}  // namespace fog::calibration
