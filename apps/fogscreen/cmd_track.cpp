// fogscreen track [--installation FILE] [--source camera|camera-face|camera-marker|opentrack|vrpn|path|replay]
//   [source options] [--max-viewers N] [--json] [--record FILE] [--duration S]
// Runs one head-tracking source through the same filters the runtime uses and prints every
// viewer's filtered samples in the screen frame S: a text line per sample, or with --json one JSON
// object per line ({"t", "viewer", "name", "position_m", "confidence", "side", ...}). --record
// writes them as a head recording (viewer ids kept) that `--source replay --replay FILE` (and the
// runtime) can replay.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "command.hpp"
#include "fog/core/config.hpp"
#include "fog/core/log.hpp"
#include "fog/core/side_owners.hpp"
#include "fog/runtime/site.hpp"
#include "fog/tracking/head_tracker.hpp"
#include "fog/tracking/simulated.hpp"
#include "fog/tracking/tracking_config.hpp"

namespace fog::app {
namespace {

std::atomic<bool> g_stop{false};
void on_stop(int) { g_stop = true; }

constexpr std::chrono::milliseconds kPollInterval{20};
constexpr double kStatusIntervalS = 5.0;

// " (size 3, not-finite 1)" after a rejected count; empty when there is none.
std::string reasons(const std::map<std::string, uint64_t>& counts) {
  const std::string r = fog::tracking::describe_reason_counts(counts);
  return r.empty() ? r : " (" + r + ")";
}
// ", connections dropped: idle-timeout 2" after the status; empty when none was.
std::string dropped(const std::map<std::string, uint64_t>& counts) {
  const std::string r = fog::tracking::describe_reason_counts(counts);
  return r.empty() ? r : ", connections dropped: " + r;
}

struct TrackArgs {
  std::string installation;
  std::string source;
  int device = -1;
  std::string video;
  std::string intrinsics;
  std::string host;
  int port = 0;
  std::string vrpn_tracker;
  std::vector<std::string> paths;
  int max_viewers = 0;
  std::string replay;
  bool json = false;
  std::string record;
  double duration_s = 0;
};

// The installation's tracking section (or the defaults), with the command line on top.
Result<tracking::TrackingConfig> make_config(const TrackArgs& a, std::filesystem::path& base_dir) {
  tracking::TrackingConfig config;
  base_dir = std::filesystem::current_path();
  if (!a.installation.empty()) {
    auto site = runtime::load_site(a.installation);
    if (!site) return site.error();
    if (site->tracking) config = *site->tracking;
    base_dir = site->folder();
  }
  if (!a.source.empty()) config.source = a.source == "camera" ? "camera-face" : a.source;
  const auto& names = tracking::tracking_source_names();
  if (std::find(names.begin(), names.end(), config.source) == names.end()) {
    return Error("unknown --source \"" + config.source +
                 "\" (camera, camera-face, camera-marker, opentrack, vrpn, path, replay)");
  }
  // Command-line paths are relative to the working directory, not the installation.
  auto from_cwd = [](const std::string& p) { return std::filesystem::absolute(p).string(); };
  if (a.device >= 0) config.camera.device = a.device;
  if (!a.video.empty()) config.camera.video_file = from_cwd(a.video);
  if (!a.intrinsics.empty()) config.camera.intrinsics_file = from_cwd(a.intrinsics);
  if (!a.host.empty()) {
    config.opentrack.host = a.host;
    config.vrpn.host = a.host;
  }
  if (a.port > 0) {
    config.opentrack.port = a.port;
    config.vrpn.port = a.port;
  }
  if (!a.vrpn_tracker.empty()) config.vrpn.tracker = a.vrpn_tracker;
  if (a.paths.size() == 1) config.path_file = from_cwd(a.paths[0]);
  if (a.paths.size() > 1) {
    // One simulated viewer per --path (any listed viewers keep their names).
    config.viewers.resize(std::max(config.viewers.size(), a.paths.size()));
    for (size_t i = 0; i < a.paths.size(); ++i) config.viewers[i].path_file = from_cwd(a.paths[i]);
    config.max_viewers = std::max(config.max_viewers, int(config.viewers.size()));
  }
  if (a.max_viewers > 0) config.max_viewers = std::max(a.max_viewers, int(config.viewers.size()));
  if (!a.replay.empty()) config.replay_file = from_cwd(a.replay);
  if (config.source == "none") {
    return Error("no source: give --source, or an installation whose tracking.source is set");
  }
  return config;
}

std::string sample_json(const tracking::HeadSample& s, double t, bool tracking, const std::string& name,
                        std::optional<Side> owns) {
  Json j = {{"t", t},
            {"viewer", s.viewer_id},
            {"name", name},
            {"position_m", {s.position_m.x(), s.position_m.y(), s.position_m.z()}},
            {"confidence", s.confidence},
            {"side", to_string(s.side)},
            {"tracking", tracking},
            {"owner", owns.has_value()}};
  if (owns) j["owns"] = to_string(*owns);
  if (s.target >= 0) j["target"] = s.target;
  if (s.orientation) {
    const auto& q = *s.orientation;
    j["orientation_xyzw"] = {q.x(), q.y(), q.z(), q.w()};
  }
  return j.dump();
}

// The runtime's side-ownership rules over the filtered samples as they arrive: each sample
// refreshes its viewer; a viewer whose newest sample is older than the runtime's tracking timeout
// has left, one older than its lost time is held (the view planner's defaults).
class OwnerWatch {
 public:
  explicit OwnerWatch(const tracking::TrackingConfig& c)
      : owners_({owner_policy_from_string(c.owner_policy).value_or(OwnerPolicy::kNearest), c.owner_hysteresis_m,
                 c.owner_dwell_s}) {}
  // The side viewer s.viewer_id owns after this sample, if any.
  std::optional<Side> add(const tracking::HeadSample& s) {
    latest_[s.viewer_id] = s;
    const Time t = std::max(s.stamp, last_);
    const double dt = started_ ? to_seconds(t - last_) : 0.0;
    started_ = true;
    last_ = t;
    std::vector<SideOwnersInput> present;
    for (auto it = latest_.begin(); it != latest_.end();) {
      const double age_s = to_seconds(t - it->second.stamp);
      if (age_s > kTimeoutS) {
        it = latest_.erase(it);
        continue;
      }
      present.push_back({it->first, it->second.position_m, age_s > kLostAfterS});
      ++it;
    }
    owners_.update(t, dt, present);
    return owners_.owned_by(s.viewer_id);
  }

