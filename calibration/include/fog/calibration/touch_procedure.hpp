// The touch calibration procedure as a headless state machine: targets shown one by one on the
// film, a target taken once a single contact has held still on it (robust to jitter and to a second
// hand), the next awaited only after the contact lifted; undo, abort, restart; then the
// scan-plane -> film homography fit and the touch calibration file. The window and the headless
// command drive the same machine.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fog/calibration/hold_detector.hpp"
#include "fog/calibration/homography.hpp"
#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/time.hpp"
#include "fog/touch/touch_calibration.hpp"

namespace fog::calibration {

struct TargetGrid {
  int columns = 3;
  int rows = 3;
  double first_fraction = 0.1;  // first column/row at this fraction of the film's width/height
  double last_fraction = 0.9;   // last column/row
};

// Target positions in S (metres), row by row from the top-left as seen from the front.
// Needs columns, rows >= 2 (4 targets minimum) and 0 <= first < last <= 1; error otherwise.
Result<std::vector<Vec2>> make_targets(const TargetGrid& grid, double film_width_m, double film_height_m);
// Parses "COLSxROWS" ("3x3", "4x3").
Result<TargetGrid> parse_grid(const std::string& text);

struct TouchProcedureOptions {
  HoldOptions hold;     // when a contact counts as held on a target
  double lift_s = 0.3;  // no contact near the last target for this long = lifted
  // Contacts farther than this from the awaited target (mapped by the current guess) are another
  // hand, an arm or a wrong touch: ignored. Generous, since the initial guess (the placement) may
  // be several centimetres off.
  double capture_radius_m = 0.25;
  // Once this many targets are taken, the guess becomes a homography fit of them (so the preview
  // cursor follows the finger better than the placement does). 0 = keep the initial guess.
  int refine_guess_after = 4;
  HomographyOptions fit;  // the final fit
};

enum class TouchStep {
  kAwaitTouch,  // waiting for a contact on the current target
  kHolding,     // a contact is on it; hold_progress() rises
  kAwaitLift,   // taken; waiting for the finger to leave
  kDone,        // every target taken
  kAborted,
};
const char* to_string(TouchStep step);

struct TakenTarget {
  size_t index = 0;     // into targets()
  Vec2 film_m;          // the target, S metres
  Vec2 scan_m;          // mean contact centroid during the hold, scanner frame metres
  double spread_m = 0;  // RMS jitter of the contact during the hold
  int samples = 0;
};

// Not thread-safe: one thread feeds scans and calls the commands (the window's or the headless
// loop's thread).
class TouchProcedure {
 public:
  // `initial_guess` maps scanner (x, y, 1) to S (x, y, 1): the installation's placement.
  TouchProcedure(std::vector<Vec2> targets_m, const Mat3& initial_guess, TouchProcedureOptions options = {});

  // One scan's touch contacts (scan-plane centroids, scanner frame, metres) at scan time `t`.
  void update(Time t, const std::vector<Vec2>& contacts_scan_m);

  // Operator commands. undo(): forgets the last taken target and awaits it again (after a lift).
  void undo();
  void abort();
  void restart();

  TouchStep step() const { return step_; }
  size_t current() const { return taken_.size(); }  // index of the awaited target
  const std::vector<Vec2>& targets() const { return targets_; }
  const std::vector<TakenTarget>& taken() const { return taken_; }
  double hold_progress(Time t) const { return hold_.progress(t); }
  // Where the contact nearest the awaited target lands on the film under the current guess
  // (the preview's cursor); nullopt without a contact.
  std::optional<Vec2> cursor_m() const { return cursor_; }
  const Mat3& guess() const { return guess_; }
  // Where the operator should touch on the scan plane for target i, under the current guess.
  Vec2 expected_scan_m(size_t i) const;
  // One line for a console or window ("target 4/9 at (-0.80, 0.00) m: hold still 60 %").
  std::string status_line(Time t) const;

  // The fit of the taken targets (at least 4). Errors as fit_homography.
  Result<HomographyFit> fit() const;

 private:
  void take(const HeldPoint& held);
  std::vector<Vec2> targets_;
  Mat3 initial_guess_;
  Mat3 guess_;
  TouchProcedureOptions options_;
  HoldDetector hold_;
  std::vector<TakenTarget> taken_;
  TouchStep step_ = TouchStep::kAwaitTouch;
  std::optional<Vec2> cursor_;
  Time last_near_{};
  Time last_update_{};
  size_t lift_target_ = 0;  // the target the finger must leave (just taken, or just undone)
};

// The calibration file content for a fit: homography, residuals, what it was made for.
touch::TouchCalibration make_touch_calibration(const HomographyFit& fit, const std::string& scanner,
                                               double film_width_m, double film_height_m);

// A human-readable report: one line per target (residual in mm, "rejected"), then the RMS.
// The last line is "rms_mm <value>" so scripts can read it.
std::string format_touch_report(const std::vector<TakenTarget>& taken, const HomographyFit& fit);

}  // namespace fog::calibration
