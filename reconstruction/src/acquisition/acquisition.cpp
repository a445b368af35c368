#include "fog/reconstruction/acquisition.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <system_error>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/units.hpp"
#include "fog/core/config_version.hpp"

namespace fog::reconstruction {
namespace {

namespace fs = std::filesystem;
constexpr const char* kFormatName = "fog-acquisition";

// Parses one number starting at `pos` (skipping spaces); false at end of line or on garbage.
bool next_number(std::string_view line, size_t& pos, double& out) {
  while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
  if (pos >= line.size()) return false;
  const char* begin = line.data() + pos;
  const char* end = line.data() + line.size();
  auto [ptr, ec] = std::from_chars(begin, end, out);
  if (ec != std::errc() || (ptr != end && *ptr != ' ' && *ptr != '\t' && *ptr != '\r')) return false;
  pos = static_cast<size_t>(ptr - line.data());
  return true;
}

bool at_line_end(std::string_view line, size_t pos) {
  while (pos < line.size() && (line[pos] == ' ' || line[pos] == '\t' || line[pos] == '\r')) ++pos;
  return pos >= line.size();
}

// Calls fn(line_number, line) for each non-empty, non-comment line; stops at the first error.
template <class Fn>
Status for_each_line(const std::string& text, Fn&& fn) {
  size_t start = 0;
  int line_no = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    ++line_no;
    std::string_view line(text.data() + start, end - start);
    start = end + 1;
    size_t first = line.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || line[first] == '#') continue;
    if (auto st = fn(line_no, line); !st) return st;
  }
  return Status::Ok();
}

Error line_error(const fs::path& file, int line, const std::string& what) {
  return Error(file.string() + ":" + std::to_string(line) + ": " + what);
}

Result<std::vector<LaserScan>> read_scans(const fs::path& path, int beams) {
  auto text = read_file_maybe_gzip(path);
  if (!text) return text.error();
  std::vector<LaserScan> scans;
  double last_stamp = -std::numeric_limits<double>::infinity();
  auto st = for_each_line(*text, [&](int line_no, std::string_view line) -> Status {
    size_t pos = 0;
    LaserScan scan;
    if (!next_number(line, pos, scan.stamp_s) || !std::isfinite(scan.stamp_s)) {
      return line_error(path, line_no, "expected a time stamp (seconds) first");
    }
    if (scan.stamp_s <= last_stamp) return line_error(path, line_no, "time stamps must increase");
    last_stamp = scan.stamp_s;
    scan.range_m.reserve(static_cast<size_t>(beams));
    double r = 0;
    for (int i = 0; i < beams; ++i) {
      if (!next_number(line, pos, r)) {
        return line_error(path, line_no,
                          "expected " + std::to_string(beams) + " ranges, reading " + std::to_string(i + 1) +
                              " is missing or not a number");
      }
      if (!(r >= 0) || !std::isfinite(r)) {
        return line_error(path, line_no, "range " + std::to_string(i + 1) + " must be >= 0 metres");
      }
      scan.range_m.push_back(static_cast<float>(r));
    }
    if (!at_line_end(line, pos)) {
      return line_error(path, line_no, "more than " + std::to_string(beams) + " ranges");
    }
    scans.push_back(std::move(scan));
    return Status::Ok();
  });
  if (!st) return st.error();
  return scans;
}

Status write_scans(const fs::path& path, const LaserSensor& sensor) {
  std::string out = "# fog-acquisition scans of " + sensor.name + ": stamp_s then " +
                    std::to_string(sensor.beam_count) + " ranges in metres (0 = no return)\n";
  out.reserve(sensor.scans.size() * static_cast<size_t>(sensor.beam_count) * 6 + 64);
  char buf[32];
  for (const auto& scan : sensor.scans) {
    if (static_cast<int>(scan.range_m.size()) != sensor.beam_count) {
      return Error(path.string() + ": scan at " + std::to_string(scan.stamp_s) + " s has " +
                   std::to_string(scan.range_m.size()) + " ranges, sensor has " + std::to_string(sensor.beam_count) +
                   " beams");
    }
    std::snprintf(buf, sizeof buf, "%.6f", scan.stamp_s);
    out += buf;
    for (float r : scan.range_m) {
      if (r <= 0) {
        out += " 0";
      } else {
        std::snprintf(buf, sizeof buf, " %.3f", static_cast<double>(r));
        out += buf;
      }
    }
    out += '\n';
  }
  return write_file_atomic(path, out);
}

