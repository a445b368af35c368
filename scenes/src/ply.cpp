// PLY reader and writer. Reader: ascii, binary_little_endian and binary_big_endian, every scalar type
// of the spec, any element order, list properties with any count/index types, unknown elements
// and properties skipped. Binary little-endian float x/y/z + uchar colour takes a fast path.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"
#include "fog/scenes/loaders.hpp"
#include "loader_util.hpp"

namespace fog::scenes {

namespace {

enum class ScalarType : uint8_t { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

std::optional<ScalarType> parse_type(std::string_view t) {
  if (t == "char" || t == "int8") return ScalarType::kInt8;
  if (t == "uchar" || t == "uint8") return ScalarType::kUint8;
  if (t == "short" || t == "int16") return ScalarType::kInt16;
  if (t == "ushort" || t == "uint16") return ScalarType::kUint16;
  if (t == "int" || t == "int32") return ScalarType::kInt32;
  if (t == "uint" || t == "uint32") return ScalarType::kUint32;
  if (t == "float" || t == "float32") return ScalarType::kFloat32;
  if (t == "double" || t == "float64") return ScalarType::kFloat64;
  return std::nullopt;
}

size_t type_size(ScalarType t) {
  switch (t) {
    case ScalarType::kInt8:
    case ScalarType::kUint8:
      return 1;
    case ScalarType::kInt16:
    case ScalarType::kUint16:
      return 2;
    case ScalarType::kInt32:
    case ScalarType::kUint32:
    case ScalarType::kFloat32:
      return 4;
    case ScalarType::kFloat64:
      return 8;
  }
  return 1;
}

bool is_integer(ScalarType t) { return t != ScalarType::kFloat32 && t != ScalarType::kFloat64; }

// What a vertex property feeds.
enum class Target : uint8_t { kNone, kX, kY, kZ, kR, kG, kB, kA, kNx, kNy, kNz, kU, kV };

struct Property {
  std::string name;
  ScalarType type = ScalarType::kFloat32;
  bool is_list = false;
  ScalarType count_type = ScalarType::kUint8;
  Target target = Target::kNone;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
  size_t header_line = 0;
};

Target vertex_target(std::string_view n) {
  if (n == "x") return Target::kX;
  if (n == "y") return Target::kY;
  if (n == "z") return Target::kZ;
  if (n == "red" || n == "diffuse_red" || n == "r") return Target::kR;
  if (n == "green" || n == "diffuse_green" || n == "g") return Target::kG;
  if (n == "blue" || n == "diffuse_blue" || n == "b") return Target::kB;
  if (n == "alpha" || n == "diffuse_alpha" || n == "a") return Target::kA;
  if (n == "nx") return Target::kNx;
  if (n == "ny") return Target::kNy;
  if (n == "nz") return Target::kNz;
  if (n == "u" || n == "s" || n == "texture_u" || n == "texture_s") return Target::kU;
  if (n == "v" || n == "t" || n == "texture_v" || n == "texture_t") return Target::kV;
  return Target::kNone;
}

template <class T>
T load_raw(const char* p, bool swap) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  if (swap) {
    if constexpr (sizeof(T) == 2) {
      uint16_t u;
      std::memcpy(&u, &v, 2);
      u = static_cast<uint16_t>((u >> 8) | (u << 8));
      std::memcpy(&v, &u, 2);
    } else if constexpr (sizeof(T) == 4) {
      uint32_t u;
      std::memcpy(&u, &v, 4);
      u = __builtin_bswap32(u);
      std::memcpy(&v, &u, 4);
    } else if constexpr (sizeof(T) == 8) {
      uint64_t u;
      std::memcpy(&u, &v, 8);
      u = __builtin_bswap64(u);
      std::memcpy(&v, &u, 8);
    }
  }
  return v;
}

double read_binary(const char* p, ScalarType t, bool swap) {
  switch (t) {
    case ScalarType::kInt8:
      return static_cast<int8_t>(*p);
    case ScalarType::kUint8:
      return static_cast<uint8_t>(*p);
    case ScalarType::kInt16:
      return load_raw<int16_t>(p, swap);
    case ScalarType::kUint16:
      return load_raw<uint16_t>(p, swap);
    case ScalarType::kInt32:
      return load_raw<int32_t>(p, swap);
    case ScalarType::kUint32:
      return load_raw<uint32_t>(p, swap);
    case ScalarType::kFloat32:
      return load_raw<float>(p, swap);
    case ScalarType::kFloat64:
      return load_raw<double>(p, swap);
  }
  return 0;
}

// PLY lets list counts and vertex indices be any scalar type, floats included. The largest value
// a double holds exactly as an integer; beyond it (or not finite, or fractional) a value is no
// count or index, and converting it to an integer type would be undefined.
constexpr double kMaxExactInteger = 9007199254740992.0;  // 2^53
bool is_exact_integer(double v) { return std::isfinite(v) && v == std::floor(v) && std::fabs(v) <= kMaxExactInteger; }
// A face index, or -1 (reported as out of range when faces are resolved) when it is not one.
int64_t to_index(double v) { return is_exact_integer(v) ? static_cast<int64_t>(v) : -1; }

uint8_t to_color_byte(double v, ScalarType t) {
  if (std::isnan(v)) return 0;  // a NaN colour channel (float colours) reads as black, not UB
  if (is_integer(t)) {
    if (t == ScalarType::kUint16) return static_cast<uint8_t>(std::clamp(v / 257.0, 0.0, 255.0));
    return static_cast<uint8_t>(std::clamp(v, 0.0, 255.0));
  }
  return static_cast<uint8_t>(std::clamp(v * 255.0 + 0.5, 0.0, 255.0));
}

// Per-vertex values gathered from one row before they are committed (non-finite rows are dropped).
struct VertexRow {
  float xyz[3] = {0, 0, 0};
  uint8_t rgba[4] = {255, 255, 255, 255};
  float n[3] = {0, 0, 0};
  float uv[2] = {0, 0};
};

void assign(VertexRow& row, Target t, double v, ScalarType type) {
  switch (t) {
    case Target::kX:
      row.xyz[0] = static_cast<float>(v);
      break;
    case Target::kY:
      row.xyz[1] = static_cast<float>(v);
      break;
    case Target::kZ:
      row.xyz[2] = static_cast<float>(v);
      break;
    case Target::kR:
      row.rgba[0] = to_color_byte(v, type);
      break;
    case Target::kG:
      row.rgba[1] = to_color_byte(v, type);
      break;
    case Target::kB:
      row.rgba[2] = to_color_byte(v, type);
      break;
    case Target::kA:
      row.rgba[3] = to_color_byte(v, type);
      break;
    case Target::kNx:
      row.n[0] = static_cast<float>(v);
      break;
    case Target::kNy:
      row.n[1] = static_cast<float>(v);
      break;
    case Target::kNz:
      row.n[2] = static_cast<float>(v);
      break;
    case Target::kU:
      row.uv[0] = static_cast<float>(v);
      break;
    case Target::kV:
      row.uv[1] = static_cast<float>(v);
      break;
    case Target::kNone:
      break;
  }
}

class PlyParser {
 public:
  PlyParser(std::string_view data, const std::string& name, const LoadOptions& options)
      : data_(data), name_(name), options_(options) {}

