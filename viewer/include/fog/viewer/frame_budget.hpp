// The frame-deadline point budget: picks the points each view may draw from the measured frame
// times, so a heavy model on a slow machine costs detail, not frame rate (the LOD selection still
// spends the budget nearest and largest-on-screen first; meshes are always drawn in full). A
// dead band around the target and a low-passed frame time keep the budget from pumping.
// Pure arithmetic, no GL; not thread-safe (one per frame loop).
#pragma once

#include <cstddef>

namespace fog::viewer {

struct FrameBudgetOptions {
  double target_frame_ms = 40.0;      // the frame time to hold (1000 / target fps)
  size_t initial_points = 1'000'000;  // per view, before the first measurement
  size_t min_points = 20'000;         // never below (the model must stay recognisable)
  size_t max_points = 50'000'000;     // never above
  double dead_band = 0.07;            // frame times within +-7 % of the target leave the budget alone
  double smoothing = 0.35;            // weight of the newest frame in the low-passed frame time
  double max_shrink = 0.5;            // one frame cuts the budget by at most half...
  double max_grow = 1.15;             // ...and raises it by at most 15 % (slower up than down)
  size_t settle_frames = 2;           // frames after a change before the next one is judged
};

class FrameBudget {
 public:
  explicit FrameBudget(FrameBudgetOptions options = {});
  // Feeds one frame: its time (ms, start to swap) and the points drawn per view with the budget
  // then in force (the most over the views). Returns the budget for the next frame.
  size_t update(double frame_ms, size_t points_drawn_per_view);
  size_t budget() const { return budget_; }
  double smoothed_frame_ms() const { return smoothed_ms_; }
  const FrameBudgetOptions& options() const { return options_; }

 private:
  FrameBudgetOptions options_;
  size_t budget_;
  double smoothed_ms_ = 0;
  size_t since_change_ = 0;
  bool first_ = true;
};

}  // namespace fog::viewer
