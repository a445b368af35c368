// A running touch calibration: a scan source (the LMS200, the emulator's pty, or a replay) feeds
// the touch pipeline (background, clusters) on the source's thread, and the contacts' scan-plane
// centroids drive a TouchProcedure. The window or the headless loop polls snapshots and sends the
// operator's commands; everything here is thread-safe.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fog/calibration/touch_procedure.hpp"
#include "fog/core/result.hpp"
#include "fog/touch/scan.hpp"
#include "fog/touch/touch_config.hpp"

namespace fog::calibration {

struct TouchSessionSnapshot {
  TouchStep step = TouchStep::kAwaitTouch;
  size_t current = 0;            // awaited target index (== targets.size() when done)
  std::vector<Vec2> targets_m;   // S metres
  std::vector<size_t> taken;     // indices taken so far
  std::optional<Vec2> cursor_m;  // the contact nearest the awaited target, on the film (guess)
  std::vector<Vec2> contacts_m;  // every touch contact of the last scan, on the film (guess)
  double hold_progress = 0;      // 0..1
  bool learning = true;          // the background is still being learned: stay clear
  uint64_t scans = 0;
  std::string status;  // TouchProcedure::status_line, or "learning the background"
  std::string source;  // describe() of the scan source
};

class TouchSession {
 public:
  // `config` gives the film size, the pipeline tuning and the initial guess (its calibration file
  // when it loads, else its placement). The active region is grown by `region_margin_m` so a
  // placement a few centimetres off still sees the targets near the edges.
  static Result<std::unique_ptr<TouchSession>> create(const touch::TouchConfig& config,
                                                      std::unique_ptr<touch::ScanSource> source,
                                                      std::vector<Vec2> targets_m, TouchProcedureOptions options = {},
                                                      double region_margin_m = 0.15);
  ~TouchSession();
  TouchSession(const TouchSession&) = delete;
  TouchSession& operator=(const TouchSession&) = delete;

  Status start();  // starts the source; errors as ScanSource::start
  void stop();     // joins the source thread; idempotent

  TouchSessionSnapshot snapshot() const;
  void undo();
  void abort();
  void restart();
  std::vector<TakenTarget> taken() const;
  Result<HomographyFit> fit() const;

 private:
  struct Impl;
  explicit TouchSession(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace fog::calibration
