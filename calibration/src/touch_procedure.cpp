#include "fog/calibration/touch_procedure.hpp"

#include <chrono>
#include <cmath>
#include <ctime>
#include <limits>

#include <fmt/format.h>

#include "fog/core/strings.hpp"

namespace fog::calibration {

const char* to_string(TouchStep step) {
  switch (step) {
    case TouchStep::kAwaitTouch:
      return "await-touch";
    case TouchStep::kHolding:
      return "holding";
    case TouchStep::kAwaitLift:
      return "await-lift";
    case TouchStep::kDone:
      return "done";
    case TouchStep::kAborted:
      return "aborted";
  }
  return "?";
}

Result<std::vector<Vec2>> make_targets(const TargetGrid& grid, double film_width_m, double film_height_m) {
  if (grid.columns < 2 || grid.rows < 2) {
    return Error(
        fmt::format("target grid {}x{}: needs at least 2 columns and 2 rows (4 targets)", grid.columns, grid.rows));
  }
  if (!(grid.first_fraction >= 0 && grid.first_fraction < grid.last_fraction && grid.last_fraction <= 1)) {
    return Error(fmt::format("target grid: fractions {} .. {} must satisfy 0 <= first < last <= 1", grid.first_fraction,
                             grid.last_fraction));
  }
  if (!(film_width_m > 0) || !(film_height_m > 0)) return Error("target grid: the film size must be positive");
  std::vector<Vec2> out;
  for (int r = 0; r < grid.rows; ++r) {
    const double v = grid.first_fraction + (grid.last_fraction - grid.first_fraction) * r / (grid.rows - 1);
    for (int c = 0; c < grid.columns; ++c) {
      const double u = grid.first_fraction + (grid.last_fraction - grid.first_fraction) * c / (grid.columns - 1);
      // Normalised (u, v) from the top-left seen from the front -> S (origin centre, +y up).
      out.emplace_back((u - 0.5) * film_width_m, (0.5 - v) * film_height_m);
    }
  }
  return out;
}

Result<TargetGrid> parse_grid(const std::string& text) {
  const auto x = text.find_first_of("xX");
  TargetGrid g;
  try {
    if (x == std::string::npos) throw std::invalid_argument("no x");
    size_t used = 0;
    g.columns = std::stoi(text.substr(0, x), &used);
    if (used != x) throw std::invalid_argument("columns");
    const std::string rows = text.substr(x + 1);
    g.rows = std::stoi(rows, &used);
    if (used != rows.size()) throw std::invalid_argument("rows");
  } catch (const std::exception&) {
    return Error("target grid '" + text + "': expected COLUMNSxROWS, e.g. 3x3");
  }
  if (g.columns < 2 || g.rows < 2 || g.columns > 20 || g.rows > 20) {
    return Error("target grid '" + text + "': columns and rows must be 2..20");
  }
  return g;
}

TouchProcedure::TouchProcedure(std::vector<Vec2> targets_m, const Mat3& initial_guess, TouchProcedureOptions options)
    : targets_(std::move(targets_m)),
      initial_guess_(initial_guess),
      guess_(initial_guess),
      options_(options),
      hold_(options.hold) {
  if (targets_.empty()) step_ = TouchStep::kDone;
}

Vec2 TouchProcedure::expected_scan_m(size_t i) const { return apply_homography(guess_.inverse(), targets_.at(i)); }

void TouchProcedure::update(Time t, const std::vector<Vec2>& contacts_scan_m) {
  last_update_ = t;
  if (step_ == TouchStep::kDone || step_ == TouchStep::kAborted) {
    cursor_.reset();
    return;
  }
  // The target the contacts are judged against: the awaited one, or, while waiting for the lift,
  // the one just taken.
  const size_t ref = step_ == TouchStep::kAwaitLift ? lift_target_ : current();
  const Vec2 target = targets_[ref];
  std::optional<Vec2> nearest_scan;
  double nearest = std::numeric_limits<double>::infinity();
  int near_count = 0;
  for (const auto& c : contacts_scan_m) {
    const Vec2 on_film = apply_homography(guess_, c);
    const double d = (on_film - target).norm();
    if (!std::isfinite(d)) continue;
    if (d < options_.capture_radius_m) ++near_count;
    if (d < nearest) {
      nearest = d;
      nearest_scan = c;
    }
  }
  cursor_.reset();
  if (nearest_scan) cursor_ = apply_homography(guess_, *nearest_scan);

  if (step_ == TouchStep::kAwaitLift) {
    if (near_count > 0) {
      last_near_ = t;
    } else if (to_seconds(t - last_near_) >= options_.lift_s) {
      step_ = TouchStep::kAwaitTouch;
    }
    return;
  }
  // Two contacts on one target is ambiguous (a second finger of the hand): hold neither.
  std::optional<Vec3> sample;
  if (near_count == 1) sample = Vec3(nearest_scan->x(), nearest_scan->y(), 0.0);
  if (near_count > 1) hold_.reset();
  const auto held = hold_.update(t, sample);
  step_ = hold_.holding() ? TouchStep::kHolding : TouchStep::kAwaitTouch;
  if (held) {
    take(*held);
    last_near_ = t;
  }
}

void TouchProcedure::take(const HeldPoint& held) {
  TakenTarget tt;
  tt.index = current();
  tt.film_m = targets_[tt.index];
  tt.scan_m = held.mean_m.head<2>();
  tt.spread_m = held.spread_m;
  tt.samples = held.samples;
  taken_.push_back(tt);
  lift_target_ = tt.index;
  step_ = taken_.size() == targets_.size() ? TouchStep::kDone : TouchStep::kAwaitLift;
  if (options_.refine_guess_after >= 4 && static_cast<int>(taken_.size()) >= options_.refine_guess_after &&
      step_ != TouchStep::kDone) {
    if (auto f = fit(); f.ok()) guess_ = f->h;
  }
}

void TouchProcedure::undo() {
  if (taken_.empty() || step_ == TouchStep::kAborted) return;
  last_near_ = last_update_;
  taken_.pop_back();
  hold_.reset();
  guess_ = initial_guess_;
  if (options_.refine_guess_after >= 4 && static_cast<int>(taken_.size()) >= options_.refine_guess_after) {
    if (auto f = fit(); f.ok()) guess_ = f->h;
  }
  // The finger is probably still on the target just undone: wait for it to leave first.
  step_ = TouchStep::kAwaitLift;
  lift_target_ = current();
}

void TouchProcedure::abort() {
  step_ = TouchStep::kAborted;
  hold_.reset();
}

void TouchProcedure::restart() {
  taken_.clear();
  hold_.reset();
  guess_ = initial_guess_;
  cursor_.reset();
  step_ = targets_.empty() ? TouchStep::kDone : TouchStep::kAwaitTouch;
}

std::string TouchProcedure::status_line(Time t) const {
  const size_t n = targets_.size();
  switch (step_) {
    case TouchStep::kDone:
      return fmt::format("all {} targets taken", n);
    case TouchStep::kAborted:
      return "aborted";
    case TouchStep::kAwaitLift:
      return fmt::format("target {}/{} taken: lift the finger", taken_.size(), n);
    case TouchStep::kAwaitTouch:
    case TouchStep::kHolding: {
      const Vec2 p = targets_[current()];
      if (step_ == TouchStep::kHolding) {
        return fmt::format("target {}/{} at ({:.2f}, {:.2f}) m: hold still {:.0f} %", current() + 1, n, p.x(), p.y(),
                           100 * hold_.progress(t));
      }
      return fmt::format("target {}/{} at ({:.2f}, {:.2f}) m: touch it", current() + 1, n, p.x(), p.y());
    }
  }
  return {};
}

Result<HomographyFit> TouchProcedure::fit() const {
  std::vector<Vec2> src, dst;
  for (const auto& t : taken_) {
    src.push_back(t.scan_m);
    dst.push_back(t.film_m);
  }
  return fit_homography(src, dst, options_.fit);
}

touch::TouchCalibration make_touch_calibration(const HomographyFit& fit, const std::string& scanner,
                                               double film_width_m, double film_height_m) {
  touch::TouchCalibration cal;
  cal.scan_to_screen = fit.h;
  cal.scanner = scanner;
  cal.film_size_m = {film_width_m, film_height_m};
  cal.rms_residual_m = fit.rms_m;
  cal.max_residual_m = fit.max_inlier_m;
  cal.points = static_cast<int>(fit.residual_m.size() - fit.rejected.size());
  const std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  cal.created_utc = buf;
  return cal;
}

std::string format_touch_report(const std::vector<TakenTarget>& taken, const HomographyFit& fit) {
  std::string out;
  for (size_t i = 0; i < taken.size() && i < fit.residual_m.size(); ++i) {
    const auto& t = taken[i];
    out += fmt::format(
        "target {} film ({:+.3f}, {:+.3f}) m  scan ({:+.3f}, {:+.3f}) m  jitter {:.1f} mm  "
        "residual {:.1f} mm{}\n",
        t.index + 1, t.film_m.x(), t.film_m.y(), t.scan_m.x(), t.scan_m.y(), t.spread_m * 1e3, fit.residual_m[i] * 1e3,
        fit.inlier[i] ? "" : "  REJECTED");
  }
  out += fmt::format("{} of {} targets used, max residual {:.1f} mm\n", taken.size() - fit.rejected.size(),
                     taken.size(), fit.max_inlier_m * 1e3);
  out += fmt::format("rms_mm {:.2f}\n", fit.rms_m * 1e3);
  return out;
}

}  // namespace fog::calibration