  Result<Model> run() {
    if (auto s = parse_header(); !s) return s.error();
    setup_vertex_layout();
    Status st = format_ == PlyFormat::kAscii ? read_ascii() : read_binary_body();
    if (!st) return st.error();
    return finish();
  }

 private:
  Error fail_line(size_t line, const std::string& msg) const {
    return Error(name_ + ":" + std::to_string(line) + ": " + msg);
  }
  Error fail_offset(size_t offset, const std::string& msg) const {
    return Error(name_ + ": byte offset " + std::to_string(offset) + ": " + msg);
  }

  Status parse_header() {
    size_t pos = 0;
    size_t line_no = 0;
    auto next_line = [&](std::string_view& line) -> bool {
      if (pos >= data_.size()) return false;
      size_t end = data_.find('\n', pos);
      if (end == std::string_view::npos) end = data_.size();
      line = data_.substr(pos, end - pos);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      pos = end + 1;
      ++line_no;
      return true;
    };
    std::string_view line;
    if (!next_line(line) || trim(line) != "ply") return fail_line(1, "not a PLY file (first line must be \"ply\")");
    bool have_format = false;
    while (true) {
      if (!next_line(line)) return fail_line(line_no, "header has no end_header line");
      auto tok = split_whitespace(line);
      if (tok.empty()) continue;
      if (tok[0] == "end_header") break;
      if (tok[0] == "comment" || tok[0] == "obj_info") {
        model_.metadata.emplace_back(trim(line));
        continue;
      }
      if (tok[0] == "format") {
        if (tok.size() < 3) return fail_line(line_no, "format line needs a format and a version");
        if (tok[1] == "ascii") {
          format_ = PlyFormat::kAscii;
        } else if (tok[1] == "binary_little_endian") {
          format_ = PlyFormat::kBinaryLittleEndian;
        } else if (tok[1] == "binary_big_endian") {
          format_ = PlyFormat::kBinaryBigEndian;
        } else {
          return fail_line(line_no, "unknown format \"" + std::string(tok[1]) + "\"");
        }
        format_name_ = std::string(tok[1]);
        have_format = true;
        continue;
      }
      if (tok[0] == "element") {
        if (tok.size() != 3) return fail_line(line_no, "element line must be: element <name> <count>");
        Element e;
        e.name = std::string(tok[1]);
        auto [p, ec] = std::from_chars(tok[2].data(), tok[2].data() + tok[2].size(), e.count);
        if (ec != std::errc() || p != tok[2].data() + tok[2].size()) {
          return fail_line(line_no, "element count \"" + std::string(tok[2]) + "\" is not a non-negative integer");
        }
        e.header_line = line_no;
        elements_.push_back(std::move(e));
        continue;
      }
      if (tok[0] == "property") {
        if (elements_.empty()) return fail_line(line_no, "property before any element");
        Property prop;
        if (tok.size() >= 2 && tok[1] == "list") {
          if (tok.size() != 5)
            return fail_line(line_no, "list property must be: property list <count type> <item type> <name>");
          auto ct = parse_type(tok[2]);
          auto it = parse_type(tok[3]);
          if (!ct || !it) return fail_line(line_no, "unknown scalar type in list property");
          if (!is_integer(*ct)) return fail_line(line_no, "list count type must be an integer type");
          prop.is_list = true;
          prop.count_type = *ct;
          prop.type = *it;
          prop.name = std::string(tok[4]);
        } else {
          if (tok.size() != 3) return fail_line(line_no, "property must be: property <type> <name>");
          auto t = parse_type(tok[1]);
          if (!t) return fail_line(line_no, "unknown scalar type \"" + std::string(tok[1]) + "\"");
          prop.type = *t;
          prop.name = std::string(tok[2]);
        }
        elements_.back().props.push_back(std::move(prop));
        continue;
      }
      return fail_line(line_no, "unexpected header line \"" + std::string(line.substr(0, 60)) + "\"");
    }
    if (!have_format) return fail_line(line_no, "header has no format line");
    body_ = pos;
    body_line_ = line_no + 1;
    return Status::Ok();
  }

