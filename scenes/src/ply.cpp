// PLY reader and writer. Reader: ascii, binary_little_endian and binary_big_endian, every scalar type
// of the spec, any element order, list properties with any count/index types, unknown elements
// and properties skipped. Binary little-endian float x/y/z + uchar colour takes a fast path.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <unordered_map>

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
  bool face_list = false;  // the vertex_indices list of a face element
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

// Where a float-valued target of a row lives; nullptr for colours and unused properties.
float* float_slot(VertexRow& row, Target t) {
  switch (t) {
    case Target::kX:
    case Target::kY:
    case Target::kZ:
      return &row.xyz[static_cast<int>(t) - static_cast<int>(Target::kX)];
    case Target::kNx:
    case Target::kNy:
    case Target::kNz:
      return &row.n[static_cast<int>(t) - static_cast<int>(Target::kNx)];
    case Target::kU:
    case Target::kV:
      return &row.uv[static_cast<int>(t) - static_cast<int>(Target::kU)];
    default:
      return nullptr;
  }
}

// One ASCII row's cursor: numbers separated by blanks, with "nan"/"inf" spellings accepted.
struct AsciiCursor {
  const char* p;
  const char* end;

  // Past the blanks before the next number; false at the row's end.
  bool skip_blanks() {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    return p < end;
  }

  // For integer-typed properties, counts and indices: plain digits are read directly (from_chars
  // for doubles costs several times more); anything else ("1.0", "1e3", "nan") takes next().
  bool next_integer(double& out) {
    skip_blanks();
    const char* q = p;
    const bool neg = q < end && *q == '-';
    q += neg;
    uint64_t v = 0;
    const char* digits = q;
    while (q < end && q - digits < 18 && static_cast<unsigned>(*q - '0') < 10)
      v = v * 10 + static_cast<unsigned>(*q++ - '0');
    if (q == digits || (q < end && *q != ' ' && *q != '\t' && *q != '\r')) return next(out);
    out = neg ? -static_cast<double>(v) : static_cast<double>(v);
    p = q;
    return true;
  }

  // For float-typed properties that feed float arrays: parsed as a float at once (a double
  // parse rounded to float costs more and rounds twice); what from_chars refuses (out of range,
  // other nan/inf spellings) takes next().
  bool next_float(float& out) {
    if (!skip_blanks()) return false;
    auto [q, ec] = std::from_chars(p, end, out);
    if (ec == std::errc() && q != p) {
      p = q;
      return true;
    }
    double d = 0;
    if (!next(d)) return false;
    // Beyond float range is an infinity (its vertex is dropped and counted), never a UB cast.
    out = std::isfinite(d) && std::fabs(d) > FLT_MAX ? (d > 0 ? INFINITY : -INFINITY) : static_cast<float>(d);
    return true;
  }

  bool next(double& out) {
    if (!skip_blanks()) return false;
    auto [q, ec] = std::from_chars(p, end, out);
    if (ec == std::errc() && q != p) {
      p = q;
      return true;
    }
    if (ec == std::errc::result_out_of_range && q != p) {
      // Beyond double range: an overflowing coordinate is non-finite (dropped and counted).
      out = *p == '-' ? -INFINITY : INFINITY;
      p = q;
      return true;
    }
    // from_chars rejects "nan"/"inf" spellings some writers use; accept them explicitly.
    const char* w = p;
    while (w < end && *w != ' ' && *w != '\t' && *w != '\r') ++w;
    const std::string word = to_lower(std::string_view(p, static_cast<size_t>(w - p)));
    if (word == "nan" || word == "-nan" || word == "inf" || word == "-inf") {
      out = word == "inf" ? INFINITY : word == "-inf" ? -INFINITY : NAN;
      p = w;
      return true;
    }
    return false;
  }
};

bool is_finite3(const float* xyz) {
  // Branch-free: a float is finite when its exponent bits are not all ones.
  uint32_t bits[3];
  std::memcpy(bits, xyz, 12);
  return ((bits[0] & 0x7f800000u) != 0x7f800000u) & ((bits[1] & 0x7f800000u) != 0x7f800000u) &
         ((bits[2] & 0x7f800000u) != 0x7f800000u);
}

