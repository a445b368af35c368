// Wavefront OBJ reader with MTL materials (Kd colour, map_Kd diffuse texture). Polygons are
// triangulated as fans; negative (relative) indices and "v x y z r g b" vertex colours are
// accepted. A missing texture or material file is a warning: the mesh still loads.
#include <algorithm>
#include <array>
#include <atomic>
#include <charconv>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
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

bool blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// A line without its surrounding blanks (trim() without the locale calls).
std::string_view trim_line(const char* p, const char* end) {
  while (p < end && (blank(*p) || *p == '\n')) ++p;
  while (end > p && (blank(end[-1]) || end[-1] == '\n')) --end;
  return {p, static_cast<size_t>(end - p)};
}

enum class LineKind : uint8_t { kSkip, kV, kVt, kVn, kF, kOther };

// What a trimmed line states, from its first word (the same rule for counting and for parsing).
LineKind classify(std::string_view line) {
  if (line.empty() || line[0] == '#') return LineKind::kSkip;
  size_t n = 0;
  while (n < line.size() && !blank(line[n])) ++n;
  if (n == 1 && line[0] == 'v') return LineKind::kV;
  if (n == 1 && line[0] == 'f') return LineKind::kF;
  if (n == 2 && line[0] == 'v' && line[1] == 't') return LineKind::kVt;
  if (n == 2 && line[0] == 'v' && line[1] == 'n') return LineKind::kVn;
  return LineKind::kOther;
}

// Calls fn(line) for every line of [begin, end) (`begin` at a line start); fn returns false to stop.
template <class Fn>
void for_each_line(const char* begin, const char* end, Fn&& fn) {
  const char* p = begin;
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    const char* e = nl ? nl : end;
    if (!fn(trim_line(p, e))) return;
    p = e + 1;
  }
}

// One chunk of the file (whole lines), parsed by one thread.
struct ObjChunk {
  const char* begin = nullptr;
  const char* end = nullptr;
  // Counted first (pass 1); their prefix sums place the chunk's v, vt and vn rows in the arrays.
  size_t lines = 0, v = 0, vt = 0, vn = 0, f = 0;
  size_t line_base = 0, v_base = 0, vt_base = 0, vn_base = 0;
  // Parsed (pass 2): triangles as position indices (0-based); `tn` the 1-based texture/normal
  // indices of each corner (0 = none), only once the chunk meets a corner that has them.
  std::vector<uint32_t> idx;
  std::vector<std::array<uint32_t, 2>> tn;
  // Polygons of more than 3 corners: (first triangle, triangles), to drop them whole.
  std::vector<std::array<size_t, 2>> polys;
  // mtllib and usemtl lines in order, with the chunk's triangle count when they were met.
  struct Statement {
    bool usemtl = false;
    std::string_view text;  // the library path or the material name
    size_t triangle = 0;
  };
  std::vector<Statement> statements;
  size_t non_finite = 0;  // v rows with a non-finite coordinate
  bool colors = false;    // some v row had r g b
  std::string error;      // the first error, with its line (pass 2 stops there)
  size_t error_line = 0;
};

class ObjParser {
 public:
  ObjParser(std::string_view data, const std::string& name, const std::filesystem::path& base_dir,
            const LoadOptions& options)
      : data_(data), name_(name), base_dir_(base_dir), options_(options) {}

