// The devices of a live exhibit behind one hand-over that never makes the frame loop wait: a head
// source (any tracking::HeadSource: camera, VRPN, opentrack, an eye path, a replay, a test double)
// through the head filter, and a scan source (any touch::ScanSource: the LMS200 driver, a
// recording, a second scanner, a test double) through the touch pipeline and its outputs (TUIO,
// uinput). Both are handed in; make_site_devices() builds the ones an installation names.
// Threads: each source runs its own thread(s); every Devices method is for the frame loop's thread.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/core/time.hpp"
#include "fog/touch/scan.hpp"
#include "fog/touch/touch_config.hpp"
#include "fog/touch/touch_events.hpp"
#include "fog/touch/touch_runtime.hpp"
#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/viewer/hud.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fog::tracking {
class HeadTracker;
}
namespace fog::touch {
class TouchRuntime;
}

namespace fog::runtime {

struct Site;

struct DeviceSetup {
  std::unique_ptr<tracking::HeadSource> head_source;  // null: nobody is tracked (default eyes)
  tracking::HeadFilterOptions head_filter;
  std::optional<touch::TouchConfig> touch;         // nullopt: no touch
  std::unique_ptr<touch::ScanSource> scan_source;  // with `touch`; null: the LMS200 of touch.scanner
  touch::TouchRuntimeOptions touch_options;        // lossless for recordings and scripted sources
  // false (live): a frame at time t takes the newest sample (predicted to t) and every queued
  // touch event. true (fixed-step frames, tests): a frame at t takes only what arrived up to t,
  // so frames may lag the devices without seeing the future.
  bool frame_clock = false;
  double device_retry_s = 2.0;  // a head source that cannot start is retried this often
};

// The head source and LMS200 the site's `tracking` and `touch` sections name (frame_clock off).
Result<DeviceSetup> make_site_devices(const Site& site);

class Devices {
 public:
  // Builds the touch runtime (its outputs open now). A touch runtime that cannot be built (an
  // unreadable calibration file, an unwritable recording) is logged and left out: the exhibit
  // runs without touch and status() says why. Nothing starts yet.
  static Result<std::unique_ptr<Devices>> create(DeviceSetup setup);
  ~Devices();
  Devices(const Devices&) = delete;
  Devices& operator=(const Devices&) = delete;

  // Starts every device. Never fails: a head source that cannot start is retried every
  // device_retry_s on a helper thread, and the state shows in status().
  void start();
  void stop();

  struct Head {
    std::optional<viewer::HeadSample> sample;  // eye in S; stamp = arrival of the newest sample
    std::optional<double> age_s;               // frame time - that arrival
  };
  // The newest sample that had arrived by `t` (frame_clock: by frame time t; live: now), its
  // position predicted to `display_t` (default t): the time the frame is expected to reach the
  // film. Live: the head filter's prediction; frame_clock: the velocity of the last two samples
  // arrived by t (both extrapolate at most 0.2 s). Hands the sample to this frame (frame_clock).
  Head head_at(Time t, std::optional<Time> display_t = std::nullopt);
  // The same without handing anything over: the late head sample for re-projection just before
  // the swap (`arrival_by`: the frame clock's now), predicted to `display_t`. nullopt: no sample.
  std::optional<viewer::HeadSample> head_late(Time arrival_by, Time display_t);
  // Touch events up to t (frame_clock) or all queued. They carry no side: the runtime assigns it
  // from the view plan.
  std::vector<touch::TouchEvent> touches_until(Time t);
  // Age at t of the newest touch event handed out so far (scan arrival to t).
  std::optional<double> touch_age_s(Time t) const;
  // One entry per device for the HUD; a device that went down or came back is logged once, and a
  // device that stays down is reminded of at most every `reminder_s`. `tracked`: whether the view
  // plan has someone tracked (the one "tracking lost" decision, viewer.tracking_timeout_s).
  std::vector<viewer::HudDevice> status(Time t, bool tracked);
  bool has_head() const { return tracker_ != nullptr; }
  bool has_touch() const { return touch_ != nullptr; }
  touch::TouchRuntime* touch_runtime() { return touch_.get(); }
  // The side a touch comes from when nobody is tracked: the scan plane's side of the film.
  Side default_touch_side() const { return default_touch_side_; }

  double reminder_s = 300.0;  // a device that stays down is logged again this often

 private:
  Devices() = default;
  void on_head_sample(const tracking::HeadSample& s);

  DeviceSetup setup_;
  std::unique_ptr<tracking::HeadTracker> tracker_;
  std::unique_ptr<touch::TouchRuntime> touch_;
  Side default_touch_side_ = Side::kFront;
  std::string touch_error_;  // why there is no touch runtime although the installation has touch

  mutable std::mutex head_mutex_;
  std::optional<tracking::HeadSample> newest_head_;      // newest filtered sample (S)
  std::vector<tracking::HeadSample> head_history_;       // frame_clock: not yet handed to a frame
  std::optional<tracking::HeadSample> frame_head_;       // frame_clock: what the last frame used
  std::optional<tracking::HeadSample> frame_head_prev_;  // frame_clock: the sample before it

  std::vector<touch::TouchEvent> pending_touches_;  // drained, later than the last frame
  std::optional<Time> newest_touch_scan_;
  std::atomic<bool> touch_learning_{true};

  std::atomic<bool> head_started_{false};
  std::atomic<bool> stopping_{false};
  std::string head_start_error_;  // guarded by head_mutex_
  std::thread head_retry_;
  std::vector<bool> last_ok_;      // per status() entry, for logging changes
  std::vector<Time> last_logged_;  // per status() entry: when its state was last logged
};

}  // namespace fog::runtime