  void setup_vertex_layout() {
    for (auto& e : elements_) {
      if (e.name == "vertex") {
        for (auto& p : e.props) {
          if (!p.is_list) p.target = vertex_target(p.name);
          has_[static_cast<int>(p.target)] = true;
        }
      }
    }
    has_color_ =
        has_[static_cast<int>(Target::kR)] || has_[static_cast<int>(Target::kG)] || has_[static_cast<int>(Target::kB)];
    has_normal_ = has_[static_cast<int>(Target::kNx)] && has_[static_cast<int>(Target::kNy)] &&
                  has_[static_cast<int>(Target::kNz)];
    has_uv_ = has_[static_cast<int>(Target::kU)] && has_[static_cast<int>(Target::kV)];
  }

  static bool is_face_list(const Element& e, const Property& p) {
    return e.name == "face" && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index");
  }

  void commit_vertex(const VertexRow& row) {
    // Map every declared vertex index to its kept index (or -1) so faces stay right after drops.
    if (!std::isfinite(row.xyz[0]) || !std::isfinite(row.xyz[1]) || !std::isfinite(row.xyz[2])) {
      ++model_.dropped_non_finite;
      remap_.push_back(-1);
      return;
    }
    remap_.push_back(static_cast<int64_t>(model_.point_count()));
    model_.positions.insert(model_.positions.end(), row.xyz, row.xyz + 3);
    if (has_color_) model_.colors.insert(model_.colors.end(), row.rgba, row.rgba + 4);
    if (has_normal_) model_.normals.insert(model_.normals.end(), row.n, row.n + 3);
    if (has_uv_) model_.uvs.insert(model_.uvs.end(), row.uv, row.uv + 2);
  }

