// The tracker calibration procedure as a headless state machine: the operator holds the tracked
// target (face or marker) still at known points in front of the film, one after the other; each is
// taken after a hold, the next awaited once the target has moved away; then a rigid (or similarity)
// fit gives the tracker -> S transform written as the tracking module's calibration file. Live
// samples and recorded ones drive the same machine.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fog/calibration/hold_detector.hpp"
#include "fog/calibration/rigid.hpp"
#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/time.hpp"
#include "fog/tracking/tracker_calibration.hpp"

namespace fog::calibration {

// The film's corners (top-left, top-right, bottom-right, bottom-left as seen from the front) and
// its centre, at `distance_m` in front of the film (S metres; negative = behind it).
std::vector<Vec3> film_points(double film_width_m, double film_height_m, double distance_m);

struct TrackerProcedureOptions {
  HoldOptions hold{.hold_s = 1.0, .still_radius_m = 0.03, .dropout_s = 0.3, .min_samples = 5};
  // After a point is taken, the target must move this far from it before the next hold starts
  // (so one long hold is not taken for two points).
  double move_away_m = 0.15;
  RigidOptions fit;  // rigid by default; with_scale for a similarity
};

enum class TrackerStep { kAwaitHold, kHolding, kAwaitMove, kDone, kAborted };
const char* to_string(TrackerStep step);

struct TakenPoint {
  size_t index = 0;
  Vec3 screen_m;   // the known point in S
  Vec3 tracker_m;  // mean tracked position during the hold, tracker frame
  double spread_m = 0;
  int samples = 0;
};

// Not thread-safe: one thread feeds samples and calls the commands.
class TrackerProcedure {
 public:
  TrackerProcedure(std::vector<Vec3> points_screen_m, TrackerProcedureOptions options = {});
  // One tracked position (tracker frame, metres) at time `t`; nullopt when tracking is lost.
  void update(Time t, const std::optional<Vec3>& position_tracker_m);
  void undo();
  void abort();
  void restart();
  TrackerStep step() const { return step_; }
  size_t current() const { return taken_.size(); }
  const std::vector<Vec3>& points() const { return points_; }
  const std::vector<TakenPoint>& taken() const { return taken_; }
  double hold_progress(Time t) const { return hold_.progress(t); }
  std::string status_line(Time t) const;
  // The fit of the points taken so far (at least 3, not collinear).
  Result<RigidFit> fit() const;

 private:
  std::vector<Vec3> points_;
  TrackerProcedureOptions options_;
  HoldDetector hold_;
  std::vector<TakenPoint> taken_;
  TrackerStep step_ = TrackerStep::kAwaitHold;
  Vec3 move_from_ = Vec3::Zero();
};

// The tracking module's calibration record for a fit.
tracking::TrackerCalibration make_tracker_calibration(const RigidFit& fit, int samples, const std::string& installation,
                                                      const std::string& source, const std::string& tracker);
// One line per point (residual in mm), then the last line "rms_mm <value>".
std::string format_tracker_report(const std::vector<TakenPoint>& taken, const RigidFit& fit);

}  // namespace fog::calibration
