// The emulator's world file and the ideal ranges it gives (see lms200_emulator.hpp).
#include <cmath>
#include <limits>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/units.hpp"
#include "fog/touch/lms200_emulator.hpp"

namespace fog::touch {
namespace {

// Largest range the world may describe (80 m is the LMS200's range in cm units).
constexpr double kMaxWorldRangeM = 80.0;

bool read_point(const Json& p, std::array<double, 2>& out) {
  if (!p.is_array() || p.size() != 2) return false;
  for (size_t d = 0; d < 2; ++d) {
    if (!p[d].is_number() || !std::isfinite(p[d].get<double>())) return false;
    out[d] = p[d].get<double>();
  }
  return true;
}

// Distance along the unit ray (dx, dy) from the origin to segment a-b; +inf when missed.
double ray_segment(double dx, double dy, const std::array<double, 2>& a, const std::array<double, 2>& b) {
  const double ex = b[0] - a[0], ey = b[1] - a[1];
  const double denom = dx * ey - dy * ex;
  if (std::abs(denom) < 1e-12) return std::numeric_limits<double>::infinity();
  // Solve t * d = a + s * e.
  const double t = (a[0] * ey - a[1] * ex) / denom;
  const double s = (a[0] * dy - a[1] * dx) / denom;
  if (t <= 0 || s < 0 || s > 1) return std::numeric_limits<double>::infinity();
  return t;
}

double ray_circle(double dx, double dy, const std::array<double, 2>& c, double r) {
  const double along = c[0] * dx + c[1] * dy;
  const double perp2 = c[0] * c[0] + c[1] * c[1] - along * along;
  const double r2 = r * r;
  if (perp2 > r2) return std::numeric_limits<double>::infinity();
  const double half = std::sqrt(r2 - perp2);
  const double t = along - half;
  if (t > 0) return t;
  return std::numeric_limits<double>::infinity();  // scanner inside or behind: no echo
}

}  // namespace

std::optional<std::array<double, 2>> Finger::position(double t_s) const {
  if (keys.empty() || t_s < keys.front().t_s || t_s > keys.back().t_s) return std::nullopt;
  for (size_t i = 1; i < keys.size(); ++i) {
    if (t_s <= keys[i].t_s) {
      const FingerKey& a = keys[i - 1];
      const FingerKey& b = keys[i];
      const double span = b.t_s - a.t_s;
      const double u = span > 0 ? (t_s - a.t_s) / span : 1.0;
      return std::array<double, 2>{a.pos_m[0] + u * (b.pos_m[0] - a.pos_m[0]),
                                   a.pos_m[1] + u * (b.pos_m[1] - a.pos_m[1])};
    }
  }
  return keys.back().pos_m;
}

Result<EmulatorWorld> parse_emulator_world(const std::string& text, const std::string& file_name) {
  auto json = parse_json(text, file_name);
  if (!json) return json.error();
  Diagnostics diag(file_name);
  JsonObject root(*json, "", diag);
  EmulatorWorld world;

  if (const Json* walls = root.raw("walls")) {
    if (!walls->is_array()) {
      diag.error("walls", "expected an array of polylines [[x, y], ...], got " + describe_json(*walls));
    } else {
      for (size_t i = 0; i < walls->size(); ++i) {
        const Json& line = (*walls)[i];
        const std::string path = "walls[" + std::to_string(i) + "]";
        if (!line.is_array() || line.size() < 2) {
          diag.error(path, "expected a polyline of at least 2 points [x, y], got " + describe_json(line));
          continue;
        }
        std::vector<std::array<double, 2>> points;
        for (size_t j = 0; j < line.size(); ++j) {
          std::array<double, 2> p{};
          if (!read_point(line[j], p)) {
            diag.error(path + "[" + std::to_string(j) + "]",
                       "expected a point [x, y] in metres, got " + describe_json(line[j]));
            break;
          }
          if (std::hypot(p[0], p[1]) > kMaxWorldRangeM) {
            diag.error(path + "[" + std::to_string(j) + "]", "point is farther than 80 m from the scanner");
          }
          points.push_back(p);
        }
        if (points.size() == line.size()) world.walls.push_back(std::move(points));
      }
    }
  }

  auto fingers = root.objects("fingers");
  for (auto& f : fingers) {
    Finger finger;
    f.get("radius_m", finger.radius_m, true, 0.001, 1.0);
    for (auto& k : f.objects("keys", true)) {
      FingerKey key;
      k.get("t", key.t_s, true, 0.0, 1e7);
      k.get("pos_m", key.pos_m, true, -kMaxWorldRangeM, kMaxWorldRangeM);
      k.finish();
      if (!finger.keys.empty() && key.t_s < finger.keys.back().t_s) {
        diag.error(k.path() + ".t", "key times must not decrease (" + std::to_string(key.t_s) + " after " +
                                        std::to_string(finger.keys.back().t_s) + ")");
      }
      finger.keys.push_back(key);
    }
    f.finish();
    world.fingers.push_back(std::move(finger));
  }

  root.get("noise_m", world.noise_m, false, 0.0, 0.5);
  root.get("systematic_m", world.systematic_m, false, 0.0, 0.5);
  root.get("dazzle_probability", world.dazzle_probability, false, 0.0, 1.0);
  root.get("duration_s", world.duration_s, false, 0.0, 1e7);
  root.get("max_range_m", world.max_range_m, false, 0.1, kMaxWorldRangeM);
  int seed = static_cast<int>(world.seed);
  if (root.get("seed", seed, false, 0)) world.seed = static_cast<uint32_t>(seed);
  std::string replay;
  if (root.get("replay_log", replay) && replay.empty()) diag.error("replay_log", "must not be empty");
  if (!replay.empty()) {
    std::filesystem::path p(replay);
    if (p.is_relative()) p = std::filesystem::path(file_name).parent_path() / p;
    world.replay_log = p;
  }
  if (auto variant = root.object("variant")) {
    variant->get("fov_deg", world.fov_deg, false, 100, 180);
    variant->get("resolution_deg", world.resolution_deg, false, 0.25, 1.0);
    if (world.fov_deg != 100 && world.fov_deg != 180) {
      diag.error("variant.fov_deg", "expected 100 or 180, got " + std::to_string(world.fov_deg));
    }
    const double r = world.resolution_deg;
    if (r != 0.25 && r != 0.5 && r != 1.0) {
      diag.error("variant.resolution_deg", "expected 0.25, 0.5 or 1, got " + std::to_string(r));
    } else if (r == 0.25 && world.fov_deg != 100) {
      diag.error("variant.resolution_deg", "0.25 deg needs fov_deg 100 (the LMS200 has no 180 deg / 0.25 deg variant)");
    }
    variant->finish();
  }
  root.finish();
  if (!diag.ok()) return diag.to_error();
  return world;
}

Result<EmulatorWorld> load_emulator_world(const std::filesystem::path& path) {
  auto text = read_file(path, kMaxConfigFileBytes);
  if (!text) return text.error();
  return parse_emulator_world(*text, path.string());
}

std::vector<float> simulate_ranges(const EmulatorWorld& world, double t_s, int fov_deg, double resolution_deg) {
  const int beams = static_cast<int>(std::lround(fov_deg / resolution_deg)) + 1;
  const double start_deg = (180.0 - fov_deg) / 2.0;
  std::vector<std::array<double, 2>> fingers;
  std::vector<double> radii;
  for (const auto& f : world.fingers) {
    if (auto p = f.position(t_s)) {
      fingers.push_back(*p);
      radii.push_back(f.radius_m);
    }
  }
  std::vector<float> out(static_cast<size_t>(beams));
  for (int i = 0; i < beams; ++i) {
    const double a = deg_to_rad(start_deg + i * resolution_deg);
    const double dx = std::cos(a), dy = std::sin(a);
    double best = std::numeric_limits<double>::infinity();
    for (const auto& line : world.walls) {
      for (size_t j = 1; j < line.size(); ++j) best = std::min(best, ray_segment(dx, dy, line[j - 1], line[j]));
    }
    for (size_t j = 0; j < fingers.size(); ++j) best = std::min(best, ray_circle(dx, dy, fingers[j], radii[j]));
    out[static_cast<size_t>(i)] =
        best <= world.max_range_m ? static_cast<float>(best) : std::numeric_limits<float>::infinity();
  }
  return out;
}

}  // namespace fog::touch
