#include "fog/scenes/scene.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog::scenes {

namespace {

struct UnitName {
  const char* name;
  double metres;
};
constexpr UnitName kUnits[] = {{"m", 1.0}, {"cm", 0.01}, {"mm", 0.001}, {"in", 0.0254}};
constexpr const char* kUpNames[] = {"x", "-x", "y", "-y", "z", "-z"};  // in UpAxis order
constexpr const char* kAnchorNames[] = {"centre", "floor", "origin"};  // in FitAnchor order
constexpr const char* kAxisNames[] = {"largest", "x", "y", "z"};       // in FitAxis order

// The rotation taking the file's up axis to +y of S (columns: where file x, y, z go).
Mat3 up_rotation(UpAxis up) {
  Mat3 r = Mat3::Identity();
  switch (up) {
    case UpAxis::kPosY:
      r = Mat3::Identity();
      break;
    case UpAxis::kNegY:
      r << 1, 0, 0, 0, -1, 0, 0, 0, -1;
      break;  // half turn about x
    case UpAxis::kPosZ:
      r << 1, 0, 0, 0, 0, 1, 0, -1, 0;
      break;  // -90 deg about x: file z -> +y, file y -> -z
    case UpAxis::kNegZ:
      r << 1, 0, 0, 0, 0, -1, 0, 1, 0;
      break;  // +90 deg about x: file -z -> +y, file y -> +z
    case UpAxis::kPosX:
      r << 0, -1, 0, 1, 0, 0, 0, 0, 1;
      break;  // +90 deg about z: file x -> +y, file y -> -x
    case UpAxis::kNegX:
      r << 0, 1, 0, -1, 0, 0, 0, 0, 1;
      break;  // -90 deg about z: file -x -> +y, file y -> +x
  }
  return r;
}

}  // namespace

Isometry3 ModelEntry::transform() const {
  Isometry3 t = make_transform(position_m, rotation_deg);
  t.linear() *= scale;
  return t;
}

Eigen::Affine3d ModelEntry::placement(const Bounds& file_bounds, double film_height_m) const {
  // File -> upright metres: units and the up axis.
  Eigen::Affine3d upright = Eigen::Affine3d::Identity();
  upright.linear() = up_rotation(up_axis) * units_m;
  Eigen::Affine3d fitted = Eigen::Affine3d::Identity();
  if (fit && !file_bounds.empty()) {
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int corner = 0; corner < 8; ++corner) {
      const Vec3 c(corner & 1 ? file_bounds.max[0] : file_bounds.min[0],
                   corner & 2 ? file_bounds.max[1] : file_bounds.min[1],
                   corner & 4 ? file_bounds.max[2] : file_bounds.min[2]);
      const Vec3 p = upright * c;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    const Vec3 extent = hi - lo;
    double k = 1.0;
    if (fit->size_m) {
      const double e = fit->axis == FitAxis::kLargest ? extent.maxCoeff() : extent[static_cast<int>(fit->axis) - 1];
      if (e > 0 && std::isfinite(e)) k = *fit->size_m / e;
    }
    const Vec3 centre = 0.5 * (lo + hi);
    Vec3 t = Vec3::Zero();
    if (fit->anchor == FitAnchor::kCentre) t = -k * centre;
    if (fit->anchor == FitAnchor::kFloor) t = Vec3(-k * centre.x(), -0.5 * film_height_m - k * lo.y(), -k * centre.z());
    fitted.linear() = Mat3::Identity() * k;
    fitted.translation() = t;
  }
  return Eigen::Affine3d(transform().matrix()) * fitted * upright;
}

Json placement_keys_json(const ModelEntry& entry) {
  Json j = Json::object();
  bool named = false;
  for (const auto& u : kUnits) {
    if (u.metres == entry.units_m) {
      j["units"] = u.name;
      named = true;
    }
  }
  if (!named) j["units"] = entry.units_m;
  j["up_axis"] = kUpNames[static_cast<int>(entry.up_axis)];
  if (entry.fit) {
    Json f = Json::object();
    if (entry.fit->size_m) f["size_m"] = *entry.fit->size_m;
    if (entry.fit->axis != FitAxis::kLargest) f["axis"] = kAxisNames[static_cast<int>(entry.fit->axis)];
    f["anchor"] = kAnchorNames[static_cast<int>(entry.fit->anchor)];
    j["fit"] = f;
  }
  return j;
}

bool path_is_within(const std::filesystem::path& candidate, const std::filesystem::path& root) {
  const auto c = candidate.lexically_normal();
  const auto r = root.lexically_normal();
  auto ci = c.begin();
  for (auto ri = r.begin(); ri != r.end(); ++ri) {
    if (ri->empty()) continue;  // the trailing "" of a folder written with a final '/'
    if (ci == c.end() || *ci != *ri) return false;
    ++ci;
  }
  return true;
}