Json mount_json(const Isometry3& t) {
  Vec3 e = t.linear().eulerAngles(2, 1, 0);  // R = Rz(e0) Ry(e1) Rx(e2), as make_transform
  return {{"position_m", {t.translation().x(), t.translation().y(), t.translation().z()}},
          {"rotation_deg", {rad_to_deg(e[2]), rad_to_deg(e[1]), rad_to_deg(e[0])}}};
}

void read_mount(JsonObject& o, Isometry3& out) {
  std::array<double, 3> p{0, 0, 0}, r{0, 0, 0};
  o.get("position_m", p, true);
  o.get("rotation_deg", r, true, -360, 360);
  out = make_transform(Vec3(p[0], p[1], p[2]), Vec3(r[0], r[1], r[2]));
}

// Relative paths in the file must stay inside the data set.
bool safe_relative(const std::string& rel) {
  fs::path p(rel);
  if (rel.empty() || p.is_absolute()) return false;
  for (const auto& part : p) {
    if (part == "..") return false;
  }
  return true;
}

}  // namespace

std::vector<Vec3> LaserSensor::points(const LaserScan& scan) const {
  std::vector<Vec3> out;
  out.reserve(scan.range_m.size());
  for (size_t i = 0; i < scan.range_m.size(); ++i) {
    double r = scan.range_m[i];
    if (!(r > 0) || r >= max_range_m) continue;
    double a = beam_angle(static_cast<int>(i));
    out.emplace_back(r * std::cos(a), r * std::sin(a), 0.0);
  }
  return out;
}

const LaserSensor* AcquisitionDataset::find_laser(const std::string& name) const {
  for (const auto& l : lasers) {
    if (l.name == name) return &l;
  }
  return nullptr;
}

const LaserSensor* AcquisitionDataset::localization_laser() const {
  for (const auto& l : lasers) {
    if (l.role == "localization") return &l;
  }
  return nullptr;
}

