#include "fog/scenes/model.hpp"

#include <algorithm>
#include <cmath>

namespace fog::scenes {

void Bounds::extend(float x, float y, float z) {
  min[0] = std::min(min[0], x);
  min[1] = std::min(min[1], y);
  min[2] = std::min(min[2], z);
  max[0] = std::max(max[0], x);
  max[1] = std::max(max[1], y);
  max[2] = std::max(max[2], z);
}

std::array<float, 3> Bounds::center() const {
  if (empty()) return {0, 0, 0};
  return {(min[0] + max[0]) * 0.5f, (min[1] + max[1]) * 0.5f, (min[2] + max[2]) * 0.5f};
}

float Bounds::radius() const {
  if (empty()) return 0;
  float dx = max[0] - min[0], dy = max[1] - min[1], dz = max[2] - min[2];
  return 0.5f * std::sqrt(dx * dx + dy * dy + dz * dz);
}

void Model::recompute_bounds() {
  bounds = Bounds{};
  for (size_t i = 0; i + 2 < positions.size(); i += 3) bounds.extend(positions[i], positions[i + 1], positions[i + 2]);
}

void Model::add_warning(const std::string& kind, const std::string& detail) {
  for (auto& t : warning_tally) {
    if (t.kind != kind) continue;
    ++t.count;
    warnings[t.line] = kind + ": " + t.first_detail + " (" + std::to_string(t.count) + " times)";
    return;
  }
  warning_tally.push_back({kind, detail, 1, warnings.size()});
  warnings.push_back(kind + ": " + detail);
}

void Model::append(const Model& o) {
  const auto base = static_cast<uint32_t>(point_count());
  const size_t n_before = point_count();
  auto pad = [&](auto& vec, size_t per_vertex, auto fill, bool other_has) {
    if (vec.empty() && !other_has) return;
    vec.resize(n_before * per_vertex, fill);
  };
  // Keep per-vertex attributes aligned when only one side has them.
  pad(colors, 4, uint8_t{255}, o.has_colors());
  pad(normals, 3, 0.f, o.has_normals());
  pad(uvs, 2, 0.f, !o.uvs.empty());
  positions.insert(positions.end(), o.positions.begin(), o.positions.end());
  auto take = [&](auto& dst, const auto& src, size_t per_vertex, auto fill) {
    if (dst.empty() && src.empty()) return;
    if (src.empty()) {
      dst.resize(point_count() * per_vertex, fill);
    } else {
      dst.insert(dst.end(), src.begin(), src.end());
    }
  };
  take(colors, o.colors, 4, uint8_t{255});
  take(normals, o.normals, 3, 0.f);
  take(uvs, o.uvs, 2, 0.f);
  if (o.is_mesh()) {
    if (submeshes.empty() && !indices.empty())
      submeshes.push_back({0, static_cast<uint32_t>(indices.size()), -1, {1, 1, 1, 1}});
    const auto first = static_cast<uint32_t>(indices.size());
    const int tex_base = static_cast<int>(textures.size());
    for (uint32_t i : o.indices) indices.push_back(i + base);
    if (o.submeshes.empty()) {
      submeshes.push_back({first, static_cast<uint32_t>(o.indices.size()), -1, {1, 1, 1, 1}});
    } else {
      for (Submesh s : o.submeshes) {
        s.first_index += first;
        if (s.texture >= 0) s.texture += tex_base;
        submeshes.push_back(s);
      }
    }
    textures.insert(textures.end(), o.textures.begin(), o.textures.end());
  }
  for (size_t i = 0; i + 2 < o.positions.size(); i += 3)
    bounds.extend(o.positions[i], o.positions[i + 1], o.positions[i + 2]);
  dropped_non_finite += o.dropped_non_finite;
}

}  // namespace fog::scenes