  void add_polygon(const std::vector<int64_t>& poly) {
    if (poly.size() < 3) return;
    for (size_t i = 1; i + 1 < poly.size(); ++i) {
      face_indices_.push_back(poly[0]);
      face_indices_.push_back(poly[i]);
      face_indices_.push_back(poly[i + 1]);
    }
  }

  void reserve_for(const Element& e, size_t bytes_left, size_t min_row_bytes) {
    // Reserve only what the remaining bytes can possibly hold.
    uint64_t n = std::min<uint64_t>(e.count, bytes_left / std::max<size_t>(1, min_row_bytes));
    if (e.name == "vertex") {
      model_.positions.reserve(n * 3);
      remap_.reserve(n);
      if (has_color_) model_.colors.reserve(n * 4);
      if (has_normal_) model_.normals.reserve(n * 3);
      if (has_uv_) model_.uvs.reserve(n * 2);
    }
  }

  void report_progress(size_t pos) {
    if (options_.progress && data_.size() > 0)
      options_.progress(static_cast<double>(pos) / static_cast<double>(data_.size()));
  }

  Status read_ascii() {
    size_t pos = body_;
    size_t line_no = body_line_ - 1;
    std::vector<int64_t> poly;
    std::string_view line;
    auto next_line = [&]() -> bool {
      while (pos < data_.size()) {
        size_t end = data_.find('\n', pos);
        if (end == std::string_view::npos) end = data_.size();
        line = data_.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
        if (!trim(line).empty()) return true;
      }
      return false;
    };
    for (const auto& e : elements_) {
      reserve_for(e, data_.size() - std::min(pos, data_.size()), 2);
      const bool vertex = e.name == "vertex";
      for (uint64_t i = 0; i < e.count; ++i) {
        if (!next_line()) {
          return fail_line(line_no, "file ends after " + std::to_string(i) + " of " + std::to_string(e.count) + " " +
                                        e.name + " rows (declared on header line " + std::to_string(e.header_line) +
                                        ")");
        }
        const char* p = line.data();
        const char* end = line.data() + line.size();
        VertexRow row;
        auto next_number = [&](double& out) -> bool {
          while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
          if (p >= end) return false;
          auto [q, ec] = std::from_chars(p, end, out);
          if (ec != std::errc() || q == p) {
            // from_chars rejects "nan"/"inf" spellings some writers use; accept them explicitly.
            std::string_view rest(p, static_cast<size_t>(end - p));
            auto word_end = rest.find_first_of(" \t\r");
            std::string w = to_lower(rest.substr(0, word_end));
            if (w == "nan" || w == "-nan" || w == "inf" || w == "-inf") {
              out = w == "inf" ? INFINITY : w == "-inf" ? -INFINITY : NAN;
              p += w.size();
              return true;
            }
            return false;
          }
          p = q;
          return true;
        };
        for (const auto& prop : e.props) {
          double v = 0;
          if (prop.is_list) {
            if (!next_number(v) || v < 0 || !is_exact_integer(v)) {
              return fail_line(line_no, "bad list count for property \"" + prop.name + "\"");
            }
            auto n = static_cast<uint64_t>(v);
            const bool face = is_face_list(e, prop);
            if (face) poly.clear();
            for (uint64_t k = 0; k < n; ++k) {
              if (!next_number(v)) {
                return fail_line(line_no, "list \"" + prop.name + "\" declares " + std::to_string(n) +
                                              " items but has " + std::to_string(k));
              }
              if (face) poly.push_back(to_index(v));
            }
            if (face) add_polygon(poly);
          } else {
            if (!next_number(v)) {
              return fail_line(line_no, "expected a number for property \"" + prop.name + "\" of " + e.name + " " +
                                            std::to_string(i));
            }
            if (vertex) assign(row, prop.target, v, prop.type);
          }
        }
        if (vertex) commit_vertex(row);
        if ((i & 0xFFFF) == 0) report_progress(pos);
      }
    }
    return Status::Ok();
  }

