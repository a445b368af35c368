// The one in-memory model type for point clouds and meshes: tightly packed arrays that upload to
// OpenGL without conversion. Loaded by fog/scenes/loaders.hpp, drawn by the viewer.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace fog::scenes {

struct Bounds {
  std::array<float, 3> min{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                           std::numeric_limits<float>::max()};
  std::array<float, 3> max{std::numeric_limits<float>::lowest(), std::numeric_limits<float>::lowest(),
                           std::numeric_limits<float>::lowest()};
  bool empty() const { return min[0] > max[0]; }
  void extend(float x, float y, float z);
  std::array<float, 3> center() const;
  float radius() const;  // half the diagonal
};

// An RGBA8 image, rows top to bottom (as decoded from PNG/JPEG).
struct Texture {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> rgba;  // width * height * 4
  std::string source;         // file or "embedded:<n>" for diagnostics
};

// A range of `indices` drawn with one material.
struct Submesh {
  uint32_t first_index = 0;
  uint32_t index_count = 0;
  int texture = -1;                                     // index into Model::textures, -1 = none
  std::array<float, 4> base_color{1.f, 1.f, 1.f, 1.f};  // multiplies vertex colour and texture
};

struct Model {
  std::vector<float> positions;    // x, y, z per vertex, model frame, metres
  std::vector<uint8_t> colors;     // r, g, b, a per vertex; empty = no vertex colours
  std::vector<float> normals;      // x, y, z per vertex; empty = none
  std::vector<float> uvs;          // u, v per vertex (v = 0 at the image's bottom row, as GL); empty = none
  std::vector<uint32_t> indices;   // 3 per triangle; empty = a point cloud
  std::vector<Submesh> submeshes;  // empty with indices present = one untextured submesh over all
  std::vector<Texture> textures;
  Bounds bounds;

  // What the loader saw, for `fogscreen info` and diagnostics.
  std::string format;                 // "ply binary_little_endian", "pcd binary_compressed", "obj", ...
  std::vector<std::string> metadata;  // comments, obj_info lines
  std::vector<std::string> warnings;  // one line per kind of problem, e.g. "missing texture: ..."
  size_t dropped_non_finite = 0;      // vertices dropped for NaN/inf coordinates
  // add_warning's bookkeeping: one entry per kind, `line` indexes `warnings`.
  struct WarningTally {
    std::string kind;
    std::string first_detail;
    size_t count = 0;
    size_t line = 0;
  };
  std::vector<WarningTally> warning_tally;

  size_t point_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
  bool is_mesh() const { return !indices.empty(); }
  bool has_colors() const { return !colors.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_textures() const { return !textures.empty(); }
  void recompute_bounds();
  // Records a problem of `kind` ("missing texture", "corrupt texture", "missing material",
  // "dropped faces", ...): the first of a kind adds the line "kind: detail" to `warnings`, later
  // ones only count, so the line reads "kind: first detail (N times)". Loaders call it, never
  // push a line per element.
  void add_warning(const std::string& kind, const std::string& detail);
  // Appends another model (indices and submeshes offset); textures are appended too.
  void append(const Model& other);
};

}  // namespace fog::scenes