namespace {

// Resolves a model's `path` / `dataset` against the scene folder and checks it against the policy.
std::filesystem::path resolve_asset(JsonObject& m, const char* key, const std::string& value,
                                    const std::filesystem::path& dir, const AssetPathPolicy& policy) {
  auto resolved = (dir / value).lexically_normal();
  if (policy.allow_outside || path_is_within(resolved, dir)) return resolved;
  for (const auto& root : policy.extra_roots) {
    if (path_is_within(resolved, root)) return resolved;
  }
  std::string allowed = "\"" + dir.string() + "\"";
  for (const auto& root : policy.extra_roots) allowed += ", \"" + root.string() + "\"";
  m.error(key, "\"" + value + "\" resolves to " + resolved.string() + ", outside the folders a scene may read (" +
                   allowed + "); list its folder in the installation's \"asset_roots\" or set \"allow_paths_outside\"");
  return {};
}

// `units`, `up_axis` and `fit` of one entry.
void parse_placement(JsonObject& m, ModelEntry& e) {
  if (const Json* units = m.raw("units")) {
    if (units->is_number()) {
      const double v = units->get<double>();
      if (std::isfinite(v) && v >= 1e-9 && v <= 1e9) {
        e.units_m = v;
      } else {
        m.error("units", "expected metres per file unit between 1e-9 and 1e9, got " + describe_json(*units));
      }
    } else {
      const auto* u = units->is_string() ? std::find_if(std::begin(kUnits), std::end(kUnits),
                                                        [&](const UnitName& n) { return *units == n.name; })
                                         : std::end(kUnits);
      if (u == std::end(kUnits)) {
        m.error("units", "expected \"m\", \"cm\", \"mm\", \"in\" or a number of metres per file unit, got " +
                             describe_json(*units));
      } else {
        e.units_m = u->metres;
      }
    }
  }
  std::string up = "y";
  if (m.get_enum("up_axis", up, {std::begin(kUpNames), std::end(kUpNames)})) {
    e.up_axis = static_cast<UpAxis>(std::find(std::begin(kUpNames), std::end(kUpNames), up) - std::begin(kUpNames));
  }
  if (auto f = m.object("fit")) {
    Fit fit;
    double size = 0;
    if (f->get("size_m", size, false, 1e-6, 1e5)) fit.size_m = size;
    std::string axis = "largest", anchor = "centre";
    if (f->get_enum("axis", axis, {std::begin(kAxisNames), std::end(kAxisNames)})) {
      fit.axis =
          static_cast<FitAxis>(std::find(std::begin(kAxisNames), std::end(kAxisNames), axis) - std::begin(kAxisNames));
    }
    if (f->get_enum("anchor", anchor, {std::begin(kAnchorNames), std::end(kAnchorNames)})) {
      fit.anchor = static_cast<FitAnchor>(std::find(std::begin(kAnchorNames), std::end(kAnchorNames), anchor) -
                                          std::begin(kAnchorNames));
    }
    f->finish();
    e.fit = fit;
  }
}

}  // namespace

Result<Scene> parse_scene(const std::string& text, const std::filesystem::path& path, const AssetPathPolicy& paths) {
  auto json = parse_json(text, path.string());
  if (!json) return json.error();
  Diagnostics diag(path.string());
  JsonObject root(*json, "", diag);
  Scene scene;
  scene.file = std::filesystem::absolute(path).lexically_normal();
  const auto dir = scene.file.parent_path();
  int version = 1;
  get_version(root, "version", version, 1, false);
  scene.name = path.stem().string();
  root.get("name", scene.name);
  root.get("background", scene.background, false, 0.0, 1.0);
  std::array<double, 3> light{scene.light_dir.x(), scene.light_dir.y(), scene.light_dir.z()};
  if (root.get("light_dir", light, false, -1e3, 1e3)) {
    Vec3 l(light[0], light[1], light[2]);
    if (l.norm() < 1e-9) {
      root.error("light_dir", "must not be the zero vector");
    } else {
      scene.light_dir = l.normalized();
    }
  }
  for (auto& m : root.objects("models", true)) {
    ModelEntry e;
    std::string p, ds;
    bool has_path = m.get("path", p);
    bool has_ds = m.get("dataset", ds);
    if (has_path == has_ds) {
      m.error("", has_path ? "give either \"path\" or \"dataset\", not both"
                           : "needs \"path\" (a model file) or \"dataset\" (an acquisition data set)");
    }
    if (has_path) e.path = resolve_asset(m, "path", p, dir, paths);
    if (has_ds) {
      e.dataset = resolve_asset(m, "dataset", ds, dir, paths);
      m.get_enum("flow", e.flow, {"laser", "stereo"});
      if (const Json* params = m.raw("params")) {
        if (params->is_object()) {
          // Moved out of the parsed tree (ours, and mutable: only the view is const) rather than
          // copied, since a copy walks untrusted input recursively.
          e.params = std::move(const_cast<Json&>(*params));
        } else {
          m.error("params", "must be an object of the flow's parameters");
        }
      }
    } else {
      for (const char* key : {"flow", "params"}) {
        if (!m.has(key)) continue;
        m.error(key, "only meaningful with \"dataset\"");
        m.allow(key);
      }
    }
    e.name = has_path ? e.path.stem().string() : e.dataset.filename().string();
    m.get("name", e.name);
    std::array<double, 3> pos{0, 0, 0}, rot{0, 0, 0};
    m.get("position_m", pos, false, -1e5, 1e5);
    m.get("rotation_deg", rot, false, -3600, 3600);
    e.position_m = Vec3(pos[0], pos[1], pos[2]);
    e.rotation_deg = Vec3(rot[0], rot[1], rot[2]);
    m.get("scale", e.scale, false, 1e-6, 1e6);
    parse_placement(m, e);
    m.get("point_size_px", e.point_size_px, false, 0.1, 256);
    std::string style = "round";
    if (m.get_enum("point_style", style, {"fixed", "attenuated", "round"})) {
      e.point_style = style == "fixed"        ? PointStyle::kFixed
                      : style == "attenuated" ? PointStyle::kAttenuated
                                              : PointStyle::kRound;
    }
    m.finish();
    scene.models.push_back(std::move(e));
  }
  root.finish();
  if (!diag.ok()) return diag.to_error();
  return scene;
}

Result<Scene> load_scene(const std::filesystem::path& path, const AssetPathPolicy& paths) {
  auto text = read_file(path, kMaxConfigFileBytes);
  if (!text) return text.error();
  return parse_scene(*text, path, paths);
}

}  // namespace fog::scenes
