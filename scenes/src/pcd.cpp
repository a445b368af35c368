// PCD (Point Cloud Library) reader: ascii, binary and binary_compressed (LZF, fields stored one
// after another), x/y/z with packed rgb/rgba, organised clouds with NaN holes (dropped, counted).
#include <charconv>
#include <cmath>
#include <cstring>

#include "fog/core/strings.hpp"
#include "fog/scenes/loaders.hpp"
#include "loader_util.hpp"

namespace fog::scenes {

namespace {

struct Field {
  std::string name;
  size_t size = 4;
  char type = 'F';
  size_t count = 1;
  size_t offset = 0;  // within a binary record
};

// LZF decompression (the liblzf format PCL uses). Returns false on malformed input.
bool lzf_decompress(const uint8_t* in, size_t in_len, uint8_t* out, size_t out_len, size_t& written) {
  size_t ip = 0, op = 0;
  while (ip < in_len) {
    unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      size_t len = ctrl + 1;
      if (ip + len > in_len || op + len > out_len) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      size_t len = ctrl >> 5;
      if (len == 7) {
        if (ip >= in_len) return false;
        len += in[ip++];
      }
      if (ip >= in_len) return false;
      size_t back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
      len += 2;
      if (back > op || op + len > out_len) return false;
      for (size_t k = 0; k < len; ++k, ++op) out[op] = out[op - back];  // may overlap
    }
  }
  written = op;
  return true;
}

double read_value(const uint8_t* p, const Field& f) {
  switch (f.type) {
    case 'F':
      if (f.size == 4) {
        float v;
        std::memcpy(&v, p, 4);
        return v;
      }
      if (f.size == 8) {
        double v;
        std::memcpy(&v, p, 8);
        return v;
      }
      break;
    case 'U':
      if (f.size == 1) return *p;
      if (f.size == 2) {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      if (f.size == 4) {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      if (f.size == 8) {
        uint64_t v;
        std::memcpy(&v, p, 8);
        return static_cast<double>(v);
      }
      break;
    case 'I':
      if (f.size == 1) return static_cast<int8_t>(*p);
      if (f.size == 2) {
        int16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      if (f.size == 4) {
        int32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      if (f.size == 8) {
        int64_t v;
        std::memcpy(&v, p, 8);
        return static_cast<double>(v);
      }
      break;
  }
  return 0;
}

}  // namespace

Result<Model> parse_pcd(std::string_view data, const std::string& name, const LoadOptions& options) {
  auto fail_line = [&](size_t line, const std::string& m) {
    return Error(name + ":" + std::to_string(line) + ": " + m);
  };
  std::vector<Field> fields;
  uint64_t width = 0, height = 1, points = 0;
  bool have_points = false;
  std::string data_kind;
  size_t pos = 0, line_no = 0;
  while (data_kind.empty()) {
    if (pos >= data.size()) return fail_line(line_no, "header ends without a DATA line");
    size_t end = data.find('\n', pos);
    if (end == std::string_view::npos) end = data.size();
    std::string_view line = data.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    auto tok = split_whitespace(line);
    if (tok.empty() || tok[0][0] == '#') continue;
    auto key = tok[0];
    auto parse_u64 = [&](std::string_view s, uint64_t& out) {
      auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
      return ec == std::errc() && p == s.data() + s.size();
    };
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      fields.clear();
      for (size_t i = 1; i < tok.size(); ++i) fields.push_back({std::string(tok[i])});
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (tok.size() - 1 != fields.size()) {
        return fail_line(line_no, std::string(key) + " has " + std::to_string(tok.size() - 1) +
                                      " entries but FIELDS has " + std::to_string(fields.size()));
      }
      for (size_t i = 1; i < tok.size(); ++i) {
        auto& f = fields[i - 1];
        if (key == "TYPE") {
          if (tok[i].size() != 1 || (tok[i][0] != 'F' && tok[i][0] != 'U' && tok[i][0] != 'I')) {
            return fail_line(line_no, "TYPE must be F, U or I, got \"" + std::string(tok[i]) + "\"");
          }
          f.type = tok[i][0];
        } else {
          uint64_t v = 0;
          if (!parse_u64(tok[i], v) || v == 0 || v > 1 << 16)
            return fail_line(line_no, "bad " + std::string(key) + " value \"" + std::string(tok[i]) + "\"");
          if (key == "SIZE") {
            if (v != 1 && v != 2 && v != 4 && v != 8) return fail_line(line_no, "SIZE must be 1, 2, 4 or 8");
            f.size = v;
          } else {
            f.count = v;
          }
        }
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      uint64_t v = 0;
      if (tok.size() != 2 || !parse_u64(tok[1], v))
        return fail_line(line_no, std::string(key) + " needs one non-negative integer");
      if (key == "WIDTH") width = v;
      if (key == "HEIGHT") height = v;
      if (key == "POINTS") {
        points = v;
        have_points = true;
      }
    } else if (key == "DATA") {
      if (tok.size() != 2) return fail_line(line_no, "DATA needs ascii, binary or binary_compressed");
      data_kind = std::string(tok[1]);
      if (data_kind != "ascii" && data_kind != "binary" && data_kind != "binary_compressed") {
        return fail_line(line_no, "unknown DATA kind \"" + data_kind + "\"");
      }
    } else {
      return fail_line(line_no, "unknown header line \"" + std::string(line.substr(0, 40)) + "\"");
    }
  }
  if (fields.empty()) return Error(name + ": header has no FIELDS");
  if (!have_points) points = width * height;
  if (width * height != points) {
    return Error(name + ": WIDTH x HEIGHT (" + std::to_string(width) + " x " + std::to_string(height) +
                 ") disagrees with POINTS " + std::to_string(points));
  }
  int ix = -1, iy = -1, iz = -1, irgb = -1, inx = -1, iny = -1, inz = -1;
  size_t record = 0;
  for (size_t i = 0; i < fields.size(); ++i) {
    auto& f = fields[i];
    f.offset = record;
    record += f.size * f.count;
    if (f.name == "x") ix = static_cast<int>(i);
    if (f.name == "y") iy = static_cast<int>(i);
    if (f.name == "z") iz = static_cast<int>(i);
    if (f.name == "rgb" || f.name == "rgba") irgb = static_cast<int>(i);
    if (f.name == "normal_x") inx = static_cast<int>(i);
    if (f.name == "normal_y") iny = static_cast<int>(i);
    if (f.name == "normal_z") inz = static_cast<int>(i);
  }
  if (ix < 0 || iy < 0 || iz < 0) return Error(name + ": FIELDS lacks x, y and z");
  const bool has_rgb = irgb >= 0 && fields[irgb].size == 4;
  const bool alpha = has_rgb && fields[irgb].name == "rgba";
  const bool has_normals = inx >= 0 && iny >= 0 && inz >= 0;

  Model m;
  m.format = "pcd " + data_kind;
  auto add_point = [&](double x, double y, double z, uint32_t rgb, double nx, double ny, double nz) {
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
      ++m.dropped_non_finite;
      return;
    }
    m.positions.insert(m.positions.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    if (has_rgb) {
      m.colors.insert(m.colors.end(),
                      {static_cast<uint8_t>(rgb >> 16), static_cast<uint8_t>(rgb >> 8), static_cast<uint8_t>(rgb),
                       alpha ? static_cast<uint8_t>(rgb >> 24) : uint8_t{255}});
    }
    if (has_normals)
      m.normals.insert(m.normals.end(), {static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz)});
  };
  auto rgb_bits = [&](const uint8_t* p) {
    uint32_t v;
    std::memcpy(&v, p, 4);  // the float's bit pattern is the packed colour
    return v;
  };
  const size_t body = std::min(pos, data.size());
  const size_t left = data.size() - body;

  if (data_kind == "ascii") {
    size_t columns = 0;
    for (const auto& f : fields) columns += f.count;
    m.positions.reserve(std::min<uint64_t>(points, left / 2) * 3);
    std::vector<double> vals(columns);
    std::vector<std::string_view> tok;
    for (uint64_t i = 0; i < points; ++i) {
      std::string_view line;
      do {
        if (pos >= data.size())
          return fail_line(line_no,
                           "file ends after " + std::to_string(i) + " of " + std::to_string(points) + " points");
        size_t end = data.find('\n', pos);
        if (end == std::string_view::npos) end = data.size();
        line = data.substr(pos, end - pos);
        pos = end + 1;
        ++line_no;
      } while (trim(line).empty());
      split_into(line, tok);
      if (tok.size() != columns) {
        return fail_line(line_no, "expected " + std::to_string(columns) + " values, got " + std::to_string(tok.size()));
      }
      for (size_t c = 0; c < columns; ++c) {
        if (tok[c].size() <= 4 && tok[c].find_first_of("nN") != std::string_view::npos) {
          const std::string low = to_lower(tok[c]);
          if (low == "nan" || low == "-nan") {
            vals[c] = NAN;
            continue;
          }
        }
        auto [p, ec] = std::from_chars(tok[c].data(), tok[c].data() + tok[c].size(), vals[c]);
        if (ec != std::errc() || p != tok[c].data() + tok[c].size()) {
          return fail_line(line_no, "bad number \"" + std::string(tok[c]) + "\"");
        }
      }
      auto col = [&](int f) {
        size_t c = 0;
        for (int k = 0; k < f; ++k) c += fields[k].count;
        return c;
      };
      uint32_t rgb = 0;
      if (has_rgb) {
        float fv = static_cast<float>(vals[col(irgb)]);
        if (fields[irgb].type == 'F') {
          std::memcpy(&rgb, &fv, 4);
        } else {
          // An integer-typed packed colour; anything outside uint32 (a corrupt file) reads as black.
          const double v = vals[col(irgb)];
          rgb = std::isfinite(v) && v >= 0 && v <= 4294967295.0 ? static_cast<uint32_t>(v) : 0;
        }
      }
      add_point(vals[col(ix)], vals[col(iy)], vals[col(iz)], rgb, has_normals ? vals[col(inx)] : 0,
                has_normals ? vals[col(iny)] : 0, has_normals ? vals[col(inz)] : 0);
      if (options.progress && (i & 0xFFFF) == 0) options.progress(static_cast<double>(i) / static_cast<double>(points));
    }
  } else if (data_kind == "binary") {
    if (record == 0 || points > left / record) {
      return Error(name + ": byte offset " + std::to_string(body) + ": " + std::to_string(points) + " points of " +
                   std::to_string(record) + " bytes need " + std::to_string(points * record) + " bytes but only " +
                   std::to_string(left) + " follow");
    }
    reserve_big(m.positions, points * 3);
    if (has_rgb) reserve_big(m.colors, points * 4);
    const auto* base = reinterpret_cast<const uint8_t*>(data.data() + body);
    for (uint64_t i = 0; i < points; ++i) {
      const uint8_t* r = base + i * record;
      add_point(read_value(r + fields[ix].offset, fields[ix]), read_value(r + fields[iy].offset, fields[iy]),
                read_value(r + fields[iz].offset, fields[iz]), has_rgb ? rgb_bits(r + fields[irgb].offset) : 0,
                has_normals ? read_value(r + fields[inx].offset, fields[inx]) : 0,
                has_normals ? read_value(r + fields[iny].offset, fields[iny]) : 0,
                has_normals ? read_value(r + fields[inz].offset, fields[inz]) : 0);
    }
  } else {
    if (left < 8)
      return Error(name + ": byte offset " + std::to_string(body) + ": missing compressed/uncompressed sizes");
    uint32_t csize = 0, usize = 0;
    std::memcpy(&csize, data.data() + body, 4);
    std::memcpy(&usize, data.data() + body + 4, 4);
    if (csize > left - 8) {
      return Error(name + ": byte offset " + std::to_string(body) + ": compressed size " + std::to_string(csize) +
                   " exceeds the " + std::to_string(left - 8) + " bytes that follow");
    }
    if (usize != points * record) {
      return Error(name + ": byte offset " + std::to_string(body + 4) + ": uncompressed size " + std::to_string(usize) +
                   " disagrees with " + std::to_string(points) + " points x " + std::to_string(record) + " bytes");
    }
    // LZF expands at most ~ 265/2 x; a larger claim cannot be real, so refuse before allocating.
    if (static_cast<uint64_t>(usize) > static_cast<uint64_t>(csize) * 133 + 64) {
      return Error(name + ": byte offset " + std::to_string(body + 4) + ": uncompressed size " + std::to_string(usize) +
                   " is impossible for " + std::to_string(csize) + " compressed bytes");
    }
    std::vector<uint8_t> raw;
    resize_big(raw, usize);  // huge pages: the decompressed body is touched once, front to back
    size_t written = 0;
    if (!lzf_decompress(reinterpret_cast<const uint8_t*>(data.data() + body + 8), csize, raw.data(), raw.size(),
                        written) ||
        written != usize) {
      return Error(name + ": byte offset " + std::to_string(body + 8) + ": corrupt LZF data");
    }
    // binary_compressed stores each field for all points contiguously.
    std::vector<size_t> field_base(fields.size());
    size_t acc = 0;
    for (size_t i = 0; i < fields.size(); ++i) {
      field_base[i] = acc;
      acc += fields[i].size * fields[i].count * points;
    }
    auto at = [&](int f, uint64_t i) { return raw.data() + field_base[f] + i * fields[f].size * fields[f].count; };
    reserve_big(m.positions, points * 3);
    if (has_rgb) reserve_big(m.colors, points * 4);
    for (uint64_t i = 0; i < points; ++i) {
      add_point(read_value(at(ix, i), fields[ix]), read_value(at(iy, i), fields[iy]), read_value(at(iz, i), fields[iz]),
                has_rgb ? rgb_bits(at(irgb, i)) : 0, has_normals ? read_value(at(inx, i), fields[inx]) : 0,
                has_normals ? read_value(at(iny, i), fields[iny]) : 0,
                has_normals ? read_value(at(inz, i), fields[inz]) : 0);
    }
  }
  if (height > 1) m.metadata.push_back("organised " + std::to_string(width) + "x" + std::to_string(height));
  m.recompute_bounds();
  if (options.progress) options.progress(1.0);
  return m;
}

}  // namespace fog::scenes