Result<AcquisitionDataset> load_acquisition(const fs::path& dir) {
  fs::path file = dir / kAcquisitionFileName;
  auto json = read_json_file(file);
  if (!json) return json.error();
  Diagnostics diag(file.string());
  JsonObject root(*json, "", diag);
  AcquisitionDataset ds;
  ds.dir = dir;
  std::string format;
  int version = 0;
  root.get("format", format, true);
  if (!format.empty() && format != kFormatName)
    root.error("format", "expected \"" + std::string(kFormatName) + "\", got \"" + format + "\"");
  get_version(root, "version", version, kAcquisitionFormatVersion, true, kAcquisitionFormatVersion);
  root.get("description", ds.description);

  struct PendingScans {
    size_t sensor;
    fs::path path;
    std::string field;
  };
  std::vector<PendingScans> pending;
  for (auto& l : root.objects("lasers", true)) {
    LaserSensor s;
    l.get("name", s.name, true);
    l.get_enum("role", s.role, {"localization", "geometry"}, true);
    read_mount(l, s.mount);
    l.get("beam_count", s.beam_count, true, 1, 100000);
    double start_deg = rad_to_deg(s.start_angle_rad), step_deg = rad_to_deg(s.angle_step_rad);
    l.get("start_angle_deg", start_deg, true, -360, 360);
    l.get("angle_step_deg", step_deg, true, -360, 360);
    if (step_deg == 0) l.error("angle_step_deg", "must not be 0");
    s.start_angle_rad = deg_to_rad(start_deg);
    s.angle_step_rad = deg_to_rad(step_deg);
    l.get("max_range_m", s.max_range_m, true, 1e-3);
    l.get("range_noise_m", s.range_noise_m, false, 0);
    std::string scans;
    if (l.get("scans", scans, true)) {
      if (!safe_relative(scans)) {
        l.error("scans", "must be a relative path inside the data set, got \"" + scans + "\"");
      } else {
        pending.push_back({ds.lasers.size(), dir / scans, l.child_path("scans")});
      }
    }
    for (const auto& other : ds.lasers) {
      if (other.name == s.name) l.error("name", "duplicate sensor name \"" + s.name + "\"");
    }
    l.finish();
    ds.lasers.push_back(std::move(s));
  }
  if (auto c = root.object("camera")) {
    PanoramicCamera cam;
    c->get("name", cam.name);
    read_mount(*c, cam.mount);
    if (auto m = c->object("model", true)) {
      auto& mod = cam.model;
      m->get("width_px", mod.width_px, true, 1);
      m->get("height_px", mod.height_px, true, 1);
      std::array<double, 2> center{mod.center_u_px, mod.center_v_px};
      m->get("center_px", center, true);
      mod.center_u_px = center[0];
      mod.center_v_px = center[1];
      m->get("elevation_coeffs", mod.elevation_coeffs, true);
      m->get("min_radius_px", mod.min_radius_px, true, 0);
      m->get("max_radius_px", mod.max_radius_px, true, 0);
      double offset_deg = 0;
      m->get("azimuth_offset_deg", offset_deg, false, -360, 360);
      mod.azimuth_offset_rad = deg_to_rad(offset_deg);
      m->get("mirrored", mod.mirrored);
      if (m->diagnostics().ok()) {
        if (auto st = mod.validate(); !st) diag.error(m->path(), st.error().message);
      }
      m->finish();
    }
    double last = -std::numeric_limits<double>::infinity();
    for (auto& f : c->objects("frames", true)) {
      PanoramaFrame frame;
      std::string rel;
      f.get("stamp_s", frame.stamp_s, true);
      if (frame.stamp_s <= last) f.error("stamp_s", "time stamps must increase");
      last = frame.stamp_s;
      if (f.get("file", rel, true)) {
        if (!safe_relative(rel)) {
          f.error("file", "must be a relative path inside the data set, got \"" + rel + "\"");
        } else if (!fs::exists(dir / rel)) {
          f.error("file", "image " + (dir / rel).string() + " does not exist");
        }
        frame.file = dir / rel;
      }
      f.finish();
      cam.frames.push_back(frame);
    }
    c->finish();
    ds.camera = std::move(cam);
  }
  fs::path trajectory_file, geometry_file;
  if (auto g = root.object("ground_truth")) {
    std::string rel;
    if (g->get("trajectory", rel)) {
      if (safe_relative(rel)) {
        trajectory_file = dir / rel;
      } else {
        g->error("trajectory", "must be a relative path inside the data set");
      }
    }
    rel.clear();
    if (g->get("geometry", rel)) {
      if (safe_relative(rel)) {
        geometry_file = dir / rel;
      } else {
        g->error("geometry", "must be a relative path inside the data set");
      }
    }
    g->finish();
  }
  root.finish();
  if (!diag.ok()) return diag.to_error();

  for (const auto& p : pending) {
    auto scans = read_scans(p.path, ds.lasers[p.sensor].beam_count);
    if (!scans) return scans.error().with_context(file.string() + ": " + p.field);
    ds.lasers[p.sensor].scans = std::move(*scans);
  }
  if (!trajectory_file.empty()) {
    auto t = read_trajectory(trajectory_file);
    if (!t) return t.error().with_context(file.string() + ": ground_truth.trajectory");
    ds.ground_truth.trajectory = std::move(*t);
  }
  if (!geometry_file.empty()) {
    auto g = SyntheticScene::load(geometry_file);
    if (!g) return g.error().with_context(file.string() + ": ground_truth.geometry");
    ds.ground_truth.geometry = std::move(*g);
  }
  return ds;
}

