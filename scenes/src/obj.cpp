// Wavefront OBJ reader with MTL materials (Kd colour, map_Kd diffuse texture). Polygons are
// triangulated as fans; negative (relative) indices and "v x y z r g b" vertex colours are
// accepted. A missing texture or material file is a warning: the mesh still loads.
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <unordered_map>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"
#include "fog/scenes/loaders.hpp"
#include "loader_util.hpp"

namespace fog::scenes {

namespace {

struct Material {
  std::array<float, 4> kd{1, 1, 1, 1};
  int texture = -1;
};

bool parse_float(std::string_view s, float& out) {
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range && p == s.data() + s.size()) {
    // Beyond float range: an infinity (a vertex with it is dropped and counted, as PLY does); a
    // value too small to represent is zero.
    double d = 0;
    std::from_chars(s.data(), s.data() + s.size(), d);
    out = std::fabs(d) < 1 ? 0.f : (s[0] == '-' ? -INFINITY : INFINITY);
    return true;
  }
  return ec == std::errc() && p == s.data() + s.size();
}

// Loads a material library; false (with `why`) when it cannot be read.
bool load_mtl(const std::filesystem::path& file, std::map<std::string, Material>& materials, Model& model,
              const LoadOptions& options, std::string& why) {
  auto text = read_file(file, kMaxConfigFileBytes);
  if (!text) {
    why = text.error().message;
    return false;
  }
  std::string_view data = *text;
  Material* cur = nullptr;
  size_t pos = 0, line_no = 0;
  std::map<std::string, int> texture_cache;
  while (pos < data.size()) {
    size_t end = data.find('\n', pos);
    if (end == std::string_view::npos) end = data.size();
    auto line = trim(data.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    auto tok = split_whitespace(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (tok[0] == "newmtl" && tok.size() >= 2) {
      cur = &materials[std::string(tok[1])];
    } else if (cur && tok[0] == "Kd" && tok.size() >= 4) {
      for (int k = 0; k < 3; ++k) {
        if (!parse_float(tok[1 + k], cur->kd[k])) {
          model.add_warning("bad material value", file.string() + ":" + std::to_string(line_no) + ": Kd");
        }
      }
    } else if (cur && tok[0] == "d" && tok.size() >= 2) {
      parse_float(tok[1], cur->kd[3]);
    } else if (cur && tok[0] == "map_Kd" && tok.size() >= 2) {
      // Options (-bm 1 ...) may precede the file name, which is the last token.
      std::string rel(tok.back());
      for (auto& c : rel) {
        if (c == '\\') c = '/';
      }
      auto resolved = resolve_inside(file.parent_path(), rel, file.string(), options.allow_outside_paths);
      if (!resolved) {
        model.add_warning("texture refused", resolved.error().message + " (line " + std::to_string(line_no) + ")");
        continue;
      }
      const auto& tex_path = *resolved;
      if (auto it = texture_cache.find(tex_path.string()); it != texture_cache.end()) {
        cur->texture = it->second;
        continue;
      }
      if (!options.load_textures) {
        // Record the texture without decoding it (fogscreen info).
        if (std::filesystem::exists(tex_path)) {
          model.textures.push_back({0, 0, {}, tex_path.string()});
          cur->texture = static_cast<int>(model.textures.size()) - 1;
        } else {
          model.add_warning("missing texture", tex_path.string() + " not found (" + file.string() + ":" +
                                                   std::to_string(line_no) + "); drawn untextured");
        }
        continue;
      }
      auto tex = load_texture(tex_path);
      if (!tex) {
        model.add_warning(std::filesystem::exists(tex_path) ? "corrupt texture" : "missing texture",
                          tex_path.string() + " not loaded (" + file.string() + ":" + std::to_string(line_no) +
                              "): " + tex.error().message + "; drawn untextured");
        continue;
      }
      model.textures.push_back(std::move(*tex));
      cur->texture = static_cast<int>(model.textures.size()) - 1;
      texture_cache[tex_path.string()] = cur->texture;
    }
  }
  return true;
}

struct Key {
  int64_t v, t, n;
  bool operator==(const Key& o) const { return v == o.v && t == o.t && n == o.n; }
};
struct KeyHash {
  size_t operator()(const Key& k) const {
    return std::hash<int64_t>()(k.v * 73856093 ^ k.t * 19349663 ^ k.n * 83492791);
  }
};

}  // namespace

Result<Model> parse_obj(std::string_view data, const std::string& name, const std::filesystem::path& base_dir,
                        const LoadOptions& options) {
  Model model;
  model.format = "obj";
  std::vector<float> pos, tex, nrm;
  std::vector<uint8_t> vcol;
  bool any_vcol = false;
  std::map<std::string, Material> materials;
  std::unordered_map<Key, uint32_t, KeyHash> vertex_of;
  std::vector<uint32_t> poly;
  size_t dropped_faces = 0;
  // Submesh bookkeeping: a new one starts at each usemtl.
  std::string current_mtl;
  // Problems that repeat per line are counted and reported once each after the parse.
  std::map<std::string, size_t> undefined_materials;               // usemtl name -> uses
  std::map<std::string, std::pair<size_t, std::string>> bad_libs;  // mtllib -> (lines, why)
  std::map<std::string, bool> loaded_libs;
  auto start_submesh = [&](const std::string& mtl) {
    if (!model.submeshes.empty() && model.submeshes.back().index_count == 0) model.submeshes.pop_back();
    Submesh s;
    s.first_index = static_cast<uint32_t>(model.indices.size());
    if (auto it = materials.find(mtl); it != materials.end()) {
      s.texture = it->second.texture;
      s.base_color = it->second.kd;
    } else if (!mtl.empty()) {
      ++undefined_materials[mtl];
    }
    model.submeshes.push_back(s);
  };
  start_submesh("");

  // Face corners with a position only (the common "f 1 2 3") find their vertex in a table indexed
  // by position, not in the hash map.
  std::vector<uint32_t> vertex_of_position;
  constexpr uint32_t kNone = UINT32_MAX;
  std::vector<std::string_view> tok;
  size_t p = 0, line_no = 0;
  auto fail = [&](const std::string& m) { return Error(name + ":" + std::to_string(line_no) + ": " + m); };
  while (p < data.size()) {
    const void* nl = std::memchr(data.data() + p, '\n', data.size() - p);
    const size_t end = nl ? static_cast<size_t>(static_cast<const char*>(nl) - data.data()) : data.size();
    auto line = trim(data.substr(p, end - p));
    p = end + 1;
    ++line_no;
    if (line.empty() || line[0] == '#') continue;
    split_into(line, tok);
    const auto& k = tok[0];
    if (k == "v") {
      if (tok.size() != 4 && tok.size() != 5 && tok.size() != 7) return fail("v needs x y z [w] or x y z r g b");
      float xyz[3];
      for (int i = 0; i < 3; ++i) {
        if (!parse_float(tok[1 + i], xyz[i])) return fail("bad number \"" + std::string(tok[1 + i]) + "\"");
      }
      // push_back, not insert: a range insert of 3 values costs a memmove call each.
      pos.push_back(xyz[0]), pos.push_back(xyz[1]), pos.push_back(xyz[2]);
      uint8_t c[4] = {255, 255, 255, 255};
      if (tok.size() == 7) {
        any_vcol = true;
        for (int i = 0; i < 3; ++i) {
          float f = 0;
          if (!parse_float(tok[4 + i], f)) return fail("bad colour \"" + std::string(tok[4 + i]) + "\"");
          c[i] = static_cast<uint8_t>(std::clamp(f, 0.f, 1.f) * 255.f + 0.5f);
        }
      }
      for (uint8_t b : c) vcol.push_back(b);
    } else if (k == "vt") {
      if (tok.size() < 3) return fail("vt needs u v");
      float uv[2];
      for (int i = 0; i < 2; ++i) {
        if (!parse_float(tok[1 + i], uv[i])) return fail("bad number \"" + std::string(tok[1 + i]) + "\"");
      }
      tex.push_back(uv[0]), tex.push_back(uv[1]);
    } else if (k == "vn") {
      if (tok.size() != 4) return fail("vn needs x y z");
      float n[3];
      for (int i = 0; i < 3; ++i) {
        if (!parse_float(tok[1 + i], n[i])) return fail("bad number \"" + std::string(tok[1 + i]) + "\"");
      }
      nrm.push_back(n[0]), nrm.push_back(n[1]), nrm.push_back(n[2]);
    } else if (k == "f") {
      if (tok.size() < 4) return fail("a face needs at least 3 vertices");
      poly.clear();
      bool skip = false;
      for (size_t i = 1; i < tok.size(); ++i) {
        int64_t idx[3] = {0, 0, 0};
        auto part = tok[i];
        for (int c = 0; c < 3; ++c) {
          size_t slash = part.find('/');
          auto num = part.substr(0, slash);
          if (!num.empty()) {
            auto [q, ec] = std::from_chars(num.data(), num.data() + num.size(), idx[c]);
            if (ec != std::errc() || q != num.data() + num.size() || idx[c] == 0) {
              return fail("bad face index \"" + std::string(tok[i]) + "\"");
            }
          }
          if (slash == std::string_view::npos) break;
          part = part.substr(slash + 1);
        }
        const int64_t counts[3] = {static_cast<int64_t>(pos.size() / 3), static_cast<int64_t>(tex.size() / 2),
                                   static_cast<int64_t>(nrm.size() / 3)};
        for (int c = 0; c < 3; ++c) {
          if (idx[c] < 0) idx[c] += counts[c] + 1;  // relative index
          if (idx[c] != 0 && (idx[c] < 1 || idx[c] > counts[c])) {
            return fail("face refers to " +
                        std::string(c == 0   ? "vertex"
                                    : c == 1 ? "texture coordinate"
                                             : "normal") +
                        " " + std::to_string(idx[c]) + " but only " + std::to_string(counts[c]) +
                        " are defined so far");
          }
        }
        if (idx[0] == 0) return fail("face vertex without a position index");
        const float* v = &pos[(idx[0] - 1) * 3];
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) skip = true;
        const auto next_vertex = static_cast<uint32_t>(model.point_count());
        uint32_t vertex = next_vertex;
        bool inserted = false;
        if (idx[1] == 0 && idx[2] == 0) {
          if (vertex_of_position.size() < pos.size() / 3) vertex_of_position.resize(pos.size() / 3, kNone);
          uint32_t& slot = vertex_of_position[static_cast<size_t>(idx[0] - 1)];
          inserted = slot == kNone;
          if (inserted) slot = next_vertex;
          vertex = slot;
        } else {
          auto [it, fresh] = vertex_of.try_emplace(Key{idx[0], idx[1], idx[2]}, next_vertex);
          inserted = fresh;
          vertex = it->second;
        }
        if (inserted) {
          for (int k = 0; k < 3; ++k) model.positions.push_back(v[k]);
          for (int k = 0; k < 4; ++k) model.colors.push_back(vcol[(idx[0] - 1) * 4 + k]);
          for (int k = 0; k < 2; ++k) model.uvs.push_back(idx[1] ? tex[(idx[1] - 1) * 2 + k] : 0.f);
          for (int k = 0; k < 3; ++k) model.normals.push_back(idx[2] ? nrm[(idx[2] - 1) * 3 + k] : 0.f);
        }
        poly.push_back(vertex);
      }
      if (skip) {
        ++dropped_faces;
        continue;
      }
      for (size_t i = 1; i + 1 < poly.size(); ++i) {
        model.indices.push_back(poly[0]);
        model.indices.push_back(poly[i]);
        model.indices.push_back(poly[i + 1]);
      }
      model.submeshes.back().index_count =
          static_cast<uint32_t>(model.indices.size()) - model.submeshes.back().first_index;
    } else if (k == "mtllib" && tok.size() >= 2) {
      std::string rest(trim(line.substr(6)));
      if (auto it = bad_libs.find(rest); it != bad_libs.end()) {
        ++it->second.first;
      } else if (!loaded_libs.count(rest)) {
        auto lib = resolve_inside(base_dir, rest, name, options.allow_outside_paths);
        std::string why;
        if (!lib) {
          bad_libs[rest] = {1, lib.error().message};
        } else if (!load_mtl(*lib, materials, model, options, why)) {
          bad_libs[rest] = {1, why};
        } else {
          loaded_libs[rest] = true;
        }
      }
    } else if (k == "usemtl") {
      current_mtl = tok.size() >= 2 ? std::string(tok[1]) : "";
      start_submesh(current_mtl);
    }
    // o, g, s, l, p and other statements do not affect the mesh we draw.
  }
  if (!model.submeshes.empty() && model.submeshes.back().index_count == 0) model.submeshes.pop_back();
  for (const auto& [lib, what] : bad_libs) {
    model.add_warning("missing material library", "\"" + lib + "\" not loaded (" + std::to_string(what.first) +
                                                      (what.first == 1 ? " mtllib line" : " mtllib lines") +
                                                      "): " + what.second + "; using white");
  }
  for (const auto& [mtl, uses] : undefined_materials) {
    model.add_warning("missing material", "\"" + mtl + "\" is not defined (" + std::to_string(uses) +
                                              (uses == 1 ? " use" : " uses") + "); using white");
  }
  // Drop per-vertex arrays that carry no information, and vertices that no face used.
  if (!any_vcol) model.colors.clear();
  if (tex.empty()) model.uvs.clear();
  if (nrm.empty()) model.normals.clear();
  if (model.indices.empty() && !pos.empty()) {
    // A points-only OBJ (v lines, no faces) is a point cloud.
    model.positions = pos;
    if (any_vcol) model.colors = vcol;
    model.submeshes.clear();
  }
  size_t non_finite = 0;
  for (size_t i = 0; i + 2 < model.positions.size(); i += 3) {
    if (!std::isfinite(model.positions[i]) || !std::isfinite(model.positions[i + 1]) ||
        !std::isfinite(model.positions[i + 2]))
      ++non_finite;
  }
  if (non_finite && model.indices.empty()) {
    // Point cloud: compact away non-finite points.
    Model kept;
    for (size_t i = 0; i < model.point_count(); ++i) {
      const float* v = &model.positions[i * 3];
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
      kept.positions.insert(kept.positions.end(), v, v + 3);
      if (model.has_colors()) kept.colors.insert(kept.colors.end(), &model.colors[i * 4], &model.colors[i * 4] + 4);
    }
    model.positions = std::move(kept.positions);
    model.colors = std::move(kept.colors);
  }
  model.dropped_non_finite = non_finite;
  if (dropped_faces)
    model.add_warning("dropped faces", std::to_string(dropped_faces) + " faces with non-finite vertices");
  model.recompute_bounds();
  if (options.progress) options.progress(1.0);
  return model;
}

}  // namespace fog::scenes