  // Fast path: little-endian float x, y, z then optional uchar r, g, b(, a) and nothing else.
  bool try_fast_vertices(const Element& e, size_t& pos) {
    if (format_ != PlyFormat::kBinaryLittleEndian || e.name != "vertex") return false;
    const auto& p = e.props;
    auto is = [&](size_t i, Target t, ScalarType ty) {
      return i < p.size() && !p[i].is_list && p[i].target == t && p[i].type == ty;
    };
    if (!(is(0, Target::kX, ScalarType::kFloat32) && is(1, Target::kY, ScalarType::kFloat32) &&
          is(2, Target::kZ, ScalarType::kFloat32))) {
      return false;
    }
    size_t n_color = 0;
    if (p.size() == 3) {
      n_color = 0;
    } else if (p.size() == 6 && is(3, Target::kR, ScalarType::kUint8) && is(4, Target::kG, ScalarType::kUint8) &&
               is(5, Target::kB, ScalarType::kUint8)) {
      n_color = 3;
    } else if (p.size() == 7 && is(3, Target::kR, ScalarType::kUint8) && is(4, Target::kG, ScalarType::kUint8) &&
               is(5, Target::kB, ScalarType::kUint8) && is(6, Target::kA, ScalarType::kUint8)) {
      n_color = 4;
    } else {
      return false;
    }
    const size_t stride = 12 + n_color;
    const size_t n = e.count;  // already checked against the bytes left
    model_.positions.resize(n * 3);
    if (n_color) model_.colors.resize(n * 4);
    remap_.resize(n);
    float* out_p = model_.positions.data();
    uint8_t* out_c = model_.colors.data();
    const char* src = data_.data() + pos;
    size_t kept = 0;
    for (size_t i = 0; i < n; ++i, src += stride) {
      float xyz[3];
      std::memcpy(xyz, src, 12);
      std::memcpy(out_p + kept * 3, xyz, 12);
      if (n_color) {
        uint8_t c[4] = {255, 255, 255, 255};
        std::memcpy(c, src + 12, n_color);
        std::memcpy(out_c + kept * 4, c, 4);
      }
      // Branch-free finiteness: a float is finite when its exponent bits are not all ones.
      uint32_t bits[3];
      std::memcpy(bits, xyz, 12);
      const bool finite = ((bits[0] & 0x7f800000u) != 0x7f800000u) & ((bits[1] & 0x7f800000u) != 0x7f800000u) &
                          ((bits[2] & 0x7f800000u) != 0x7f800000u);
      remap_[i] = finite ? static_cast<int64_t>(kept) : -1;
      kept += finite;
    }
    model_.dropped_non_finite += n - kept;
    model_.positions.resize(kept * 3);
    if (n_color) model_.colors.resize(kept * 4);
    pos += n * stride;
    return true;
  }