 private:
  static constexpr double kTimeoutS = 1.0;     // viewer.tracking_timeout_s's default
  static constexpr double kLostAfterS = 0.25;  // ViewPlannerOptions::lost_after_s
  SideOwners owners_;
  std::map<int, tracking::HeadSample> latest_;
  Time last_{};
  bool started_ = false;
};

int run_track(const TrackArgs& a) {
  std::filesystem::path base_dir;
  auto config = make_config(a, base_dir);
  if (!config) {
    std::fprintf(stderr, "fogscreen track: %s\n", config.error().message.c_str());
    return 1;
  }
  auto filter = tracking::resolve_multi_head_options(*config, base_dir);
  if (!filter) {
    std::fprintf(stderr, "fogscreen track: %s\n", filter.error().message.c_str());
    return 1;
  }
  auto source = tracking::make_head_source(*config, base_dir);
  if (!source) {
    std::fprintf(stderr, "fogscreen track: %s\n", source.error().message.c_str());
    return 1;
  }
  const std::string described = (*source)->describe();
  std::unique_ptr<tracking::HeadRecorder> recorder;
  if (!a.record.empty()) {
    auto r = tracking::HeadRecorder::open(a.record, tracking::SampleFrame::kScreen, described);
    if (!r) {
      std::fprintf(stderr, "fogscreen track: %s\n", r.error().message.c_str());
      return 1;
    }
    recorder = std::move(*r);
  }
  tracking::HeadTracker tracker(std::move(*source), *filter);
  std::mutex out_mutex;
  std::atomic<uint64_t> printed{0};
  std::atomic<bool> record_failed{false};
  const Time t0 = now();
  OwnerWatch owners(*config);
  auto on_filtered = [&](const tracking::HeadSample& s) {
    std::lock_guard lock(out_mutex);
    const double t = to_seconds(s.stamp - t0);
    const std::string name = tracking::viewer_name(*config, s.viewer_id);
    const auto owns = owners.add(s);
    if (a.json) {
      std::printf("%s\n", sample_json(s, t, true, name, owns).c_str());
    } else {
      std::printf("t=%.3f viewer=%d x=%.4f y=%.4f z=%.4f confidence=%.2f side=%s%s\n", t, s.viewer_id, s.position_m.x(),
                  s.position_m.y(), s.position_m.z(), s.confidence, to_string(s.side),
                  owns ? (std::string(" owner=") + to_string(*owns)).c_str() : "");
    }
    std::fflush(stdout);
    ++printed;
    if (recorder && !record_failed) {
      if (Status st = recorder->write(s); !st) {
        record_failed = true;
        log().error("track: {}", st.error().message);
      }
    }
  };
  if (Status s = tracker.start(on_filtered, tracking::HeadTracker::Deliver::kEvery); !s) {
    std::fprintf(stderr, "fogscreen track: %s\n", s.error().message.c_str());
    return 1;
  }
  log().info("track: {} (filtered into the screen frame; Ctrl-C stops)", described);
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  Time last_status = now();
  bool was_tracking = false;
  while (!g_stop.load() && (a.duration_s <= 0 || to_seconds(now() - t0) < a.duration_s)) {
    std::this_thread::sleep_for(kPollInterval);
    const bool tracking_now = tracker.tracking(now());
    if (was_tracking && !tracking_now) log().warn("track: tracking lost (no sample within the filter's timeout)");
    was_tracking = tracking_now;
    if (to_seconds(now() - last_status) >= kStatusIntervalS) {
      last_status = now();
      const auto st = tracker.source_stats();
      const auto fs = tracker.filter_stats();
      log().info(
          "track: {} samples ({:.1f} Hz), {} rejected by the source{}, {} jumps rejected by the filter, {} viewer(s) "
          "tracked, {}{}",
          st.received, st.rate_hz, st.rejected, reasons(st.rejected_by_reason), fs.rejected_jumps,
          tracker.viewers(now()).size(), st.connected ? "connected" : "not connected", dropped(st.dropped_by_reason));
    }
  }
  tracker.stop();
  if (recorder) {
    if (Status st = recorder->close(); !st) {
      std::fprintf(stderr, "fogscreen track: %s\n", st.error().message.c_str());
      return 1;
    }
  }
  const auto st = tracker.source_stats();
  log().info("track: stopped after {} filtered samples ({} received, {} rejected{}){}", printed.load(), st.received,
             st.rejected, reasons(st.rejected_by_reason), dropped(st.dropped_by_reason));
  return record_failed ? 1 : 0;
}

}  // namespace

FOG_COMMAND(track, "track", "Print filtered head samples (screen frame) from a tracking source", [](CLI::App& sub) {
  auto a = std::make_shared<TrackArgs>();
  sub.add_option("--installation", a->installation, "installation file (its `tracking` section and calibration)");
  sub.add_option("--source", a->source, "camera (face), camera-face, camera-marker, opentrack, vrpn, path, replay");
  sub.add_option("--device", a->device, "camera: V4L2 device index")->check(CLI::Range(0, 255));
  sub.add_option("--video", a->video, "camera: a video file instead of a live camera");
  sub.add_option("--intrinsics", a->intrinsics, "camera: OpenCV FileStorage intrinsics (fogscreen-calibrate camera)");
  sub.add_option("--host", a->host, "opentrack: bind address; vrpn: server address");
  sub.add_option("--port", a->port, "opentrack (default 4242) / vrpn (default 3883) port")->check(port());
  sub.add_option("--vrpn-tracker", a->vrpn_tracker, "vrpn: tracker device name (Tracker0)");
  sub.add_option("--path", a->paths, "path: timed eye path file (docs/files.md); once per simulated viewer");
  sub.add_option("--max-viewers", a->max_viewers, "most viewers tracked at once (default: the installation's, 1)")
      ->check(CLI::Range(1, 16));
  sub.add_option("--replay", a->replay, "replay: head recording to replay");
  sub.add_flag("--json", a->json, "one JSON object per sample and line");
  sub.add_option("--record", a->record, "record the filtered samples to this file (a head recording)")
      ->check(writable_file());
  sub.add_option("--duration", a->duration_s, "seconds to run (0 = until Ctrl-C)")->check(finite_range(0, 1e9));
  return [a] { return run_track(*a); };
});

}  // namespace fog::app
