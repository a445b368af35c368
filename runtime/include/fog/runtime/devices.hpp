// The devices of a live exhibit behind one hand-over that never makes the frame loop wait: a head
// source (any tracking::HeadSource: camera, VRPN, opentrack, an eye path, a replay, a test double)
// through the head filter (one filter per viewer where the site expects several), and a scan source (any
// touch::ScanSource: the LMS200 driver, a recording, a second scanner, a test double) through the touch pipeline and
// its outputs (TUIO, uinput) — one per film that has a scanner, each event tagged with its film. Both are handed in;
// make_site_devices() builds the ones an installation names. Threads: each source runs its own thread(s); every Devices
// method is for the frame loop's thread.
#pragma once

#include <atomic>
#include <map>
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
#include "fog/tracking/multi_head_filter.hpp"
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
  tracking::HeadFilterOptions head_filter;            // one viewer (`viewers` unset): every sample is viewer 0
  // Several viewers (the site's tracking section has max_viewers > 1): one filter per viewer with
  // persistent ids (tracking::MultiHeadFilter), and every frame gets every viewer. nullopt: one
  // viewer through head_filter, exactly the single-viewer pipeline.
  std::optional<tracking::MultiHeadOptions> viewers;
  std::vector<double> viewer_ipd_m;                // per viewer id: its stereo IPD (0 or absent: the installation's)
  std::optional<touch::TouchConfig> touch;         // nullopt: no touch
  std::unique_ptr<touch::ScanSource> scan_source;  // with `touch`; null: the LMS200 of touch.scanner
  size_t touch_film = 0;                           // the film `touch` is the scanner of
  std::string touch_name;                          // its name in the HUD and log; empty: "touch"
  // Several films, one LMS200 each: every other film's scanner, as `touch` and `scan_source` are
  // film touch_film's. Each runs its own touch runtime; its events carry its film.
  struct FilmScanner {
    size_t film = 0;                                 // index into Installation::films
    std::string name;                                // in the HUD and log ("touch side")
    touch::TouchConfig touch;                        // pipeline.film_size_m: that film's size
    std::unique_ptr<touch::ScanSource> scan_source;  // null: the LMS200 of touch.scanner
  };
  std::vector<FilmScanner> film_scanners;
  touch::TouchRuntimeOptions touch_options;  // lossless for recordings and scripted sources
  // false (live): a frame at time t takes the newest sample (predicted to t) and every queued
  // touch event. true (fixed-step frames, tests): a frame at t takes only what arrived up to t,
  // so frames may lag the devices without seeing the future.
  bool frame_clock = false;
  double device_retry_s = 2.0;  // a head source that cannot start is retried this often
};

// The head source and LMS200s the site's `tracking` and touch sections name (frame_clock off):
// site.touch as `touch`, every other film's scanner in film_scanners, each named "touch <film>"
// when the site has several films; several viewers (`viewers`, `viewer_ipd_m`) when the tracking
// section asks for more than one.
Result<DeviceSetup> make_site_devices(const Site& site);

