#include "render_fixtures.hpp"

#include <cmath>

namespace fog::viewer::testing {

GlContext* offscreen(std::string* why) {
  static std::string error;
  static std::unique_ptr<GlContext> context = [] {
    auto c = create_offscreen_context();
    if (!c) {
      error = c.error().message;
      return std::unique_ptr<GlContext>();
    }
    return std::move(*c);
  }();
  if (why) *why = error;
  if (context) (void)context->make_current();
  return context.get();
}

scenes::Model marker_cloud(const std::vector<Marker>& markers) {
  scenes::Model m;
  for (const auto& k : markers) {
    for (int a = 0; a < 3; ++a) m.positions.push_back(float(k.position_m[a]));
    m.colors.insert(m.colors.end(), {k.rgb[0], k.rgb[1], k.rgb[2], 255});
  }
  return m;
}

scenes::Model cube_cloud(const Vec3& center, double edge_m, int per_edge) {
  scenes::Model m;
  const double h = edge_m / 2;
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      for (int i = 0; i < per_edge; ++i) {
        for (int j = 0; j < per_edge; ++j) {
          Vec3 p;
          const double u = -h + edge_m * (i + 0.5) / per_edge, v = -h + edge_m * (j + 0.5) / per_edge;
          p[axis] = sign * h;
          p[(axis + 1) % 3] = u;
          p[(axis + 2) % 3] = v;
          const Vec3 c = (p / edge_m + Vec3(0.5, 0.5, 0.5)) * 255.0;
          p += center;
          for (int a = 0; a < 3; ++a) m.positions.push_back(float(p[a]));
          m.colors.insert(m.colors.end(), {uint8_t(c.x()), uint8_t(c.y()), uint8_t(c.z()), 255});
        }
      }
    }
  }
  return m;
}

scenes::Model lit_box(const Vec3& center, const Vec3& size_m) {
  scenes::Model m;
  const Vec3 h = size_m / 2;
  // Four vertices per face so the computed normals stay flat per face.
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      const uint32_t base = uint32_t(m.point_count());
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (auto [su, sv] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        Vec3 p = center;
        p[axis] += sign * h[axis];
        p[u] += su * h[u];
        p[v] += sv * h[v];
        for (int a = 0; a < 3; ++a) m.positions.push_back(float(p[a]));
      }
      if (sign > 0) {
        m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
      } else {
        m.indices.insert(m.indices.end(), {base, base + 2, base + 1, base, base + 3, base + 2});
      }
    }
  }
  return m;
}

scenes::Model textured_quad(const Vec3& center, double size_m, int checks) {
  scenes::Model m;
  const double h = size_m / 2;
  for (auto [x, y] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
    m.positions.insert(m.positions.end(), {float(center.x() + x * h), float(center.y() + y * h), float(center.z())});
    m.uvs.insert(m.uvs.end(), {x > 0 ? 1.f : 0.f, y > 0 ? 1.f : 0.f});
  }
  m.indices = {0, 1, 2, 0, 2, 3};
  scenes::Texture t;
  t.width = t.height = checks * 8;
  t.source = "checker";
  for (int y = 0; y < t.height; ++y) {
    for (int x = 0; x < t.width; ++x) {
      const bool on = ((x / 8) + (y / 8)) % 2 == 0;
      // The top row of the image is yellow-tinted so orientation shows in the goldens.
      const uint8_t r = on ? 230 : 30, g = on ? 230 : 30, b = y < 8 ? 0 : (on ? 230 : 30);
      t.rgba.insert(t.rgba.end(), {r, g, b, 255});
    }
  }
  m.textures.push_back(std::move(t));
  m.submeshes.push_back({0, 6, 0, {1, 1, 1, 1}});
  return m;
}

scenes::Model coloured_triangle(const Vec3& a, const Vec3& b, const Vec3& c) {
  scenes::Model m;
  for (const Vec3* p : {&a, &b, &c}) {
    for (int k = 0; k < 3; ++k) m.positions.push_back(float((*p)[k]));
  }
  m.colors = {255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255};
  m.indices = {0, 1, 2};
  return m;
}

SceneModel place(scenes::Model model, double point_size_px, scenes::PointStyle style) {
  model.recompute_bounds();
  SceneModel s;
  s.name = "test";
  s.model = std::make_shared<const scenes::Model>(std::move(model));
  s.point_size_px = point_size_px;
  s.point_style = style;
  return s;
}

std::optional<Vec2> find_colour(const Image& image, std::array<uint8_t, 3> rgb, int tolerance, size_t* count) {
  Vec2 sum(0, 0);
  size_t n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      if (std::abs(p[0] - rgb[0]) <= tolerance && std::abs(p[1] - rgb[1]) <= tolerance &&
          std::abs(p[2] - rgb[2]) <= tolerance) {
        sum += Vec2(x + 0.5, y + 0.5);
        ++n;
      }
    }
  }
  if (count) *count = n;
  if (n == 0) return std::nullopt;
  return sum / double(n);
}

}  // namespace fog::viewer::testing