  Status read_binary_body() {
    const bool swap = (format_ == PlyFormat::kBinaryBigEndian) != (std::endian::native == std::endian::big);
    size_t pos = body_;
    std::vector<int64_t> poly;
    for (const auto& e : elements_) {
      if (e.props.empty()) {
        // Rows of nothing: no data can prove such a count (a fuzzer's 4-billion-row element spun
        // here), so a vertex element without properties is refused and any other is skipped.
        if (e.name == "vertex" && e.count > 0) return fail_offset(pos, "element \"vertex\" has no properties");
        continue;
      }
      size_t min_row = 0;
      for (const auto& p : e.props) min_row += p.is_list ? type_size(p.count_type) : type_size(p.type);
      const size_t left = data_.size() - std::min(pos, data_.size());
      if (min_row > 0 && e.count > left / min_row) {
        return fail_offset(pos, "element \"" + e.name + "\" declares " + std::to_string(e.count) + " rows (at least " +
                                    std::to_string(min_row) + " bytes each) but only " + std::to_string(left) +
                                    " bytes follow (truncated file or wrong count)");
      }
      if (try_fast_vertices(e, pos)) continue;
      reserve_for(e, left, min_row);
      const bool vertex = e.name == "vertex";
      for (uint64_t i = 0; i < e.count; ++i) {
        VertexRow row;
        for (const auto& prop : e.props) {
          if (prop.is_list) {
            size_t cs = type_size(prop.count_type);
            if (pos + cs > data_.size())
              return fail_offset(pos, "file ends inside " + e.name + " " + std::to_string(i));
            double cv = read_binary(data_.data() + pos, prop.count_type, swap);
            if (cv < 0) return fail_offset(pos, "negative list count in " + e.name + " " + std::to_string(i));
            if (!is_exact_integer(cv)) {
              return fail_offset(pos, "list count in " + e.name + " " + std::to_string(i) + " is not an integer");
            }
            pos += cs;
            auto n = static_cast<uint64_t>(cv);
            size_t is = type_size(prop.type);
            if (n > (data_.size() - pos) / is) {
              return fail_offset(pos, "list \"" + prop.name + "\" of " + e.name + " " + std::to_string(i) +
                                          " declares " + std::to_string(n) + " items but the file ends first");
            }
            if (is_face_list(e, prop)) {
              poly.clear();
              for (uint64_t k = 0; k < n; ++k)
                poly.push_back(to_index(read_binary(data_.data() + pos + k * is, prop.type, swap)));
              add_polygon(poly);
            }
            pos += n * is;
          } else {
            size_t s = type_size(prop.type);
            if (pos + s > data_.size()) {
              return fail_offset(
                  pos, "file ends inside " + e.name + " " + std::to_string(i) + " of " + std::to_string(e.count));
            }
            if (vertex && prop.target != Target::kNone)
              assign(row, prop.target, read_binary(data_.data() + pos, prop.type, swap), prop.type);
            pos += s;
          }
        }
        if (vertex) commit_vertex(row);
        if ((i & 0xFFFF) == 0) report_progress(pos);
      }
    }
    return Status::Ok();
  }

  Result<Model> finish() {
    // Faces may come before vertices in the file; resolve indices now that all vertices are known.
    const auto n_declared = static_cast<int64_t>(remap_.size());
    size_t skipped = 0;
    model_.indices.reserve(face_indices_.size());
    for (size_t i = 0; i + 2 < face_indices_.size(); i += 3) {
      int64_t a = face_indices_[i], b = face_indices_[i + 1], c = face_indices_[i + 2];
      if (a < 0 || b < 0 || c < 0 || a >= n_declared || b >= n_declared || c >= n_declared) {
        return Error(name_ + ": face " + std::to_string(i / 3) + " refers to vertex " +
                     std::to_string(std::max({a, b, c}) >= n_declared ? std::max({a, b, c}) : std::min({a, b, c})) +
                     " but the file has " + std::to_string(n_declared) + " vertices");
      }
      int64_t ra = remap_[a], rb = remap_[b], rc = remap_[c];
      if (ra < 0 || rb < 0 || rc < 0) {
        ++skipped;  // a triangle touching a dropped (non-finite) vertex
        continue;
      }
      model_.indices.push_back(static_cast<uint32_t>(ra));
      model_.indices.push_back(static_cast<uint32_t>(rb));
      model_.indices.push_back(static_cast<uint32_t>(rc));
    }
    if (skipped)
      model_.warnings.push_back(std::to_string(skipped) + " triangles dropped with their non-finite vertices");
    model_.format = "ply " + format_name_;
    model_.recompute_bounds();
    if (options_.progress) options_.progress(1.0);
    return std::move(model_);
  }

