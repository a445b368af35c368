// Decides when a tracked point (a finger on the touch plane, a face or marker held in front of the
// film) has been held still long enough to be taken as a calibration sample, tolerating sensor
// jitter and short drop-outs. Shared by the touch and tracker procedures.
#pragma once

#include <optional>

#include "fog/core/geometry.hpp"
#include "fog/core/time.hpp"

namespace fog::calibration {

struct HoldOptions {
  double hold_s = 1.0;           // the point must stay still this long to be taken
  double still_radius_m = 0.02;  // largest distance from the running mean that still counts as still:
                                 // the LMS200's ~5 mm noise (3 sigma) plus finger tremor
  double dropout_s = 0.15;       // a gap without any sample shorter than this does not break the hold
  int min_samples = 5;           // fewer samples than this in hold_s never count as held
};

struct HeldPoint {
  Vec3 mean_m = Vec3::Zero();  // mean of the samples of the hold
  double spread_m = 0;         // RMS distance of those samples to their mean
  int samples = 0;
};

// Feed one observation per sensor frame (nullopt when there is none). Not thread-safe.
class HoldDetector {
 public:
  explicit HoldDetector(HoldOptions options = {}) : options_(options) {}
  // Returns the held point once it has been still for hold_s (then starts over).
  std::optional<HeldPoint> update(Time t, const std::optional<Vec3>& point);
  void reset();
  double progress(Time t) const;  // 0..1 of the hold time reached, 0 when not holding
  bool holding() const { return count_ > 0; }
  Vec3 mean() const { return count_ > 0 ? Vec3(sum_ / count_) : Vec3(Vec3::Zero()); }
  double spread_m() const;  // RMS distance of the samples to their mean

 private:
  HoldOptions options_;
  Time start_{};
  Time last_seen_{};
  Vec3 sum_ = Vec3::Zero();
  double sum_sq_ = 0;
  int count_ = 0;
};

}  // namespace fog::calibration
