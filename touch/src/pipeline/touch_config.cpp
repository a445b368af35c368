#include "fog/touch/touch_config.hpp"

#include "fog/core/file.hpp"
#include "fog/touch/touch_calibration.hpp"

namespace fog::touch {
namespace {

void parse_one_euro(JsonObject& o, OneEuroParams& p) {
  o.get("min_cutoff_hz", p.min_cutoff_hz, false, 1e-3, 1000.0);
  o.get("beta", p.beta, false, 0.0, 1e6);
  o.get("d_cutoff_hz", p.d_cutoff_hz, false, 1e-3, 1000.0);
}

}  // namespace

void parse_touch_section(JsonObject& s, TouchConfig& out) {
  if (auto scanner = s.object("scanner")) {
    parse_lms200_options(*scanner, out.scanner);
    scanner->finish();
  }
  if (auto p = s.object("placement")) {
    Placement placement;
    p->get("position_m", placement.position_m, true);
    p->get("rotation_deg", placement.rotation_deg, true, -360.0, 360.0);
    p->get("plane_z_m", placement.plane_z_m, false, -1.0, 1.0);
    p->finish();
    out.placement = placement;
    out.pipeline.plane_z_m = placement.plane_z_m;
  }
  std::string cal;
  if (s.get("calibration_file", cal)) out.calibration_file = cal;
  if (!out.placement && out.calibration_file.empty()) {
    s.error("", "needs \"placement\" (scanner position_m and rotation_deg) or \"calibration_file\"");
  }

  auto& bg = out.pipeline.background;
  if (auto b = s.object("background")) {
    b->get("learn_time_s", bg.learn_time_s, false, 0.0, 3.0);
    b->get("min_learn_scans", bg.min_learn_scans, false, 1, 10000);
    b->get("min_delta_m", bg.min_delta_m, false, 0.0, 2.0);
    b->get("noise_sigmas", bg.noise_sigmas, false, 0.0, 100.0);
    b->get("max_range_m", bg.max_range_m, false, 0.1, 100.0);
    b->get("far_adapt_s", bg.far_adapt_s, false, 0.0);
    b->get("near_adapt_s", bg.near_adapt_s, false, 0.0);
    b->get("drift_adapt_s", bg.drift_adapt_s, false, 0.0);
    b->finish();
  }
  auto& cl = out.pipeline.cluster;
  if (auto c = s.object("clusters")) {
    c->get("max_gap_m", cl.max_gap_m, false, 0.0, 1.0);
    c->get("max_gap_beams", cl.max_gap_beams, false, 0, 100);
    c->get("min_points", cl.min_points, false, 1, 1000);
    c->get("body_min_width_m", cl.body_min_width_m, false, 0.01, 10.0);
    c->get("arm_min_elongation", cl.arm_min_elongation, false, 1.0, 1000.0);
    c->get("region_margin_m", cl.region_margin_m, false, -1.0, 1.0);
    c->finish();
  }
  auto& tr = out.pipeline.tracker;
  if (auto t = s.object("tracking")) {
    t->get("down_after_scans", tr.down_after_scans, false, 1, 100);
    t->get("up_after_misses", tr.up_after_misses, false, 1, 100);
    t->get("gate_m", tr.gate_m, false, 0.001, 5.0);
    t->get("gate_speed_factor", tr.gate_speed_factor, false, 0.0, 10.0);
    t->get("occlusion_hold_s", tr.occlusion_hold_s, false, 0.0, 10.0);
    t->get("occlusion_margin_m", tr.occlusion_margin_m, false, 0.0, 1.0);
    int max_touches = static_cast<int>(tr.max_touches);
    if (t->get("max_touches", max_touches, false, 1, 1000)) tr.max_touches = static_cast<size_t>(max_touches);
    if (auto f = t->object("smoothing")) {
      parse_one_euro(*f, tr.smoothing);
      f->finish();
    }
    t->finish();
  }
  if (auto t = s.object("tuio")) {
    t->get("enabled", out.tuio.enabled);
    t->get("host", out.tuio.host);
    t->get("port", out.tuio.port, false, 0, 65535);
    t->get("tcp", out.tuio.tcp);
    int max_bytes = static_cast<int>(out.tuio.max_packet_bytes);
    if (t->get("max_packet_bytes", max_bytes, false, 128, 65507))
      out.tuio.max_packet_bytes = static_cast<size_t>(max_bytes);
    t->get("source", out.tuio.source);
    t->finish();
  }
  if (auto u = s.object("uinput")) {
    u->get("enabled", out.uinput.enabled);
    u->get("mouse", out.uinput.mouse);
    u->get("device_path", out.uinput.device_path);
    u->get("name", out.uinput.name);
    u->get("size_px", out.uinput.size_px, false, 1, 1 << 16);
    u->get("max_slots", out.uinput.max_slots, false, 1, 60);
    u->finish();
  }
  std::string record;
  if (s.get("record_file", record)) out.record_file = record;
  if (auto d = s.object("debug_view")) {
    std::string dir;
    if (d->get("snapshot_dir", dir)) out.debug_view.snapshot_dir = dir;
    d->get("snapshot_interval_s", out.debug_view.snapshot_interval_s, false, 0.0);
    d->get("size_px", out.debug_view.size_px, false, 64, 8192);
    d->finish();
  }
  s.finish();
}

Result<ScanToScreen> touch_map_from_config(const TouchConfig& config) {
  if (!config.calibration_file.empty()) {
    auto cal = load_touch_calibration(config.calibration_file);
    if (!cal) return cal.error();
    return ScanToScreen(cal->scan_to_screen);
  }
  if (config.placement) return ScanToScreen::from_placement(*config.placement);
  return Error("touch: needs a placement or a calibration_file");
}

}  // namespace fog::touch