  std::string_view data_;
  const std::string& name_;
  const LoadOptions& options_;
  PlyFormat format_ = PlyFormat::kAscii;
  std::string format_name_;
  std::vector<Element> elements_;
  size_t body_ = 0;
  size_t body_line_ = 0;
  bool has_[13] = {};
  bool has_color_ = false, has_normal_ = false, has_uv_ = false;
  std::vector<int64_t> remap_;
  std::vector<int64_t> face_indices_;
  Model model_;
};

}  // namespace

Result<Model> parse_ply(std::string_view data, const std::string& name, const LoadOptions& options) {
  return PlyParser(data, name, options).run();
}

Status write_ply(const std::filesystem::path& path, const Model& model, PlyFormat format) {
  std::string out;
  const size_t n = model.point_count();
  const bool colors = model.has_colors() && model.colors.size() == n * 4;
  const bool normals = model.has_normals() && model.normals.size() == n * 3;
  out += "ply\nformat ";
  out += format == PlyFormat::kAscii                ? "ascii"
         : format == PlyFormat::kBinaryLittleEndian ? "binary_little_endian"
                                                    : "binary_big_endian";
  out += " 1.0\ncomment written by fogscreen\n";
  out += "element vertex " + std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty uchar alpha\n";
  const size_t faces = model.triangle_count();
  if (faces) out += "element face " + std::to_string(faces) + "\nproperty list uchar uint vertex_indices\n";
  out += "end_header\n";
  const bool swap = (format == PlyFormat::kBinaryBigEndian) != (std::endian::native == std::endian::big);
  auto put = [&](auto v) {
    char b[sizeof(v)];
    std::memcpy(b, &v, sizeof(v));
    if (swap) std::reverse(b, b + sizeof(v));
    out.append(b, sizeof(v));
  };
  if (format == PlyFormat::kAscii) {
    char buf[64];
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        auto r = std::to_chars(buf, buf + sizeof(buf), model.positions[i * 3 + k]);
        out.append(buf, r.ptr);
        out += ' ';
      }
      if (normals) {
        for (int k = 0; k < 3; ++k) {
          auto r = std::to_chars(buf, buf + sizeof(buf), model.normals[i * 3 + k]);
          out.append(buf, r.ptr);
          out += ' ';
        }
      }
      if (colors) {
        for (int k = 0; k < 4; ++k) out += std::to_string(model.colors[i * 4 + k]) + ' ';
      }
      out.back() = '\n';
    }
    for (size_t f = 0; f < faces; ++f) {
      out += "3 " + std::to_string(model.indices[f * 3]) + ' ' + std::to_string(model.indices[f * 3 + 1]) + ' ' +
             std::to_string(model.indices[f * 3 + 2]) + '\n';
    }
  } else {
    out.reserve(out.size() + n * (12 + (normals ? 12 : 0) + (colors ? 4 : 0)) + faces * 13);
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) put(model.positions[i * 3 + k]);
      if (normals) {
        for (int k = 0; k < 3; ++k) put(model.normals[i * 3 + k]);
      }
      if (colors) out.append(reinterpret_cast<const char*>(&model.colors[i * 4]), 4);
    }
    for (size_t f = 0; f < faces; ++f) {
      out += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) put(model.indices[f * 3 + k]);
    }
  }
  return write_file_atomic(path, out);
}

}  // namespace fog::scenes