// Sentinel for a face index that is no vertex index at all (negative, fractional, > 2^32 - 2).
constexpr uint32_t kBadIndex = 0xFFFFFFFFu;

// Triangles (fan-split polygons) and optional per-triangle colours gathered by one thread.
struct FaceOut {
  std::vector<uint32_t> indices;
  std::vector<uint8_t> colors;  // rgba per triangle when the face element has colours
  std::vector<uint32_t> poly;
  uint64_t first_bad_face = UINT64_MAX;  // row of the first index that is no index
  int64_t first_bad_value = 0;
};

class PlyParser {
 public:
  PlyParser(std::string_view data, const std::string& name, const LoadOptions& options)
      : data_(data), name_(name), options_(options) {}

  Result<Model> run() {
    if (auto s = parse_header(); !s) return s.error();
    setup_layout();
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

  static Target face_target(std::string_view n) {
    if (n == "red" || n == "diffuse_red" || n == "r") return Target::kR;
    if (n == "green" || n == "diffuse_green" || n == "g") return Target::kG;
    if (n == "blue" || n == "diffuse_blue" || n == "b") return Target::kB;
    if (n == "alpha" || n == "diffuse_alpha" || n == "a") return Target::kA;
    return Target::kNone;
  }

  void setup_layout() {
    for (auto& e : elements_) {
      if (e.name == "vertex") {
        for (auto& p : e.props) {
          if (!p.is_list) p.target = vertex_target(p.name);
          has_[static_cast<int>(p.target)] = true;
        }
      } else if (e.name == "face") {
        for (auto& p : e.props) {
          p.face_list = is_face_list(e, p);
          if (!p.is_list) p.target = face_target(p.name);
          if (p.target == Target::kR || p.target == Target::kG || p.target == Target::kB) face_colors_ = true;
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

  // ---- vertices: written in place at their row, dropped rows compacted afterwards ----

  // Makes room for `n` more vertex rows; returns the first point index they occupy.
  size_t grow_vertices(size_t n) {
    const size_t base = model_.point_count();
    resize_big(model_.positions, (base + n) * 3);
    if (has_color_) resize_big(model_.colors, (base + n) * 4);
    if (has_normal_) resize_big(model_.normals, (base + n) * 3);
    if (has_uv_) resize_big(model_.uvs, (base + n) * 2);
    return base;
  }

  // Stores row `row` of the current vertex block at point `at`; false when it is non-finite.
  bool put_vertex(size_t at, const VertexRow& r) {
    std::memcpy(&model_.positions[at * 3], r.xyz, 12);
    if (has_color_) std::memcpy(&model_.colors[at * 4], r.rgba, 4);
    if (has_normal_) std::memcpy(&model_.normals[at * 3], r.n, 12);
    if (has_uv_) std::memcpy(&model_.uvs[at * 2], r.uv, 8);
    return is_finite3(r.xyz);
  }

  // After a block of `n` rows stored from point `base`: records the dropped rows (per-chunk lists,
  // in order, as offsets within the block) and closes the gaps they left.
  void settle_vertices(size_t base, size_t n, std::vector<std::vector<uint64_t>>& dropped) {
    size_t total = 0;
    for (auto& d : dropped) total += d.size();
    if (total > 0) {
      size_t write = base + dropped_first(dropped);
      size_t next_drop_chunk = 0, next_drop = 0;
      auto is_dropped = [&](size_t row) {
        while (next_drop_chunk < dropped.size() && next_drop >= dropped[next_drop_chunk].size()) {
          ++next_drop_chunk;
          next_drop = 0;
        }
        if (next_drop_chunk < dropped.size() && dropped[next_drop_chunk][next_drop] == row) {
          ++next_drop;
          return true;
        }
        return false;
      };
      for (size_t row = write - base; row < n; ++row) {
        if (is_dropped(row)) continue;
        const size_t from = base + row;
        if (from != write) {
          std::memmove(&model_.positions[write * 3], &model_.positions[from * 3], 12);
          if (has_color_) std::memmove(&model_.colors[write * 4], &model_.colors[from * 4], 4);
          if (has_normal_) std::memmove(&model_.normals[write * 3], &model_.normals[from * 3], 12);
          if (has_uv_) std::memmove(&model_.uvs[write * 2], &model_.uvs[from * 2], 8);
        }
        ++write;
      }
      model_.positions.resize(write * 3);
      if (has_color_) model_.colors.resize(write * 4);
      if (has_normal_) model_.normals.resize(write * 3);
      if (has_uv_) model_.uvs.resize(write * 2);
      for (auto& d : dropped)
        for (uint64_t r : d) dropped_rows_.push_back(vertex_rows_ + r);
      model_.dropped_non_finite += total;
    }
    vertex_rows_ += n;
  }

  static size_t dropped_first(const std::vector<std::vector<uint64_t>>& dropped) {
    for (const auto& d : dropped)
      if (!d.empty()) return d.front();
    return 0;
  }

  void report_progress(size_t pos) {
    if (options_.progress && data_.size() > 0)
      options_.progress(std::min(1.0, static_cast<double>(pos) / static_cast<double>(data_.size())));
  }

  // ---- faces ----

  static void add_polygon(FaceOut& out, const uint8_t* rgba) {
    const auto& poly = out.poly;
    if (poly.size() < 3) return;
    for (size_t i = 1; i + 1 < poly.size(); ++i) {
      out.indices.push_back(poly[0]);
      out.indices.push_back(poly[i]);
      out.indices.push_back(poly[i + 1]);
      if (rgba) out.colors.insert(out.colors.end(), rgba, rgba + 4);
    }
  }

  static uint32_t index_of(double v, FaceOut& out, uint64_t row) {
    const int64_t i = to_index(v);
    if (i < 0 || i >= static_cast<int64_t>(kBadIndex)) {
      if (row < out.first_bad_face) {
        out.first_bad_face = row;
        out.first_bad_value = i;
      }
      return kBadIndex;
    }
    return static_cast<uint32_t>(i);
  }

  void merge_faces(std::vector<FaceOut>& parts) {
    size_t total = model_.indices.size();
    for (const auto& part : parts) total += part.indices.size();
    if (!model_.indices.empty() || parts.size() > 1) reserve_big(model_.indices, total);
    for (auto& part : parts) {
      if (part.first_bad_face != UINT64_MAX && bad_face_ == UINT64_MAX) {
        bad_face_ = part.first_bad_face;
        bad_face_value_ = part.first_bad_value;
      }
      if (parts.size() == 1 && model_.indices.empty()) {
        model_.indices = std::move(part.indices);
      } else {
        model_.indices.insert(model_.indices.end(), part.indices.begin(), part.indices.end());
      }
      if (face_colors_) face_rgba_.insert(face_rgba_.end(), part.colors.begin(), part.colors.end());
      part = FaceOut{};
    }
  }

  // ---- ASCII ----

  struct LineSpan {
    size_t offset = 0;   // first byte of the row's line
    size_t line_no = 0;  // its 1-based line number
  };

  // Finds the lines of `count` non-blank rows from `pos`, recording where each of `chunks` equal
  // parts starts; `pos`/`line_no` move past the element. Fails when the file ends first.
  Status scan_rows(const Element& e, size_t& pos, size_t& line_no, unsigned chunks, std::vector<LineSpan>& starts) {
    starts.assign(chunks + 1, {});
    unsigned next_chunk = 0;
    const char* d = data_.data();
    const size_t size = data_.size();
    for (uint64_t i = 0; i < e.count; ++i) {
      // Next non-blank line.
      while (true) {
        if (pos >= size) {
          return fail_line(line_no, "file ends after " + std::to_string(i) + " of " + std::to_string(e.count) + " " +
                                        e.name + " rows (declared on header line " + std::to_string(e.header_line) +
                                        ")");
        }
        const char* nl = static_cast<const char*>(std::memchr(d + pos, '\n', size - pos));
        const size_t end = nl ? static_cast<size_t>(nl - d) : size;
        ++line_no;
        size_t k = pos;
        while (k < end && (d[k] == ' ' || d[k] == '\t' || d[k] == '\r')) ++k;
        if (k < end) {
          while (next_chunk < chunks && i >= e.count * next_chunk / chunks) starts[next_chunk++] = {pos, line_no};
          pos = end + 1;
          break;
        }
        pos = end + 1;
      }
    }
    while (next_chunk <= chunks) starts[next_chunk++] = {pos, line_no + 1};
    return Status::Ok();
  }

  // Parses rows [first, last) of `e` starting at `at`; the first error (with its line) goes to `err`.
  bool parse_ascii_rows(const Element& e, LineSpan at, uint64_t first, uint64_t last, size_t vbase,
                        std::vector<uint64_t>* dropped, FaceOut* faces, std::string& err, size_t& err_line,
                        unsigned progress_scale) {
    const char* d = data_.data();
    const size_t size = data_.size();
    size_t pos = at.offset;
    size_t line_no = at.line_no - 1;
    const bool vertex = e.name == "vertex";
    if (faces) {
      faces->indices.reserve((last - first) * 3);  // a hint: triangles are the common case
      if (face_colors_) faces->colors.reserve((last - first) * 4);
    }
    for (uint64_t i = first; i < last; ++i) {
      size_t end;
      while (true) {  // the next non-blank line (scan_rows proved it exists)
        const char* nl = static_cast<const char*>(std::memchr(d + pos, '\n', size - pos));
        end = nl ? static_cast<size_t>(nl - d) : size;
        ++line_no;
        size_t k = pos;
        while (k < end && (d[k] == ' ' || d[k] == '\t' || d[k] == '\r')) ++k;
        if (k < end) break;
        pos = end + 1;
      }
      AsciiCursor cur{d + pos, d + end};
      pos = end + 1;
      VertexRow row;
      uint8_t face_rgba[4] = {255, 255, 255, 255};
      bool had_face = false;
      for (const auto& prop : e.props) {
        double v = 0;
        if (prop.is_list) {
          if (!cur.next_integer(v) || v < 0 || !is_exact_integer(v)) {
            err = "bad list count for property \"" + prop.name + "\"";
            err_line = line_no;
            return false;
          }
          auto n = static_cast<uint64_t>(v);
          const bool face = faces && prop.face_list;
          if (face) faces->poly.clear();
          const bool integer_items = is_integer(prop.type);
          for (uint64_t k = 0; k < n; ++k) {
            if (!(integer_items ? cur.next_integer(v) : cur.next(v))) {
              err = "list \"" + prop.name + "\" declares " + std::to_string(n) + " items but has " + std::to_string(k);
              err_line = line_no;
              return false;
            }
            if (face) faces->poly.push_back(index_of(v, *faces, i));
          }
          had_face = had_face || face;
        } else if (vertex && prop.type == ScalarType::kFloat32 && float_slot(row, prop.target)) {
          if (!cur.next_float(*float_slot(row, prop.target))) {
            err = "expected a number for property \"" + prop.name + "\" of " + e.name + " " + std::to_string(i);
            err_line = line_no;
            return false;
          }
        } else {
          if (!(is_integer(prop.type) ? cur.next_integer(v) : cur.next(v))) {
            err = "expected a number for property \"" + prop.name + "\" of " + e.name + " " + std::to_string(i);
            err_line = line_no;
            return false;
          }
          if (vertex) {
            assign(row, prop.target, v, prop.type);
          } else if (faces && prop.target != Target::kNone) {
            face_rgba[static_cast<int>(prop.target) - static_cast<int>(Target::kR)] = to_color_byte(v, prop.type);
          }
        }
      }
      if (vertex && !put_vertex(vbase + (i - first), row)) dropped->push_back(i);
      if (had_face) add_polygon(*faces, face_colors_ ? face_rgba : nullptr);
      // Only the calling thread's chunk reports, scaled to the whole element (progress contract).
      if (progress_scale && ((i - first) & 0xFFFF) == 0xFFFF)
        report_progress(at.offset + (pos - at.offset) * progress_scale);
    }
    return true;
  }

  Status read_ascii() {
    size_t pos = body_;
    size_t line_no = body_line_ - 1;
    for (const auto& e : elements_) {
      const bool vertex = e.name == "vertex";
      const bool face = e.name == "face";
      // Rows are split between threads at line boundaries found by one memchr pass, from 8 MB of
      // text (below that, on a loaded 2-core machine, waiting for a second thread costs more).
      // A count beyond the bytes left cannot be met (scan_rows says where the file ends).
      const size_t left = data_.size() - std::min(pos, data_.size());
      const unsigned threads = e.count > left ? 1u : loader_threads(left / 64, 1 << 16);
      std::vector<LineSpan> starts;
      if (auto s = scan_rows(e, pos, line_no, threads, starts); !s) return s;
      const size_t vbase = vertex ? grow_vertices(e.count) : 0;
      std::vector<std::vector<uint64_t>> dropped(threads);
      std::vector<FaceOut> faces(face ? threads : 0);
      std::vector<std::string> errs(threads);
      std::vector<size_t> err_lines(threads, 0);
      std::vector<char> ok(threads, 1);
      parallel_chunks(e.count, threads, [&](unsigned c, size_t b, size_t end) {
        ok[c] = parse_ascii_rows(e, starts[c], b, end, vbase + b, &dropped[c], face ? &faces[c] : nullptr, errs[c],
                                 err_lines[c], c == 0 ? threads : 0);
      });
      for (unsigned c = 0; c < threads; ++c)
        if (!ok[c]) return fail_line(err_lines[c], errs[c]);
      if (vertex) settle_vertices(vbase, e.count, dropped);
      if (face) merge_faces(faces);
      report_progress(pos);
    }
    return Status::Ok();
  }

  // ---- binary ----

  // Vertex rows of fixed size (no list properties): decoded in parallel, in place.
  void read_fixed_vertices(const Element& e, size_t pos, size_t stride, bool swap) {
    const size_t n = e.count;  // already checked against the bytes left
    const size_t base = grow_vertices(n);
    struct Op {
      size_t offset;
      ScalarType type;
      Target target;
    };
    std::vector<Op> ops;
    size_t off = 0;
    for (const auto& p : e.props) {
      if (p.target != Target::kNone) ops.push_back({off, p.type, p.target});
      off += type_size(p.type);
    }
    auto is = [&](size_t i, Target t, ScalarType ty) {
      return i < e.props.size() && e.props[i].target == t && e.props[i].type == ty;
    };
    // The common layout (float x, y, z then optional uchar r, g, b(, a), little-endian) is copied
    // without per-property dispatch.
    size_t fast_color = SIZE_MAX;
    if (!swap && is(0, Target::kX, ScalarType::kFloat32) && is(1, Target::kY, ScalarType::kFloat32) &&
        is(2, Target::kZ, ScalarType::kFloat32)) {
      if (e.props.size() == 3) {
        fast_color = 0;
      } else if (is(3, Target::kR, ScalarType::kUint8) && is(4, Target::kG, ScalarType::kUint8) &&
                 is(5, Target::kB, ScalarType::kUint8)) {
        if (e.props.size() == 6) fast_color = 3;
        if (e.props.size() == 7 && is(6, Target::kA, ScalarType::kUint8)) fast_color = 4;
      }
    }
    const char* src0 = data_.data() + pos;
    const unsigned threads = loader_threads(n);
    std::vector<std::vector<uint64_t>> dropped(threads);
    parallel_chunks(n, threads, [&](unsigned c, size_t b, size_t end) {
      auto& drop = dropped[c];
      if (fast_color != SIZE_MAX) {
        float* out_p = model_.positions.data() + (base + b) * 3;
        uint8_t* out_c = fast_color ? model_.colors.data() + (base + b) * 4 : nullptr;
        const char* src = src0 + b * stride;
        for (size_t i = b; i < end; ++i, src += stride, out_p += 3) {
          std::memcpy(out_p, src, 12);
          if (out_c) {
            uint8_t rgba[4] = {255, 255, 255, 255};
            std::memcpy(rgba, src + 12, fast_color);
            std::memcpy(out_c, rgba, 4);
            out_c += 4;
          }
          if (!is_finite3(out_p)) [[unlikely]]
            drop.push_back(i);
        }
        return;
      }
      const char* src = src0 + b * stride;
      for (size_t i = b; i < end; ++i, src += stride) {
        VertexRow row;
        for (const Op& op : ops) assign(row, op.target, read_binary(src + op.offset, op.type, swap), op.type);
        if (!put_vertex(base + i, row)) drop.push_back(i);
      }
    });
    settle_vertices(base, n, dropped);
  }

  // Faces as the common layout: uchar count, int/uint indices, then optional colour bytes.
  bool try_fast_faces(const Element& e, size_t& pos) {
    if (format_ != PlyFormat::kBinaryLittleEndian || std::endian::native != std::endian::little) return false;
    if (e.props.empty() || !is_face_list(e, e.props[0]) || e.props[0].count_type != ScalarType::kUint8) return false;
    if (e.props[0].type != ScalarType::kInt32 && e.props[0].type != ScalarType::kUint32) return false;
    size_t n_color = 0;
    for (size_t i = 1; i < e.props.size(); ++i) {
      const auto& p = e.props[i];
      if (p.is_list || p.type != ScalarType::kUint8 || p.target == Target::kNone) return false;
      if (static_cast<size_t>(p.target) - static_cast<size_t>(Target::kR) != i - 1) return false;  // r, g, b, a order
      ++n_color;
    }
    FaceOut out;
    const bool colors = face_colors_;  // one rgba per triangle whenever the faces have colours
    out.indices.reserve(std::min<uint64_t>(e.count, (data_.size() - pos) / 13) * 3);
    const char* d = data_.data();
    const size_t size = data_.size();
    for (uint64_t i = 0; i < e.count; ++i) {
      if (pos >= size) return false;  // the general path names the offset
      const auto n = static_cast<uint8_t>(d[pos]);
      if (pos + 1 + size_t{n} * 4 + n_color > size) return false;
      const char* src = d + pos + 1;
      uint8_t rgba[4] = {255, 255, 255, 255};
      if (n_color) std::memcpy(rgba, src + size_t{n} * 4, n_color);
      if (n == 3 && e.props[0].type == ScalarType::kUint32) {
        uint32_t tri[3];
        std::memcpy(tri, src, 12);
        if (tri[0] == kBadIndex || tri[1] == kBadIndex || tri[2] == kBadIndex) {
          if (i < out.first_bad_face) out.first_bad_face = i, out.first_bad_value = kBadIndex;
        }
        out.indices.insert(out.indices.end(), tri, tri + 3);
        if (colors) out.colors.insert(out.colors.end(), rgba, rgba + 4);
      } else {
        out.poly.clear();
        for (size_t k = 0; k < n; ++k) {
          double v = e.props[0].type == ScalarType::kUint32 ? load_raw<uint32_t>(src + 4 * k, false)
                                                            : load_raw<int32_t>(src + 4 * k, false);
          out.poly.push_back(index_of(v, out, i));
        }
        add_polygon(out, colors ? rgba : nullptr);
      }
      pos += 1 + size_t{n} * 4 + n_color;
    }
    std::vector<FaceOut> parts;
    parts.push_back(std::move(out));
    merge_faces(parts);
    return true;
  }

  Status read_binary_body() {
    const bool swap = (format_ == PlyFormat::kBinaryBigEndian) != (std::endian::native == std::endian::big);
    size_t pos = body_;
    for (const auto& e : elements_) {
      if (e.props.empty()) {
        // Rows of nothing: no data can prove such a count (a fuzzer's 4-billion-row element spun
        // here), so a vertex element without properties is refused and any other is skipped.
        if (e.name == "vertex" && e.count > 0) return fail_offset(pos, "element \"vertex\" has no properties");
        continue;
      }
      size_t min_row = 0;
      bool fixed = true;
      for (const auto& p : e.props) {
        min_row += p.is_list ? type_size(p.count_type) : type_size(p.type);
        fixed = fixed && !p.is_list;
      }
      const size_t left = data_.size() - std::min(pos, data_.size());
      if (min_row > 0 && e.count > left / min_row) {
        return fail_offset(pos, "element \"" + e.name + "\" declares " + std::to_string(e.count) + " rows (at least " +
                                    std::to_string(min_row) + " bytes each) but only " + std::to_string(left) +
                                    " bytes follow (truncated file or wrong count)");
      }
      const bool vertex = e.name == "vertex";
      if (fixed) {
        if (vertex) read_fixed_vertices(e, pos, min_row, swap);
        if (e.name == "face" && face_colors_) {
          // A face element without an index list carries nothing to draw.
        }
        pos += e.count * min_row;
        report_progress(pos);
        continue;
      }
      if (e.name == "face") {
        size_t fast_pos = pos;
        if (try_fast_faces(e, fast_pos)) {
          pos = fast_pos;
          report_progress(pos);
          continue;
        }
      }
      const size_t vbase = vertex ? grow_vertices(e.count) : 0;
      std::vector<std::vector<uint64_t>> dropped(1);
      std::vector<FaceOut> faces(1);
      FaceOut& fo = faces[0];
      for (uint64_t i = 0; i < e.count; ++i) {
        VertexRow row;
        uint8_t face_rgba[4] = {255, 255, 255, 255};
        bool had_face = false;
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
              fo.poly.clear();
              for (uint64_t k = 0; k < n; ++k)
                fo.poly.push_back(index_of(read_binary(data_.data() + pos + k * is, prop.type, swap), fo, i));
              had_face = true;
            }
            pos += n * is;
          } else {
            size_t s = type_size(prop.type);
            if (pos + s > data_.size()) {
              return fail_offset(
                  pos, "file ends inside " + e.name + " " + std::to_string(i) + " of " + std::to_string(e.count));
            }
            if (vertex && prop.target != Target::kNone) {
              assign(row, prop.target, read_binary(data_.data() + pos, prop.type, swap), prop.type);
            } else if (e.name == "face" && prop.target != Target::kNone) {
              face_rgba[static_cast<int>(prop.target) - static_cast<int>(Target::kR)] =
                  to_color_byte(read_binary(data_.data() + pos, prop.type, swap), prop.type);
            }
            pos += s;
          }
        }
        if (vertex && !put_vertex(vbase + i, row)) dropped[0].push_back(i);
        if (had_face) add_polygon(fo, face_colors_ ? face_rgba : nullptr);
        if ((i & 0xFFFF) == 0) report_progress(pos);
      }
      if (vertex) settle_vertices(vbase, e.count, dropped);
      if (e.name == "face") merge_faces(faces);
    }
    return Status::Ok();
  }

  // ---- resolving ----

  // The kept point a declared vertex row became, or -1 when it was dropped.
  int64_t kept_index(uint32_t row) const {
    auto it = std::lower_bound(dropped_rows_.begin(), dropped_rows_.end(), uint64_t{row});
    if (it != dropped_rows_.end() && *it == row) return -1;
    return static_cast<int64_t>(row) - (it - dropped_rows_.begin());
  }

  Result<Model> finish() {
    // Faces may come before vertices in the file; indices are checked now that all are known.
    const uint64_t n_declared = vertex_rows_;
    auto& idx = model_.indices;
    for (size_t i = 0; i < idx.size(); ++i) {
      if (idx[i] >= n_declared) [[unlikely]] {
        const size_t tri = i / 3;
        int64_t shown = idx[i];
        if (idx[i] == kBadIndex && bad_face_ != UINT64_MAX) shown = bad_face_value_;
        // Report the largest offender of the triangle when it is too big, else the bad one.
        for (size_t k = tri * 3; k < tri * 3 + 3; ++k)
          if (idx[k] != kBadIndex && idx[k] >= n_declared && static_cast<int64_t>(idx[k]) > shown) shown = idx[k];
        return Error(name_ + ": face " + std::to_string(tri) + " refers to vertex " + std::to_string(shown) +
                     " but the file has " + std::to_string(n_declared) + " vertices");
      }
    }
    if (!dropped_rows_.empty() && !idx.empty()) {
      size_t skipped = 0, write = 0;
      for (size_t t = 0; t + 2 < idx.size(); t += 3) {
        const int64_t a = kept_index(idx[t]), b = kept_index(idx[t + 1]), c = kept_index(idx[t + 2]);
        if (a < 0 || b < 0 || c < 0) {
          ++skipped;  // a triangle touching a dropped (non-finite) vertex
          continue;
        }
        idx[write] = static_cast<uint32_t>(a);
        idx[write + 1] = static_cast<uint32_t>(b);
        idx[write + 2] = static_cast<uint32_t>(c);
        if (!face_rgba_.empty()) std::memmove(&face_rgba_[write / 3 * 4], &face_rgba_[t / 3 * 4], 4);
        write += 3;
      }
      idx.resize(write);
      if (!face_rgba_.empty()) face_rgba_.resize(write / 3 * 4);
      if (skipped) model_.add_warning("dropped faces", std::to_string(skipped) + " triangles with non-finite vertices");
    }
    if (!face_rgba_.empty()) apply_face_colors();
    model_.format = "ply " + format_name_;
    model_.recompute_bounds();
    if (options_.progress) options_.progress(1.0);
    return std::move(model_);
  }

  // Per-face colours become vertex colours: a vertex shared by faces of different colours is split
  // (one copy per colour), so each face draws flat in its colour. With vertex colours present they
  // win and the face colours are reported unused.
  void apply_face_colors() {
    if (has_color_) {
      model_.add_warning("dropped attribute", "face colours ignored: the vertices have their own colours");
      return;
    }
    auto& idx = model_.indices;
    const size_t n = model_.point_count();
    model_.colors.assign(n * 4, 255);
    std::vector<uint8_t> claimed(n, 0);
    std::unordered_map<uint64_t, uint32_t> copies;  // (vertex << 32 | rgba) -> split vertex
    auto rgba_key = [](const uint8_t* c) {
      uint32_t k;
      std::memcpy(&k, c, 4);
      return k;
    };
    size_t split = 0;
    for (size_t i = 0; i < idx.size(); ++i) {
      const uint8_t* c = &face_rgba_[i / 3 * 4];
      const uint32_t v = idx[i];
      if (!claimed[v]) {
        claimed[v] = 1;
        std::memcpy(&model_.colors[size_t{v} * 4], c, 4);
        continue;
      }
      if (std::memcmp(&model_.colors[size_t{v} * 4], c, 4) == 0) continue;
      const uint64_t key = (uint64_t{v} << 32) | rgba_key(c);
      auto [it, fresh] = copies.try_emplace(key, static_cast<uint32_t>(model_.point_count()));
      if (fresh) {
        ++split;
        for (int k = 0; k < 3; ++k) model_.positions.push_back(model_.positions[size_t{v} * 3 + k]);
        if (!model_.normals.empty())
          for (int k = 0; k < 3; ++k) model_.normals.push_back(model_.normals[size_t{v} * 3 + k]);
        if (!model_.uvs.empty())
          for (int k = 0; k < 2; ++k) model_.uvs.push_back(model_.uvs[size_t{v} * 2 + k]);
        model_.colors.insert(model_.colors.end(), c, c + 4);
      }
      idx[i] = it->second;
    }
    if (split) model_.metadata.push_back("face colours: " + std::to_string(split) + " vertices split between colours");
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
  bool face_colors_ = false;
  uint64_t vertex_rows_ = 0;            // declared vertex rows read so far
  std::vector<uint64_t> dropped_rows_;  // declared rows dropped as non-finite, ascending
  std::vector<uint8_t> face_rgba_;      // rgba per triangle when the faces have colours
  uint64_t bad_face_ = UINT64_MAX;      // first face row holding something that is no index
  int64_t bad_face_value_ = 0;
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
  // Alpha is written only when some vertex is not opaque (x/y/z + rgb is the common layout).
  bool alpha = false;
  for (size_t i = 3; colors && !alpha && i < model.colors.size(); i += 4) alpha = model.colors[i] != 255;
  const bool normals = model.has_normals() && model.normals.size() == n * 3;
  out += "ply\nformat ";
  out += format == PlyFormat::kAscii                ? "ascii"
         : format == PlyFormat::kBinaryLittleEndian ? "binary_little_endian"
                                                    : "binary_big_endian";
  out += " 1.0\ncomment written by fogscreen\n";
  out += "element vertex " + std::to_string(n) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colors) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (alpha) out += "property uchar alpha\n";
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
        for (int k = 0; k < (alpha ? 4 : 3); ++k) out += std::to_string(model.colors[i * 4 + k]) + ' ';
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
      if (colors) out.append(reinterpret_cast<const char*>(&model.colors[i * 4]), alpha ? 4 : 3);
    }
    for (size_t f = 0; f < faces; ++f) {
      out += static_cast<char>(3);
      for (int k = 0; k < 3; ++k) put(model.indices[f * 3 + k]);
    }
  }
  return write_file_atomic(path, out);
}

}  // namespace fog::scenes