class Devices {
 public:
  // Builds one touch runtime per scanner (their outputs open now). A touch runtime that cannot be
  // built (an unreadable calibration file, an unwritable recording) is logged and left out: the
  // exhibit runs without that scanner and status() says why. Nothing starts yet.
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
  // Every viewer's newest sample for a frame (one viewer: at most viewer 0).
  struct Heads {
    std::vector<viewer::ViewerSample> viewers;  // by id; stamp = that viewer's newest arrival
    std::optional<double> age_s;                // frame time - the newest arrival of any viewer
    const viewer::ViewerSample* find(int id) const;
  };
  // Every viewer's newest sample that had arrived by `t` (frame_clock: by frame time t; live:
  // now), its position predicted to `display_t` (default t): the time the frame is expected to
  // reach the film. Live: the viewer's head filter's prediction (a viewer the filter lost keeps its
  // last position and real stamp, so the view planner holds it and then times it out); frame_clock:
  // the velocity of that viewer's last two samples arrived by t (both extrapolate at most 0.2 s).
  // Hands the samples to this frame (frame_clock). A viewer silent for a minute is dropped.
  Heads heads_at(Time t, std::optional<Time> display_t = std::nullopt);
  // heads_at's lowest-id viewer (one viewer: the viewer): the single-viewer hand-over.
  Head head_at(Time t, std::optional<Time> display_t = std::nullopt);
  // The same without handing anything over: viewer `id`'s late sample for re-projection just
  // before the swap (`arrival_by`: the frame clock's now), predicted to `display_t`. nullopt: no
  // sample of that viewer.
  std::optional<viewer::HeadSample> head_late(Time arrival_by, Time display_t, int id = 0);
  bool several_viewers() const { return setup_.viewers.has_value(); }
  // One touch event and the film whose scanner saw it (its position is in that film's S_i; its
  // id is that scanner's, so two films' ids may be equal).
  struct FilmTouchEvent {
    size_t film = 0;
    touch::TouchEvent event;
  };
  // Every scanner's touch events up to t (frame_clock) or all queued, in event time order. They
  // carry no side: the runtime assigns it from the film's view plan.
  std::vector<FilmTouchEvent> touches_until(Time t);
  // Age at t of the newest touch event handed out so far, of any scanner (scan arrival to t).
  std::optional<double> touch_age_s(Time t) const;
  // One entry per device for the HUD; a device that went down or came back is logged once, and a
  // device that stays down is reminded of at most every `reminder_s`. `tracked`: whether the view
  // plan has someone tracked (the one "tracking lost" decision, viewer.tracking_timeout_s).
  std::vector<viewer::HudDevice> status(Time t, bool tracked);
  bool has_head() const { return tracker_ != nullptr; }
  bool has_touch() const;  // any scanner runs
  // The first scanner's touch runtime (DeviceSetup::touch), else null.
  touch::TouchRuntime* touch_runtime();
  // Film `film`'s touch runtime, else null.
  touch::TouchRuntime* touch_runtime_of_film(size_t film);
  // The side a touch on `film` comes from when nobody is tracked: its scan plane's side of the film.
  Side default_touch_side(size_t film = 0) const;

  double reminder_s = 300.0;  // a device that stays down is logged again this often

 private:
  Devices() = default;
  void on_head_sample(const tracking::HeadSample& s);

  // One film's scanner through its touch runtime.
  struct Scanner {
    size_t film = 0;
    std::string name;  // HUD and log
    touch::TouchConfig config;
    std::unique_ptr<touch::TouchRuntime> runtime;  // null: it could not be built (`error`)
    std::string error;                             // why there is no runtime
    Side default_side = Side::kFront;
    std::atomic<bool> learning{true};
    std::vector<touch::TouchEvent> pending;  // drained, later than the last frame
  };
  void add_scanner(size_t film, std::string name, touch::TouchConfig config, std::unique_ptr<touch::ScanSource> source);

  DeviceSetup setup_;
  std::unique_ptr<tracking::HeadTracker> tracker_;
  std::vector<std::unique_ptr<Scanner>> scanners_;  // `touch` first, then film_scanners

  // One viewer's samples as the frame loop takes them.
  struct ViewerTrack {
    std::optional<tracking::HeadSample> newest;      // newest filtered sample (S)
    std::optional<tracking::HeadSample> frame;       // frame_clock: what the last frame used
    std::optional<tracking::HeadSample> frame_prev;  // frame_clock: the sample before it
  };
  int viewer_of(const tracking::HeadSample& s) const { return setup_.viewers ? s.viewer_id : 0; }
  double ipd_of(int id) const;

  mutable std::mutex head_mutex_;
  std::map<int, ViewerTrack> tracks_;               // by viewer id (one viewer: 0)
  std::vector<tracking::HeadSample> head_history_;  // frame_clock: not yet handed to a frame (all viewers)

  std::optional<Time> newest_touch_scan_;

  std::atomic<bool> head_started_{false};
  std::atomic<bool> stopping_{false};
  std::string head_start_error_;  // guarded by head_mutex_
  std::thread head_retry_;
  std::vector<bool> last_ok_;      // per status() entry, for logging changes
  std::vector<Time> last_logged_;  // per status() entry: when its state was last logged
};

}  // namespace fog::runtime