Status save_acquisition(const AcquisitionDataset& ds, const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir / "scans", ec);
  if (ec) return Error(dir.string() + ": cannot create folder: " + ec.message());
  Json j;
  j["format"] = kFormatName;
  j["version"] = kAcquisitionFormatVersion;
  j["description"] = ds.description;
  Json lasers = Json::array();
  for (const auto& s : ds.lasers) {
    Json l = mount_json(s.mount);
    l["name"] = s.name;
    l["role"] = s.role;
    l["beam_count"] = s.beam_count;
    l["start_angle_deg"] = rad_to_deg(s.start_angle_rad);
    l["angle_step_deg"] = rad_to_deg(s.angle_step_rad);
    l["max_range_m"] = s.max_range_m;
    l["range_noise_m"] = s.range_noise_m;
    std::string rel = "scans/" + s.name + ".txt";
    l["scans"] = rel;
    if (auto st = write_scans(dir / rel, s); !st) return st;
    lasers.push_back(l);
  }
  j["lasers"] = lasers;
  if (ds.camera) {
    const auto& cam = *ds.camera;
    const auto& m = cam.model;
    Json c = mount_json(cam.mount);
    c["name"] = cam.name;
    c["model"] = {{"width_px", m.width_px},
                  {"height_px", m.height_px},
                  {"center_px", {m.center_u_px, m.center_v_px}},
                  {"elevation_coeffs", m.elevation_coeffs},
                  {"min_radius_px", m.min_radius_px},
                  {"max_radius_px", m.max_radius_px},
                  {"azimuth_offset_deg", rad_to_deg(m.azimuth_offset_rad)},
                  {"mirrored", m.mirrored}};
    Json frames = Json::array();
    for (const auto& f : cam.frames) {
      fs::path rel =
          f.file.is_absolute() || f.file.string().rfind(dir.string(), 0) == 0 ? fs::relative(f.file, dir, ec) : f.file;
      if (ec || !safe_relative(rel.generic_string())) {
        return Error(dir.string() + ": panorama " + f.file.string() + " lies outside the data set");
      }
      frames.push_back({{"stamp_s", f.stamp_s}, {"file", rel.generic_string()}});
    }
    c["frames"] = frames;
    j["camera"] = c;
  }
  Json gt = Json::object();
  if (!ds.ground_truth.trajectory.empty()) {
    fs::create_directories(dir / "ground_truth", ec);
    if (auto st = write_trajectory(dir / "ground_truth/trajectory.txt", ds.ground_truth.trajectory); !st) return st;
    gt["trajectory"] = "ground_truth/trajectory.txt";
  }
  if (ds.ground_truth.geometry) {
    fs::create_directories(dir / "ground_truth", ec);
    if (auto st = ds.ground_truth.geometry->save(dir / "ground_truth/geometry.json"); !st) return st;
    gt["geometry"] = "ground_truth/geometry.json";
  }
  if (!gt.empty()) j["ground_truth"] = gt;
  return write_file_atomic(dir / kAcquisitionFileName, j.dump(2) + "\n");
}

std::optional<Pose2> interpolate_pose(const std::vector<TimedPose2>& traj, double t, double max_extrapolation_s) {
  if (traj.empty()) return std::nullopt;
  if (t <= traj.front().stamp_s) {
    if (traj.front().stamp_s - t > max_extrapolation_s) return std::nullopt;
    return traj.front().pose;
  }
  if (t >= traj.back().stamp_s) {
    if (t - traj.back().stamp_s > max_extrapolation_s) return std::nullopt;
    return traj.back().pose;
  }
  auto it = std::upper_bound(traj.begin(), traj.end(), t, [](double v, const TimedPose2& p) { return v < p.stamp_s; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  double span = b.stamp_s - a.stamp_s;
  double f = span > 0 ? (t - a.stamp_s) / span : 0.0;
  Pose2 out;
  out.x = a.pose.x + f * (b.pose.x - a.pose.x);
  out.y = a.pose.y + f * (b.pose.y - a.pose.y);
  out.theta = wrap_angle(a.pose.theta + f * wrap_angle(b.pose.theta - a.pose.theta));
  return out;
}

Isometry3 cart_to_world(const Pose2& cart) {
  Isometry3 t = Isometry3::Identity();
  t.linear() = Eigen::AngleAxisd(cart.theta, Vec3::UnitZ()).toRotationMatrix();
  t.translation() = Vec3(cart.x, cart.y, 0);
  return t;
}

Status write_trajectory(const fs::path& path, const std::vector<TimedPose2>& poses) {
  std::string out = "# timestamp x y theta (seconds, metres, radians)\n";
  char buf[128];
  for (const auto& p : poses) {
    std::snprintf(buf, sizeof buf, "%.6f %.6f %.6f %.6f\n", p.stamp_s, p.pose.x, p.pose.y, p.pose.theta);
    out += buf;
  }
  if (auto st = write_file_atomic(path, out); !st) return st.error().with_context(path.string());
  return Status::Ok();
}

Result<std::vector<TimedPose2>> read_trajectory(const fs::path& path) {
  auto text = read_file_maybe_gzip(path);
  if (!text) return text.error();
  std::vector<TimedPose2> out;
  auto st = for_each_line(*text, [&](int line_no, std::string_view line) -> Status {
    size_t pos = 0;
    double v[4];
    for (double& x : v) {
      if (!next_number(line, pos, x) || !std::isfinite(x)) {
        return line_error(path, line_no, "expected four numbers: timestamp x y theta");
      }
    }
    if (!at_line_end(line, pos)) return line_error(path, line_no, "expected four numbers: timestamp x y theta");
    if (!out.empty() && v[0] < out.back().stamp_s) return line_error(path, line_no, "time stamps must not decrease");
    out.push_back({v[0], Pose2{v[1], v[2], v[3]}});
    return Status::Ok();
  });
  if (!st) return st.error();
  return out;
}

}  // namespace fog::reconstruction
