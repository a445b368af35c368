// The scene file (JSON): background, the models with their poses in S, point size and style.
// A model names either a model file (`path`) or an acquisition data set (`dataset`) that the
// reconstruction library turns into a model. See docs/files.md.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::scenes {

enum class PointStyle { kFixed, kAttenuated, kRound };

struct ModelEntry {
  std::filesystem::path path;     // resolved against the scene file's folder; empty when `dataset`
  std::filesystem::path dataset;  // acquisition data set folder; empty when `path`
  std::string flow = "laser";     // with `dataset`: "laser" or "stereo"
  Json params = Json::object();   // with `dataset`: the flow's parameters (docs/reconstruction.md, docs/stereo.md)
  std::string name;               // defaults to the file's stem
  Vec3 position_m{0, 0, 0};
  Vec3 rotation_deg{0, 0, 0};  // applied x, then y, then z
  double scale = 1.0;
  double point_size_px = 2.0;
  PointStyle point_style = PointStyle::kRound;
  Isometry3 transform() const;  // model -> S
};

struct Scene {
  std::filesystem::path file;
  std::string name;
  std::array<double, 3> background{0.0, 0.0, 0.0};
  Vec3 light_dir{0.3, 0.8, 0.5};  // direction towards the light, S, for meshes without colours
  std::vector<ModelEntry> models;
};

// Where a scene's `path` and `dataset` entries may point. By default only inside the scene file's
// own folder (after resolving "..", on the path as written: links placed inside the folder are the
// operator's and are followed when the file is opened). An installation widens this with
// `asset_roots` or `allow_paths_outside` (docs/files.md).
struct AssetPathPolicy {
  bool allow_outside = false;                      // no check at all
  std::vector<std::filesystem::path> extra_roots;  // absolute folders also allowed
};

// Reads a scene file. A model path outside the allowed folders is an error naming the scene file,
// `models[i].path` (or `.dataset`) and the folders allowed.
Result<Scene> load_scene(const std::filesystem::path& path, const AssetPathPolicy& paths = {});
Result<Scene> parse_scene(const std::string& text, const std::filesystem::path& path,
                          const AssetPathPolicy& paths = {});
// True when `candidate` (absolute, normalised) is `root` or inside it, compared lexically.
bool path_is_within(const std::filesystem::path& candidate, const std::filesystem::path& root);

}  // namespace fog::scenes
