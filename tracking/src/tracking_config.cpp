#include "fog/tracking/tracking_config.hpp"

#include <algorithm>

#include "camera_loader.hpp"
#include "fog/core/eye_path.hpp"
#include "fog/tracking/camera.hpp"
#include "fog/tracking/opentrack.hpp"
#include "fog/tracking/simulated.hpp"
#include "fog/tracking/tracker_calibration.hpp"
#include "fog/tracking/vrpn.hpp"

namespace fog::tracking {
namespace {

constexpr double kMaxDistanceM = 100;      // sanity bound for offsets and transforms in the section
constexpr double kFaceDepthWeight = 0.25;  // MultiHeadOptions::depth_weight for faces (depth from box width)
constexpr int kMaxViewers = 16;            // the views are per side; more than a crowd's front row is noise

std::filesystem::path resolve(const std::string& p, const std::filesystem::path& base) {
  if (p.empty()) return {};
  std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

}  // namespace

void parse_tracking_section(JsonObject& s, TrackingConfig& out) {
  s.get_enum("source", out.source, tracking_source_names());
  const bool max_given = s.has("max_viewers");
  s.get("max_viewers", out.max_viewers, false, 1, kMaxViewers);
  s.get("confirm_samples", out.confirm_samples, false, 1, 1000);
  s.get("forget_after_s", out.forget_after_s, false, 0, 3600);
  s.get_enum("owner_policy", out.owner_policy, owner_policy_names());
  s.get("owner_hysteresis_m", out.owner_hysteresis_m, false, 0, 10);
  s.get("owner_dwell_s", out.owner_dwell_s, false, 0, 60);
  if (s.has("viewers")) {
    out.viewers.clear();
    auto list = s.objects("viewers");
    for (size_t i = 0; i < list.size(); ++i) {
      ExpectedViewer v;
      list[i].get("name", v.name);
      list[i].get("target", v.target, false, -1, 1 << 20);
      list[i].get("port", v.port, false, 0, 65535);
      list[i].get("path_file", v.path_file);
      list[i].get("ipd_m", v.ipd_m, false, 0, 0.1);
      list[i].finish();
      out.viewers.push_back(v);
    }
    const auto n = int(out.viewers.size());
    if (n > kMaxViewers) s.error("viewers", "at most " + std::to_string(kMaxViewers) + " viewers");
    if (!max_given) out.max_viewers = std::max(1, std::min(n, kMaxViewers));
    if (max_given && n > out.max_viewers)
      s.error("max_viewers",
              std::to_string(out.max_viewers) + " is fewer than the " + std::to_string(n) + " viewers listed");
    // Fixed identities are all or nothing: a marker id / sensor for every viewer, or for none.
    const auto fixed = std::count_if(out.viewers.begin(), out.viewers.end(), [](auto& v) { return v.target >= 0; });
    if (fixed != 0 && fixed != n) s.error("viewers", "give every viewer a \"target\" (marker id or sensor), or none");
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < i; ++j) {
        const auto &a = out.viewers[size_t(i)], &b = out.viewers[size_t(j)];
        const std::string where = "viewers[" + std::to_string(i) + "]";
        if (a.target >= 0 && a.target == b.target)
          s.error(where, "target " + std::to_string(a.target) + " is also viewers[" + std::to_string(j) + "]'s");
        if (a.port > 0 && a.port == b.port)
          s.error(where, "port " + std::to_string(a.port) + " is also viewers[" + std::to_string(j) + "]'s");
      }
  }
  if (auto c = s.object("camera")) {
    c->get("device", out.camera.device, false, 0, 63);
    c->get("video_file", out.camera.video_file);
    c->get("intrinsics_file", out.camera.intrinsics_file);
    c->get("width_px", out.camera.width_px, false, 16, 8192);
    c->get("height_px", out.camera.height_px, false, 16, 8192);
    c->get("fps", out.camera.fps, false, 1, 1000);
    c->get("horizontal_fov_deg", out.camera.horizontal_fov_deg, false, 10, 170);
    c->get("loop_video", out.camera.loop_video);
    c->finish();
  }
  if (auto f = s.object("face")) {
    f->get("cascade", out.face.cascade);
    f->get("face_width_m", out.face.face_width_m, false, 0.05, 0.5);
    f->get("eye_height_fraction", out.face.eye_height_fraction, false, 0, 1);
    f->get("full_detect_interval", out.face.full_detect_interval, false, 0, 1000);
    f->get("detect_scale", out.face.detect_scale, false, 0.1, 1);
    f->get("min_face_px", out.face.min_face_px, false, 12, 4096);
    f->finish();
  }
  if (auto m = s.object("marker")) {
    m->get_enum("dictionary", out.marker.dictionary, marker_dictionary_names());
    m->get("id", out.marker.id, false, -1, 4095);
    m->get("size_m", out.marker.size_m, false, 0.005, 2);
    m->get("marker_to_eye_m", out.marker.marker_to_eye_m, false, -1, 1);
    m->finish();
  }
  if (auto o = s.object("opentrack")) {
    o->get("host", out.opentrack.host);
    o->get("port", out.opentrack.port, false, 0, 65535);
    o->finish();
  }
  if (auto v = s.object("vrpn")) {
    v->get("host", out.vrpn.host);
    v->get("port", out.vrpn.port, false, 1, 65535);
    v->get("tracker", out.vrpn.tracker);
    if (out.vrpn.tracker.empty() || out.vrpn.tracker.size() > 99) v->error("tracker", "must be 1..99 characters");
    v->get("sensor", out.vrpn.sensor, false, -1, 1 << 20);
    v->get("expected_rate_hz", out.vrpn.expected_rate_hz, false, 0.01, 10000);
    v->get("idle_timeout_s", out.vrpn.idle_timeout_s, false, 0, 3600);
    v->finish();
  }
  if (auto p = s.object("path")) {
    const bool per_viewer = !out.viewers.empty() && std::all_of(out.viewers.begin(), out.viewers.end(),
                                                                [](auto& v) { return !v.path_file.empty(); });
    p->get("file", out.path_file, out.source == "path" && !per_viewer);
    p->get("rate_hz", out.path_rate_hz, false, 1, 1000);
    p->get("loop", out.path_loop);
    p->finish();
  } else if (out.source == "path" &&
             (out.viewers.empty() ||
              std::any_of(out.viewers.begin(), out.viewers.end(), [](auto& v) { return v.path_file.empty(); }))) {
    s.error("path", "source \"path\" needs \"path\": {\"file\": ...} (or a path_file for every viewer)");
  }
  if (auto r = s.object("replay")) {
    r->get("file", out.replay_file, out.source == "replay");
    r->get("realtime", out.replay_realtime);
    r->finish();
  } else if (out.source == "replay") {
    s.error("replay", "source \"replay\" needs \"replay\": {\"file\": ...}");
  }
  if (auto f = s.object("filter")) {
    f->get("min_cutoff_hz", out.filter.one_euro.min_cutoff_hz, false, 1e-3, 100);
    f->get("beta", out.filter.one_euro.beta, false, 0, 1000);
    f->get("d_cutoff_hz", out.filter.one_euro.d_cutoff_hz, false, 1e-3, 100);
    f->get("max_jump_m", out.filter.max_jump_m, false, 0.001, 10);
    f->get("max_speed_mps", out.filter.max_speed_mps, false, 0, 100);
    f->get("jump_confirm_samples", out.filter.jump_confirm_samples, false, 1, 1000);
    f->get("prediction_s", out.filter.prediction_s, false, 0, 0.5);
    f->get("max_extrapolation_s", out.filter.max_extrapolation_s, false, 0, 1);
    f->finish();
  }
  s.get("timeout_s", out.filter.timeout_s, false, 0.01, 60);
  s.get("calibration_file", out.calibration_file);
  if (auto t = s.object("tracker_to_screen")) {
    std::array<double, 3> pos{0, 0, 0}, rot{0, 0, 0};
    t->get("position_m", pos, false, -kMaxDistanceM, kMaxDistanceM);
    t->get("rotation_deg", rot, false, -360, 360);
    t->finish();
    out.tracker_to_screen = make_transform(Vec3(pos[0], pos[1], pos[2]), Vec3(rot[0], rot[1], rot[2]));
  }
  s.finish();
}

Result<Mat4> resolve_tracker_to_screen(const TrackingConfig& c, const std::filesystem::path& base) {
  if (!c.calibration_file.empty()) {
    auto cal = load_tracker_calibration(resolve(c.calibration_file, base));
    if (!cal) return cal.error();
    return cal->tracker_to_screen;
  }
  if (c.tracker_to_screen) return c.tracker_to_screen->matrix();
  return Mat4(Mat4::Identity());
}

Result<HeadFilterOptions> resolve_filter_options(const TrackingConfig& c, const std::filesystem::path& base) {
  auto t = resolve_tracker_to_screen(c, base);
  if (!t) return t.error();
  HeadFilterOptions o = c.filter;
  o.tracker_to_screen = *t;
  return o;
}

Result<MultiHeadOptions> resolve_multi_head_options(const TrackingConfig& c, const std::filesystem::path& base) {
  auto filter = resolve_filter_options(c, base);
  if (!filter) return filter.error();
  MultiHeadOptions o;
  o.filter = *filter;
  o.max_viewers = std::max<int>(c.max_viewers, int(c.viewers.size()));
  o.confirm_samples = c.confirm_samples;
  o.forget_after_s = c.forget_after_s;
  if (c.source == "camera-face") o.depth_weight = kFaceDepthWeight;
  const bool by_target = c.source == "camera-marker" || c.source == "vrpn";
  const bool by_index = (c.source == "opentrack" || c.source == "path") && c.viewers.size() > 1;
  for (size_t i = 0; i < c.viewers.size(); ++i) {
    if (by_target && c.viewers[i].target >= 0) o.fixed_targets.push_back(c.viewers[i].target);
    if (by_index) o.fixed_targets.push_back(int(i));
  }
  return o;
}

Result<TrackingConfig> config_for_one_viewer(const TrackingConfig& c, int k) {
  if (c.viewers.empty()) {
    if (k != 0) return Error("tracking.viewers: none listed, so the only viewer is 0 (not " + std::to_string(k) + ")");
    TrackingConfig one = c;
    one.max_viewers = 1;
    return one;
  }
  if (k < 0 || size_t(k) >= c.viewers.size()) {
    return Error("tracking.viewers lists " + std::to_string(c.viewers.size()) + " viewer(s); there is no viewer " +
                 std::to_string(k));
  }
  const ExpectedViewer& v = c.viewers[size_t(k)];
  TrackingConfig one = c;
  if (v.target >= 0) {
    one.marker.id = v.target;
    one.vrpn.sensor = v.target;
  }
  if (v.port > 0) one.opentrack.port = v.port;
  if (!v.path_file.empty()) one.path_file = v.path_file;
  one.viewers.clear();
  one.max_viewers = 1;
  return one;
}

std::string viewer_name(const TrackingConfig& c, int id) {
  if (id >= 0 && size_t(id) < c.viewers.size() && !c.viewers[size_t(id)].name.empty())
    return c.viewers[size_t(id)].name;
  return "viewer " + std::to_string(id);
}

Result<std::unique_ptr<HeadSource>> make_head_source(const TrackingConfig& c, const std::filesystem::path& base) {
  if (c.source == "camera-face" || c.source == "camera-marker") return load_camera_source(c, base);
  const int opentrack_port = c.opentrack.port ? c.opentrack.port : kOpentrackDefaultPort;
  if (c.source == "opentrack" && c.viewers.size() > 1) {
    std::vector<std::unique_ptr<HeadSource>> listeners;
    for (const auto& v : c.viewers)
      listeners.push_back(make_opentrack_source(c.opentrack.host, v.port ? v.port : opentrack_port));
    return make_merged_source(std::move(listeners));
  }
  if (c.source == "opentrack") {
    const int port = c.viewers.size() == 1 && c.viewers[0].port ? c.viewers[0].port : opentrack_port;
    return make_opentrack_source(c.opentrack.host, port);
  }
  if (c.source == "vrpn") {
    VrpnClientOptions o;
    o.host = c.vrpn.host;
    o.port = c.vrpn.port;
    o.tracker = c.vrpn.tracker;
    o.sensor = c.max_viewers > 1 && c.viewers.empty() ? -1 : c.vrpn.sensor;  // several anonymous: every sensor
    for (const auto& v : c.viewers)
      if (v.target >= 0) o.sensors.push_back(v.target);
    o.expected_rate_hz = c.vrpn.expected_rate_hz;
    o.idle_timeout_s = c.vrpn.idle_timeout_s;
    return make_vrpn_source(o);
  }
  if (c.source == "path" && c.viewers.size() > 1) {
    std::vector<EyePath> paths;
    std::vector<std::string> names;
    for (size_t i = 0; i < c.viewers.size(); ++i) {
      const std::string& f = c.viewers[i].path_file.empty() ? c.path_file : c.viewers[i].path_file;
      if (f.empty()) return Error("tracking.viewers[" + std::to_string(i) + "].path_file: missing (and no path.file)");
      auto file = resolve(f, base);
      auto path = load_eye_path(file);
      if (!path) return path.error();
      paths.push_back(std::move(*path));
      names.push_back(file.filename().string());
    }
    return make_paths_source(std::move(paths), {.rate_hz = c.path_rate_hz, .loop = c.path_loop}, std::move(names));
  }
  if (c.source == "path") {
    const std::string& f =
        c.viewers.size() == 1 && !c.viewers[0].path_file.empty() ? c.viewers[0].path_file : c.path_file;
    auto file = resolve(f, base);
    auto path = load_eye_path(file);
    if (!path) return path.error();
    return make_path_source(std::move(*path), {.rate_hz = c.path_rate_hz, .loop = c.path_loop},
                            file.filename().string());
  }
  if (c.source == "replay") {
    auto file = resolve(c.replay_file, base);
    auto rec = load_head_recording(file);
    if (!rec) return rec.error();
    return make_replay_source(std::move(*rec), {.realtime = c.replay_realtime, .loop = false},
                              file.filename().string());
  }
  if (c.source == "none") return Error("tracking.source is \"none\": no head tracker configured");
  return Error("tracking.source: unknown source \"" + c.source + "\"");
}

}  // namespace fog::tracking
