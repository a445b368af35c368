// Synthetic geometry made of textured planar rectangles: the ground truth of a simulated
// acquisition run (docs/acquisition.md, ground_truth/geometry.json). The simulator ray-casts it to
// make laser scans and panoramas; evaluations measure point-to-surface distances against it.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog::reconstruction {

// Procedural texture of a surface, evaluated in the quad's own (a, b) metres.
struct SyntheticMaterial {
  std::string name;
  std::string pattern = "checker";                // "plain", "checker", "stripes", "bricks", "noise"
  std::array<uint8_t, 3> color_a{200, 200, 200};  // sRGB
  std::array<uint8_t, 3> color_b{60, 60, 60};
  double scale_m = 0.25;  // pattern period
};

// The rectangle origin + a * edge_u + b * edge_v, a, b in [0, 1], seen from both sides.
struct SyntheticQuad {
  Vec3 origin = Vec3::Zero();  // world frame, metres (z up, floor at z = 0)
  Vec3 edge_u = Vec3::UnitX();
  Vec3 edge_v = Vec3::UnitY();
  int material = 0;  // index into SyntheticScene::materials
};

struct RayHit {
  double distance_m = 0;  // along the unit ray
  int quad = -1;
  double a = 0, b = 0;  // position on the quad in [0, 1]
};

// Owns the quads and an acceleration structure built by finalize(). Read-only use (raycast,
// distance, color_at) is thread-safe after finalize().
class SyntheticScene {
 public:
  std::vector<SyntheticMaterial> materials;
  std::vector<SyntheticQuad> quads;

  // Builds the bounding-volume hierarchy; call after changing `quads`.
  void finalize();
  // Nearest hit of the ray origin + t * dir (dir unit length), t in (min_m, max_m]; nullopt if none.
  std::optional<RayHit> raycast(const Vec3& origin, const Vec3& dir, double max_m, double min_m = 1e-6) const;
  // Distance from a point to the nearest quad (metres).
  double distance(const Vec3& p) const;
  // Texture colour at a hit (sRGB).
  std::array<uint8_t, 3> color_at(const RayHit& hit) const;

  // JSON file round trip ({"format": "fog-synthetic-scene", "version": 1, ...}); errors name the
  // file and the field (e.g. "quads[3].material: index 9 out of range").
  Status save(const std::filesystem::path& path) const;
  static Result<SyntheticScene> load(const std::filesystem::path& path);

  SyntheticScene();
  ~SyntheticScene();
  SyntheticScene(const SyntheticScene& other);
  SyntheticScene& operator=(const SyntheticScene& other);
  SyntheticScene(SyntheticScene&&) noexcept;
  SyntheticScene& operator=(SyntheticScene&&) noexcept;

 private:
  struct Bvh;
  std::unique_ptr<Bvh> bvh_;
};

// The default building of `fogscreen simulate-acquisition`: a hallway with rooms on both sides,
// doors, furniture (tables, cupboards, pillars), floor and ceiling, each with its own texture.
SyntheticScene make_synthetic_building();

}  // namespace fog::reconstruction
