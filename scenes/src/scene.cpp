#include "fog/scenes/scene.hpp"

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog::scenes {

Isometry3 ModelEntry::transform() const {
  Isometry3 t = make_transform(position_m, rotation_deg);
  t.linear() *= scale;
  return t;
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
