#include "fog/calibration/tracker_procedure.hpp"

#include <fmt/format.h>

namespace fog::calibration {

const char* to_string(TrackerStep step) {
  switch (step) {
    case TrackerStep::kAwaitHold:
      return "await-hold";
    case TrackerStep::kHolding:
      return "holding";
    case TrackerStep::kAwaitMove:
      return "await-move";
    case TrackerStep::kDone:
      return "done";
    case TrackerStep::kAborted:
      return "aborted";
  }
  return "?";
}

std::vector<Vec3> film_points(double w, double h, double d) {
  return {{-w / 2, h / 2, d}, {w / 2, h / 2, d}, {w / 2, -h / 2, d}, {-w / 2, -h / 2, d}, {0, 0, d}};
}

TrackerProcedure::TrackerProcedure(std::vector<Vec3> points_screen_m, TrackerProcedureOptions options)
    : points_(std::move(points_screen_m)), options_(options), hold_(options.hold) {
  if (points_.empty()) step_ = TrackerStep::kDone;
}

void TrackerProcedure::update(Time t, const std::optional<Vec3>& p) {
  if (step_ == TrackerStep::kDone || step_ == TrackerStep::kAborted) return;
  if (step_ == TrackerStep::kAwaitMove) {
    if (p && (*p - move_from_).norm() < options_.move_away_m) return;
    if (!p) return;  // lost tracking does not count as having moved on
    step_ = TrackerStep::kAwaitHold;
  }
  const auto held = hold_.update(t, p);
  step_ = hold_.holding() ? TrackerStep::kHolding : TrackerStep::kAwaitHold;
  if (!held) return;
  TakenPoint tp;
  tp.index = current();
  tp.screen_m = points_[tp.index];
  tp.tracker_m = held->mean_m;
  tp.spread_m = held->spread_m;
  tp.samples = held->samples;
  taken_.push_back(tp);
  move_from_ = held->mean_m;
  step_ = taken_.size() == points_.size() ? TrackerStep::kDone : TrackerStep::kAwaitMove;
}

void TrackerProcedure::undo() {
  if (taken_.empty() || step_ == TrackerStep::kAborted) return;
  move_from_ = taken_.back().tracker_m;
  taken_.pop_back();
  hold_.reset();
  step_ = TrackerStep::kAwaitMove;
}

void TrackerProcedure::abort() {
  step_ = TrackerStep::kAborted;
  hold_.reset();
}

void TrackerProcedure::restart() {
  taken_.clear();
  hold_.reset();
  step_ = points_.empty() ? TrackerStep::kDone : TrackerStep::kAwaitHold;
}

std::string TrackerProcedure::status_line(Time t) const {
  const size_t n = points_.size();
  switch (step_) {
    case TrackerStep::kDone:
      return fmt::format("all {} points taken", n);
    case TrackerStep::kAborted:
      return "aborted";
    case TrackerStep::kAwaitMove:
      return fmt::format("point {}/{} taken: move to the next one", taken_.size(), n);
    case TrackerStep::kAwaitHold:
    case TrackerStep::kHolding: {
      const Vec3 p = points_[current()];
      return fmt::format("point {}/{} at ({:.2f}, {:.2f}, {:.2f}) m: hold still{}", current() + 1, n, p.x(), p.y(),
                         p.z(),
                         step_ == TrackerStep::kHolding ? fmt::format(" {:.0f} %", 100 * hold_.progress(t)) : "");
    }
  }
  return {};
}

Result<RigidFit> TrackerProcedure::fit() const {
  std::vector<Vec3> src, dst;
  for (const auto& t : taken_) {
    src.push_back(t.tracker_m);
    dst.push_back(t.screen_m);
  }
  return fit_rigid(src, dst, options_.fit);
}

tracking::TrackerCalibration make_tracker_calibration(const RigidFit& fit, int samples, const std::string& installation,
                                                      const std::string& source, const std::string& tracker) {
  tracking::TrackerCalibration cal;
  cal.kind =
      fit.scale == 1.0 ? tracking::TrackerCalibration::Kind::kRigid : tracking::TrackerCalibration::Kind::kSimilarity;
  cal.tracker_to_screen = fit.matrix();
  cal.residual_rms_m = fit.rms_m;
  cal.residual_max_m = fit.max_m;
  cal.sample_count = samples;
  cal.made_for_installation = installation;
  cal.made_for_source = source;
  cal.made_for_tracker = tracker;
  return cal;
}

std::string format_tracker_report(const std::vector<TakenPoint>& taken, const RigidFit& fit) {
  std::string out;
  for (size_t i = 0; i < taken.size() && i < fit.residual_m.size(); ++i) {
    const auto& t = taken[i];
    out += fmt::format(
        "point {} screen ({:+.3f}, {:+.3f}, {:+.3f}) m  tracker ({:+.3f}, {:+.3f}, {:+.3f}) m  "
        "jitter {:.1f} mm  residual {:.1f} mm\n",
        t.index + 1, t.screen_m.x(), t.screen_m.y(), t.screen_m.z(), t.tracker_m.x(), t.tracker_m.y(), t.tracker_m.z(),
        t.spread_m * 1e3, fit.residual_m[i] * 1e3);
  }
  out += fmt::format("scale {:.4f}, max residual {:.1f} mm\n", fit.scale, fit.max_m * 1e3);
  out += fmt::format("rms_mm {:.2f}\n", fit.rms_m * 1e3);
  return out;
}

}  // namespace fog::calibration
