// The bundled default content, made by the project's own code: an acquired-looking room (textured
// walls, floor, ceiling and furniture sampled into a coloured point cloud with scanner-like noise)
// and a textured mesh sculpture that straddles the film. Deterministic for a given machine.
#pragma once

#include <filesystem>

#include "fog/core/result.hpp"
#include "fog/scenes/model.hpp"

namespace fog::scenes {

struct DefaultContentOptions {
  size_t room_points = 600000;  // points sampled on the room's surfaces
  double scan_noise_m = 0.003;  // range-like noise added to each point
  uint32_t seed = 20061008;     // RNG seed (the ICIP 2006 paper's conference date)
};

Model generate_room_cloud(const DefaultContentOptions& options = {});
// A torus knot mesh with normals, uvs and a generated texture (textures[0]).
Model generate_sculpture();

// Writes room.ply, sculpture.obj/.mtl/.png into `out_dir`, and copies installation.json and
// scene.json from `templates_dir`. Files are written atomically.
Status generate_default_content(const std::filesystem::path& out_dir, const std::filesystem::path& templates_dir,
                                const DefaultContentOptions& options = {});

}  // namespace fog::scenes
