// The scene file (JSON): background, the models with their poses in S, point size and style.
// A model names either a model file (`path`) or an acquisition data set (`dataset`) that the
// reconstruction library turns into a model. See docs/files.md.
#pragma once

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/scenes/model.hpp"

namespace fog::scenes {

enum class PointStyle { kFixed, kAttenuated, kRound };

// The file's axis that becomes +y of S. The rotation is the quarter (or half) turn that takes it
// there: about x for +z, -z and -y, about z for +x and -x (table in docs/files.md). So a z-up
// scanner's +y (its "forward") points away from the front viewer, and a y-down camera frame
// (OpenCV, Kinect: +z out of the lens) looks from the front viewer's side into the film.
enum class UpAxis { kPosX, kNegX, kPosY, kNegY, kPosZ, kNegZ };
// Where `fit` puts the model (after units, up axis and the fit's scale, before position_m).
enum class FitAnchor {
  kCentre,  // bounding-box centre at S's origin
  kFloor,   // centred in x and z, lowest point on the film's bottom edge (y = -screen.height_m / 2)
  kOrigin,  // the file's origin stays at S's origin (only scaled)
};
// Which extent `Fit::size_m` sets: the largest one, or the one along an axis of S (after up_axis).
enum class FitAxis { kLargest, kX, kY, kZ };
struct Fit {
  std::optional<double> size_m;  // the extent along `axis`, metres; absent = no rescaling
  FitAxis axis = FitAxis::kLargest;
  FitAnchor anchor = FitAnchor::kCentre;
};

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
  double units_m = 1.0;            // metres per file unit ("units": m, cm, mm, in or a number)
  UpAxis up_axis = UpAxis::kPosY;  // the file's up axis
  std::optional<Fit> fit;          // absent: no fitting (the file's origin, units only)
  Isometry3 transform() const;     // position_m, rotation_deg, scale only (no units, up axis, fit)
  // Model file -> S: units, then the up-axis rotation, then the fit (its scale and anchor, judged
  // on `file_bounds`, the loaded model's bounds in file units), then scale, rotation_deg and
  // position_m. `film_height_m` (screen.height_m) places the `floor` anchor. An empty or flat
  // model along the fitted extent is not rescaled. Entries without units, up_axis and fit give
  // transform(). Pure; any thread.
  Eigen::Affine3d placement(const Bounds& file_bounds, double film_height_m) const;
};

// The keys `units`, `up_axis` and `fit` as a scene entry spells them ({"units": "mm", "up_axis":
// "z", "fit": {"size_m": 1.2, "anchor": "centre"}}), for `fogscreen info --scene-entry`.
Json placement_keys_json(const ModelEntry& entry);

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