  Result<Model> run() {
    // Chunks of whole lines, one per thread, from 8 MB of text (below that a second thread costs
    // more than it saves on a loaded 2-core machine).
    const unsigned threads = loader_threads(data_.size() / 64, 1 << 16);
    std::vector<ObjChunk> chunks(threads);
    const char* d = data_.data();
    const char* e = d + data_.size();
    for (unsigned c = 0; c < threads; ++c) {
      const char* b = c == 0 ? d : chunks[c - 1].end;
      const char* cut = d + data_.size() * (c + 1) / threads;
      if (cut < b) cut = b;
      const char* nl = c + 1 == threads || cut >= e
                           ? nullptr
                           : static_cast<const char*>(std::memchr(cut, '\n', static_cast<size_t>(e - cut)));
      chunks[c].begin = b;
      chunks[c].end = c + 1 == threads || !nl ? e : nl + 1;
    }
    parallel_chunks(threads, threads, [&](unsigned, size_t b, size_t end) {
      for (size_t c = b; c < end; ++c) count(chunks[c]);
    });
    size_t lines = 0, nv = 0, nvt = 0, nvn = 0;
    for (auto& c : chunks) {
      c.line_base = lines, c.v_base = nv, c.vt_base = nvt, c.vn_base = nvn;
      lines += c.lines, nv += c.v, nvt += c.vt, nvn += c.vn;
    }
    // The rows are written in place by their chunk's thread; vertex colours are allocated (white)
    // by the first thread that meets one.
    resize_big(pos_, nv * 3);
    resize_big(tex_, nvt * 2);
    resize_big(nrm_, nvn * 3);
    used_.assign(nv, 0);
    parallel_chunks(threads, threads, [&](unsigned, size_t b, size_t end) {
      for (size_t c = b; c < end; ++c) parse(chunks[c]);
    });
    for (const auto& c : chunks) {
      if (!c.error.empty()) return Error(name_ + ":" + std::to_string(c.error_line) + ": " + c.error);
    }
    return finish(chunks, nv);
  }

 private:
  void count(ObjChunk& c) {
    for_each_line(c.begin, c.end, [&](std::string_view line) {
      ++c.lines;
      switch (classify(line)) {
        case LineKind::kV:
          ++c.v;
          break;
        case LineKind::kVt:
          ++c.vt;
          break;
        case LineKind::kVn:
          ++c.vn;
          break;
        case LineKind::kF:
          ++c.f;
          break;
        default:
          break;
      }
      return true;
    });
  }

