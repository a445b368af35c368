// Shared pieces of the render tests: one OSMesa context per process, small generated models, and
// marker finding in images.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "fog/scenes/model.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/image.hpp"
#include "fog/viewer/renderer.hpp"

namespace fog::viewer::testing {

struct Marker {
  Vec3 position_m;
  std::array<uint8_t, 3> rgb;
};

// The process's off-screen context (created on first use), or nullptr with the reason in `why`.
GlContext* offscreen(std::string* why = nullptr);

scenes::Model marker_cloud(const std::vector<Marker>& markers);
// Points on the faces of an axis-aligned cube of edge `edge_m` centred at `center`, coloured by
// position, `per_edge` points along each edge of each face.
scenes::Model cube_cloud(const Vec3& center, double edge_m, int per_edge);
// A closed box as a mesh without colours or normals (the renderer lights it).
scenes::Model lit_box(const Vec3& center, const Vec3& size_m);
// A quad with a checker texture, facing +z.
scenes::Model textured_quad(const Vec3& center, double size_m, int checks);
// A triangle with red, green and blue corners.
scenes::Model coloured_triangle(const Vec3& a, const Vec3& b, const Vec3& c);

SceneModel place(scenes::Model model, double point_size_px = 3.0,
                 scenes::PointStyle style = scenes::PointStyle::kFixed);

// Centroid of the pixels whose colour is within `tolerance` of `rgb`; nullopt when none.
std::optional<Vec2> find_colour(const Image& image, std::array<uint8_t, 3> rgb, int tolerance = 40,
                                size_t* count = nullptr);

}  // namespace fog::viewer::testing
