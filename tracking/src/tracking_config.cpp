#include "fog/tracking/tracking_config.hpp"

#include "camera_loader.hpp"
#include "fog/core/eye_path.hpp"
#include "fog/tracking/camera.hpp"
#include "fog/tracking/opentrack.hpp"
#include "fog/tracking/simulated.hpp"
#include "fog/tracking/tracker_calibration.hpp"
#include "fog/tracking/vrpn.hpp"

namespace fog::tracking {
namespace {

constexpr double kMaxDistanceM = 100;  // sanity bound for offsets and transforms in the section

std::filesystem::path resolve(const std::string& p, const std::filesystem::path& base) {
  if (p.empty()) return {};
  std::filesystem::path path(p);
  return path.is_absolute() ? path : base / path;
}

}  // namespace

void parse_tracking_section(JsonObject& s, TrackingConfig& out) {
  s.get_enum("source", out.source, tracking_source_names());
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
    p->get("file", out.path_file, out.source == "path");
    p->get("rate_hz", out.path_rate_hz, false, 1, 1000);
    p->get("loop", out.path_loop);
    p->finish();
  } else if (out.source == "path") {
    s.error("path", "source \"path\" needs \"path\": {\"file\": ...}");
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

Result<std::unique_ptr<HeadSource>> make_head_source(const TrackingConfig& c, const std::filesystem::path& base) {
  if (c.source == "camera-face" || c.source == "camera-marker") return load_camera_source(c, base);
  if (c.source == "opentrack") {
    return make_opentrack_source(c.opentrack.host, c.opentrack.port ? c.opentrack.port : kOpentrackDefaultPort);
  }
  if (c.source == "vrpn") {
    VrpnClientOptions o;
    o.host = c.vrpn.host;
    o.port = c.vrpn.port;
    o.tracker = c.vrpn.tracker;
    o.sensor = c.vrpn.sensor;
    o.expected_rate_hz = c.vrpn.expected_rate_hz;
    o.idle_timeout_s = c.vrpn.idle_timeout_s;
    return make_vrpn_source(o);
  }
  if (c.source == "path") {
    auto file = resolve(c.path_file, base);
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