  void parse(ObjChunk& c) {
    std::vector<std::string_view> tok;
    std::vector<std::array<uint32_t, 3>> poly;
    size_t line_no = c.line_base, v = c.v_base, vt = c.vt_base, vn = c.vn_base;
    c.idx.reserve(c.f * 3);  // a hint: triangles are the common case
    auto fail = [&](const std::string& m) {
      c.error = m;
      c.error_line = line_no;
      return false;
    };
    for_each_line(c.begin, c.end, [&](std::string_view line) {
      ++line_no;
      const LineKind kind = classify(line);
      if (kind == LineKind::kSkip) return true;
      // The common forms first ("v x y z", "f a b c" with plain indices): no token list.
      if (kind == LineKind::kV && fast_vertex(line, &pos_[v * 3])) {
        if (!std::isfinite(pos_[v * 3]) || !std::isfinite(pos_[v * 3 + 1]) || !std::isfinite(pos_[v * 3 + 2]))
          ++c.non_finite;
        ++v;
        return true;
      }
      if (kind == LineKind::kF && fast_triangle(line, v, c)) return true;
      split_into(line, tok);
      if (kind == LineKind::kV) {
        if (tok.size() != 4 && tok.size() != 5 && tok.size() != 7) return fail("v needs x y z [w] or x y z r g b");
        float* xyz = &pos_[v * 3];
        for (int i = 0; i < 3; ++i) {
          if (!parse_float(tok[1 + i], xyz[i])) return fail("bad number \"" + std::string(tok[1 + i]) + "\"");
        }
        if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2])) ++c.non_finite;
        if (tok.size() == 7) {
          uint8_t rgb[3];
          for (int i = 0; i < 3; ++i) {
            float f = 0;
            if (!parse_float(tok[4 + i], f)) return fail("bad colour \"" + std::string(tok[4 + i]) + "\"");
            rgb[i] = static_cast<uint8_t>(std::clamp(f, 0.f, 1.f) * 255.f + 0.5f);
          }
          std::call_once(colors_once_, [&] {
            reserve_big(vcol_, pos_.size() / 3 * 4);
            vcol_.resize(pos_.size() / 3 * 4, 255);
          });
          c.colors = true;
          std::memcpy(&vcol_[v * 4], rgb, 3);
        }
        ++v;
      } else if (kind == LineKind::kVt) {
        if (tok.size() < 3) return fail("vt needs u v");
        for (int i = 0; i < 2; ++i) {
          if (!parse_float(tok[1 + i], tex_[vt * 2 + i])) return fail("bad number \"" + std::string(tok[1 + i]) + "\"");
        }
        ++vt;
      } else if (kind == LineKind::kVn) {
        if (tok.size() != 4) return fail("vn needs x y z");
        for (int i = 0; i < 3; ++i) {
          if (!parse_float(tok[1 + i], nrm_[vn * 3 + i])) return fail("bad number \"" + std::string(tok[1 + i]) + "\"");
        }
        ++vn;
      } else if (kind == LineKind::kF) {
        if (tok.size() < 4) return fail("a face needs at least 3 vertices");
        poly.clear();
        for (size_t i = 1; i < tok.size(); ++i) {
          int64_t idx[3] = {0, 0, 0};
          auto part = tok[i];
          for (int k = 0; k < 3; ++k) {
            size_t slash = part.find('/');
            auto num = part.substr(0, slash);
            if (!num.empty()) {
              auto [q, ec] = std::from_chars(num.data(), num.data() + num.size(), idx[k]);
              if (ec != std::errc() || q != num.data() + num.size() || idx[k] == 0) {
                return fail("bad face index \"" + std::string(tok[i]) + "\"");
              }
            }
            if (slash == std::string_view::npos) break;
            part = part.substr(slash + 1);
          }
          const int64_t counts[3] = {static_cast<int64_t>(v), static_cast<int64_t>(vt), static_cast<int64_t>(vn)};
          for (int k = 0; k < 3; ++k) {
            if (idx[k] < 0) idx[k] += counts[k] + 1;  // relative index
            if (idx[k] != 0 && (idx[k] < 1 || idx[k] > counts[k])) {
              return fail("face refers to " +
                          std::string(k == 0   ? "vertex"
                                      : k == 1 ? "texture coordinate"
                                               : "normal") +
                          " " + std::to_string(idx[k]) + " but only " + std::to_string(counts[k]) +
                          " are defined so far");
            }
          }
          if (idx[0] == 0) return fail("face vertex without a position index");
          poly.push_back(
              {static_cast<uint32_t>(idx[0] - 1), static_cast<uint32_t>(idx[1]), static_cast<uint32_t>(idx[2])});
        }
        const size_t first_tri = c.idx.size() / 3;
        for (size_t i = 1; i + 1 < poly.size(); ++i) {
          for (const auto& corner : {poly[0], poly[i], poly[i + 1]}) {
            c.idx.push_back(corner[0]);
            std::atomic_ref<uint8_t>(used_[corner[0]]).store(1, std::memory_order_relaxed);
            if ((corner[1] | corner[2]) && c.tn.empty()) c.tn.resize(c.idx.size() - 1, {0, 0});
            if (!c.tn.empty()) c.tn.push_back({corner[1], corner[2]});
          }
        }
        if (poly.size() > 3) c.polys.push_back({first_tri, poly.size() - 2});
      } else if (tok[0] == "mtllib" && tok.size() >= 2) {
        c.statements.push_back({false, trim(line.substr(6)), c.idx.size() / 3});
      } else if (tok[0] == "usemtl") {
        c.statements.push_back({true, tok.size() >= 2 ? tok[1] : std::string_view(), c.idx.size() / 3});
      }
      // o, g, s, l, p and other statements do not affect the mesh we draw.
      return true;
    });
  }

  // "v x y z" with three plain numbers; false (nothing decided) for anything else.
  static bool fast_vertex(std::string_view line, float* xyz) {
    const char* p = line.data() + 1;
    const char* end = line.data() + line.size();
    for (int k = 0; k < 3; ++k) {
      while (p < end && blank(*p)) ++p;
      auto [q, ec] = std::from_chars(p, end, xyz[k]);
      if (ec != std::errc() || q == p || (q < end && !blank(*q))) return false;
      p = q;
    }
    while (p < end && blank(*p)) ++p;
    return p == end;
  }

  // "f a b c" with three positive indices of rows defined so far (`defined`); false (nothing
  // stored) for anything else, which the general path then reads or reports.
  bool fast_triangle(std::string_view line, size_t defined, ObjChunk& c) {
    const char* p = line.data() + 1;
    const char* end = line.data() + line.size();
    uint32_t idx[3];
    int k = 0;
    while (true) {
      while (p < end && blank(*p)) ++p;
      if (p == end) break;
      if (k == 3) return false;
      const char* digits = p;
      uint64_t x = 0;
      while (p < end && static_cast<unsigned>(*p - '0') < 10 && p - digits < 10)
        x = x * 10 + static_cast<unsigned>(*p++ - '0');
      if (p == digits || (p < end && !blank(*p)) || x == 0 || x > defined) return false;
      idx[k++] = static_cast<uint32_t>(x - 1);
    }
    if (k != 3) return false;
    for (uint32_t i : idx) {
      c.idx.push_back(i);
      std::atomic_ref<uint8_t>(used_[i]).store(1, std::memory_order_relaxed);
      if (!c.tn.empty()) c.tn.push_back({0, 0});
    }
    return true;
  }

  bool finite_vertex(uint32_t v) const {
    const float* p = &pos_[size_t{v} * 3];
    return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
  }

  Result<Model> finish(std::vector<ObjChunk>& chunks, size_t nv) {
    model_.format = "obj";
    bool any_tn = false, any_color = false;
    size_t non_finite_rows = 0, triangles = 0;
    for (const auto& c : chunks) {
      any_tn = any_tn || !c.tn.empty();
      any_color = any_color || c.colors;
      non_finite_rows += c.non_finite;
      triangles += c.idx.size() / 3;
    }
    start_submesh("");
    // Triangles go to the model chunk by chunk, the statements applied where they were met; a
    // polygon touching a non-finite vertex is dropped whole. With texture or normal indices the
    // corners become vertices in first-use order (one per distinct v/vt/vn); without them the
    // position indices are the model's indices as they stand.
    if (!any_tn) reserve_big(model_.indices, triangles * 3);
    for (auto& c : chunks) {
      size_t next_poly = 0, done = 0;
      auto emit_until = [&](size_t tri_end) {
        if (!any_tn && !non_finite_rows) {
          // Nothing to drop or make: the triangles as they stand.
          model_.indices.insert(model_.indices.end(), c.idx.begin() + static_cast<ptrdiff_t>(done * 3),
                                c.idx.begin() + static_cast<ptrdiff_t>(tri_end * 3));
          done = tri_end;
        }
        while (done < tri_end) {
          size_t n = 1;
          if (next_poly < c.polys.size() && c.polys[next_poly][0] == done) n = c.polys[next_poly++][1];
          bool skip = false;
          if (non_finite_rows) {
            for (size_t k = done * 3; k < (done + n) * 3; ++k) skip = skip || !finite_vertex(c.idx[k]);
          }
          if (any_tn) {
            for (size_t k = done * 3; k < (done + n) * 3; ++k) {
              const uint32_t vertex = vertex_for(c.idx[k], c.tn.empty() ? std::array<uint32_t, 2>{0, 0} : c.tn[k]);
              if (!skip) model_.indices.push_back(vertex);
            }
          } else if (!skip) {
            model_.indices.insert(model_.indices.end(), c.idx.begin() + static_cast<ptrdiff_t>(done * 3),
                                  c.idx.begin() + static_cast<ptrdiff_t>((done + n) * 3));
          }
          dropped_faces_ += skip;
          done += n;
        }
        model_.submeshes.back().index_count =
            static_cast<uint32_t>(model_.indices.size()) - model_.submeshes.back().first_index;
      };
      for (const auto& s : c.statements) {
        emit_until(s.triangle);
        if (s.usemtl) {
          start_submesh(std::string(s.text));
        } else {
          mtllib(std::string(s.text));
        }
      }
      emit_until(c.idx.size() / 3);
      c.idx = {};
      c.tn = {};
    }
    if (!model_.submeshes.empty() && model_.submeshes.back().index_count == 0) model_.submeshes.pop_back();
    for (const auto& [lib, what] : bad_libs_) {
      model_.add_warning("missing material library", "\"" + lib + "\" not loaded (" + std::to_string(what.first) +
                                                         (what.first == 1 ? " mtllib line" : " mtllib lines") +
                                                         "): " + what.second + "; using white");
    }
    for (const auto& [mtl, uses] : undefined_materials_) {
      model_.add_warning("missing material", "\"" + mtl + "\" is not defined (" + std::to_string(uses) +
                                                 (uses == 1 ? " use" : " uses") + "); using white");
    }
    if (model_.indices.empty()) {
      // A points-only OBJ (v lines, no faces left) is a point cloud: the rows as read.
      model_.positions = std::move(pos_);
      model_.colors.clear(), model_.uvs.clear(), model_.normals.clear();
      if (any_color) model_.colors = std::move(vcol_);
      model_.submeshes.clear();
    } else if (any_tn) {
      // The vertices were made per corner; drop arrays that carry no information.
      if (!any_color) model_.colors.clear();
      if (tex_.empty()) model_.uvs.clear();
      if (nrm_.empty()) model_.normals.clear();
    } else {
      // Position indices as the file has them; vertices that no face names are dropped.
      size_t unused = 0;
      for (uint8_t u : used_) unused += !u;
      if (unused == 0) {
        model_.positions = std::move(pos_);
        if (any_color) model_.colors = std::move(vcol_);
      } else {
        std::vector<uint32_t> remap(nv);
        size_t w = 0;
        for (size_t i = 0; i < nv; ++i) {
          remap[i] = static_cast<uint32_t>(w);
          if (!used_[i]) continue;
          if (w != i) {
            std::memcpy(&pos_[w * 3], &pos_[i * 3], 12);
            if (any_color) std::memcpy(&vcol_[w * 4], &vcol_[i * 4], 4);
          }
          ++w;
        }
        pos_.resize(w * 3);
        if (any_color) vcol_.resize(w * 4);
        for (auto& i : model_.indices) i = remap[i];
        model_.positions = std::move(pos_);
        if (any_color) model_.colors = std::move(vcol_);
      }
    }
    size_t non_finite = 0;
    if (non_finite_rows) {
      for (size_t i = 0; i + 2 < model_.positions.size(); i += 3) {
        if (!std::isfinite(model_.positions[i]) || !std::isfinite(model_.positions[i + 1]) ||
            !std::isfinite(model_.positions[i + 2]))
          ++non_finite;
      }
    }
    if (non_finite && model_.indices.empty()) {
      // Point cloud: compact away non-finite points.
      size_t w = 0;
      const bool colors = model_.has_colors();
      for (size_t i = 0; i < model_.point_count(); ++i) {
        const float* v = &model_.positions[i * 3];
        if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])) continue;
        std::memmove(&model_.positions[w * 3], v, 12);
        if (colors) std::memmove(&model_.colors[w * 4], &model_.colors[i * 4], 4);
        ++w;
      }
      model_.positions.resize(w * 3);
      if (colors) model_.colors.resize(w * 4);
    }
    model_.dropped_non_finite = non_finite;
    if (dropped_faces_)
      model_.add_warning("dropped faces", std::to_string(dropped_faces_) + " faces with non-finite vertices");
    model_.recompute_bounds();
    if (options_.progress) options_.progress(1.0);
    return std::move(model_);
  }

  // The model vertex of corner (position v, 0-based; texture and normal 1-based, 0 = none).
  uint32_t vertex_for(uint32_t v, std::array<uint32_t, 2> tn) {
    const auto next = static_cast<uint32_t>(model_.point_count());
    uint32_t vertex = next;
    bool inserted = false;
    if (tn[0] == 0 && tn[1] == 0) {
      if (vertex_of_position_.empty()) vertex_of_position_.assign(pos_.size() / 3, UINT32_MAX);
      uint32_t& slot = vertex_of_position_[v];
      inserted = slot == UINT32_MAX;
      if (inserted) slot = next;
      vertex = slot;
    } else {
      auto [it, fresh] = vertex_of_.try_emplace(Key{int64_t{v} + 1, tn[0], tn[1]}, next);
      inserted = fresh;
      vertex = it->second;
    }
    if (inserted) {
      for (int k = 0; k < 3; ++k) model_.positions.push_back(pos_[size_t{v} * 3 + k]);
      for (int k = 0; k < 4; ++k) model_.colors.push_back(vcol_.empty() ? uint8_t{255} : vcol_[size_t{v} * 4 + k]);
      for (int k = 0; k < 2; ++k) model_.uvs.push_back(tn[0] ? tex_[(tn[0] - 1) * size_t{2} + k] : 0.f);
      for (int k = 0; k < 3; ++k) model_.normals.push_back(tn[1] ? nrm_[(tn[1] - 1) * size_t{3} + k] : 0.f);
    }
    return vertex;
  }

  void start_submesh(const std::string& mtl) {
    if (!model_.submeshes.empty() && model_.submeshes.back().index_count == 0) model_.submeshes.pop_back();
    Submesh s;
    s.first_index = static_cast<uint32_t>(model_.indices.size());
    if (auto it = materials_.find(mtl); it != materials_.end()) {
      s.texture = it->second.texture;
      s.base_color = it->second.kd;
    } else if (!mtl.empty()) {
      ++undefined_materials_[mtl];
    }
    model_.submeshes.push_back(s);
  }

  void mtllib(const std::string& rest) {
    if (auto it = bad_libs_.find(rest); it != bad_libs_.end()) {
      ++it->second.first;
    } else if (!loaded_libs_.count(rest)) {
      auto lib = resolve_inside(base_dir_, rest, name_, options_.allow_outside_paths);
      std::string why;
      if (!lib) {
        bad_libs_[rest] = {1, lib.error().message};
      } else if (!load_mtl(*lib, materials_, model_, options_, why)) {
        bad_libs_[rest] = {1, why};
      } else {
        loaded_libs_[rest] = true;
      }
    }
  }

  std::string_view data_;
  const std::string& name_;
  const std::filesystem::path& base_dir_;
  const LoadOptions& options_;
  Model model_;
  // The file's rows in file order, filled in place by the chunks' threads.
  std::vector<float> pos_, tex_, nrm_;
  std::vector<uint8_t> vcol_;
  std::once_flag colors_once_;
  std::vector<uint8_t> used_;  // per v row: named by some face
  std::vector<uint32_t> vertex_of_position_;
  std::unordered_map<Key, uint32_t, KeyHash> vertex_of_;
  std::map<std::string, Material> materials_;
  // Problems that repeat per line are counted and reported once each after the parse.
  std::map<std::string, size_t> undefined_materials_;               // usemtl name -> uses
  std::map<std::string, std::pair<size_t, std::string>> bad_libs_;  // mtllib -> (lines, why)
  std::map<std::string, bool> loaded_libs_;
  size_t dropped_faces_ = 0;
};

}  // namespace

// Two passes over chunks of whole lines, one thread each: the first counts the v, vt and vn rows
// of every chunk (so each chunk knows where its rows go and how many are defined before each of
// its lines), the second parses straight into the arrays. Triangles, materials and the first
// error are then taken chunk by chunk in file order, so the result and the messages are those of
// a front-to-back read.
Result<Model> parse_obj(std::string_view data, const std::string& name, const std::filesystem::path& base_dir,
                        const LoadOptions& options) {
  return ObjParser(data, name, base_dir, options).run();
}

}  // namespace fog::scenes
