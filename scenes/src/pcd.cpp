// PCD (Point Cloud Library) reader: ascii, binary and binary_compressed (LZF, fields stored one
// after another), x/y/z with packed rgb/rgba, organised clouds with NaN holes (dropped, counted).
#include <charconv>
#include <cmath>
#include <cstring>
#include <memory>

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

// A back reference (control byte `ctrl` >= 32): its length and distance, reading the bytes after
// the control byte at `ip`. False when the input ends inside the token.
[[gnu::always_inline]] inline bool lzf_back_reference(unsigned ctrl, const uint8_t* in, size_t in_len, size_t& ip,
                                                      size_t& len, size_t& back) {
  len = ctrl >> 5;
  if (len == 7) {
    if (ip >= in_len) return false;
    len += in[ip++];
  }
  if (ip >= in_len) return false;
  back = ((ctrl & 0x1f) << 8) + in[ip++] + 1;
  len += 2;
  return true;
}

// Copies `len` bytes from `back` bytes behind `dst` to `dst` (overlapping: each byte may be one
// just written). With `word_slack` (8 bytes past the run may be written) in whole 8-byte words:
// a reference closer than 8 bytes (a run of one short pattern, e.g. the 4-byte NaN of an
// organised cloud's missing points) first writes one period long enough to hold a word, after
// which the run repeats itself from that distance. Otherwise byte by byte.
[[gnu::always_inline]] inline void lzf_copy_back(uint8_t* dst, size_t back, size_t len, bool word_slack) {
  const uint8_t* src = dst - back;
  if (!word_slack) {
    for (; len > 0; --len) *dst++ = *src++;
    return;
  }
  if (back < 8) {
    const size_t step = (8 + back - 1) / back * back;  // a multiple of the pattern, at least a word
    const size_t head = std::min(len, step);
    for (size_t k = 0; k < head; ++k) dst[k] = src[k];
    if (len == head) return;
    dst += step, len -= step, back = step;
  }
  // A run longer than its distance repeats: copy one distance's worth at a time, each time from
  // twice as far back (still a multiple of the pattern), so no copy waits on the one before it.
  while (len > back && back < 64) {
    std::memcpy(dst, dst - back, back);
    dst += back, len -= back, back *= 2;
  }
  src = dst - back;
  for (size_t k = 0; k < len; k += 8) std::memcpy(dst + k, src + k, 8);
}

// LZF decompression (the liblzf format PCL uses) straight into `out`. Returns false on malformed
// input. Away from the ends of both buffers, copies go in whole 8-byte words that may run past the
// run's end (those bytes are written again by the next run): a literal run (at most 32 bytes) as
// four words, a back reference at least 8 bytes back word by word (each word reads only bytes
// already written). A reference closer than 8 bytes (a run of one short pattern) and anything
// near the ends go byte by byte, as the format's overlap demands.
bool lzf_decompress(const uint8_t* in, size_t in_len, uint8_t* out, size_t out_len, size_t& written) {
  constexpr size_t kSlack = 32;
  size_t ip = 0, op = 0;
  while (ip < in_len) {
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (len > in_len - ip || len > out_len - op) return false;
      if (in_len - ip >= kSlack && out_len - op >= kSlack) {
        std::memcpy(out + op, in + ip, kSlack);
      } else {
        std::memcpy(out + op, in + ip, len);
      }
      ip += len;
      op += len;
      continue;
    }
    size_t len = 0, back = 0;
    if (!lzf_back_reference(ctrl, in, in_len, ip, len, back)) return false;
    if (back > op || len > out_len - op) return false;
    uint8_t* dst = out + op;
    op += len;
    lzf_copy_back(dst, back, len, out_len - op >= 8);
  }
  written = op;
  return true;
}

// The same stream decoded through a small window instead of a buffer of its whole size: each time
// the window fills, sink(first, bytes, n) is handed the decoded bytes [first, first + n) of the
// stream not yet taken and returns how many it took (it may leave the tail of an unfinished value,
// under kLzfKeep bytes, for the next call); the last 8 KiB stay as the history references reach
// into. `written` is the decoded size. False on malformed input.
constexpr size_t kLzfKeep = 4096;
template <class Sink>
bool lzf_stream(const uint8_t* in, size_t in_len, size_t out_len, size_t& written, Sink&& sink) {
  constexpr size_t kHistory = 8192, kWindow = size_t{256} << 10, kToken = 264 + 32;
  std::unique_ptr<uint8_t[]> win(new uint8_t[kWindow]);
  size_t ip = 0, op = 0, wp = 0, taken = 0;  // op: bytes decoded, wp: where op lies in the window
  auto hand_over = [&] { taken += sink(taken, win.get() + wp - (op - taken), op - taken); };
  while (ip < in_len) {
    if (kWindow - wp < kToken) {
      hand_over();
      const size_t keep = std::max(kHistory, op - taken);
      std::memmove(win.get(), win.get() + wp - keep, keep);
      wp = keep;
    }
    uint8_t* dst = win.get() + wp;  // the window has room for a whole token plus word slack
    const unsigned ctrl = in[ip++];
    if (ctrl < 32) {
      const size_t len = ctrl + 1;
      if (len > in_len - ip || len > out_len - op) return false;
      std::memcpy(dst, in + ip, in_len - ip >= 32 ? 32 : len);
      ip += len, op += len, wp += len;
      continue;
    }
    size_t len = 0, back = 0;
    if (!lzf_back_reference(ctrl, in, in_len, ip, len, back)) return false;
    if (back > op || len > out_len - op) return false;  // back <= op <= the history kept
    op += len, wp += len;
    lzf_copy_back(dst, back, len, true);  // the window has word slack after every token
  }
  hand_over();
  written = op;
  return taken == op;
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

// Where one field's values lie in a binary body: the first point's value and the step between
// points (the record size for binary, the field's own size for binary_compressed, which stores
// each field for all points contiguously).
struct Column {
  const uint8_t* p = nullptr;
  size_t stride = 0;
  const Field* f = nullptr;
  bool f32 = false;  // a 4-byte float: read without dispatch
  double at(size_t i) const {
    const uint8_t* q = p + i * stride;
    if (f32) {
      float v;
      std::memcpy(&v, q, 4);
      return v;
    }
    return read_value(q, *f);
  }
};

// Fills the model's arrays from binary columns on all cores, dropping non-finite points: one pass
// counts each chunk's finite points, a second writes every chunk straight to its final place.
void assemble_binary(Model& m, size_t points, const Column& x, const Column& y, const Column& z, const Column* rgb,
                     bool alpha, const Column* normal) {
  const unsigned threads = loader_threads(points);
  std::vector<size_t> kept(threads + 1, 0);
  auto finite = [&](size_t i) { return std::isfinite(x.at(i)) && std::isfinite(y.at(i)) && std::isfinite(z.at(i)); };
  parallel_chunks(points, threads, [&](unsigned c, size_t b, size_t e) {
    size_t k = 0;
    for (size_t i = b; i < e; ++i) k += finite(i);
    kept[c + 1] = k;
  });
  for (unsigned c = 0; c < threads; ++c) kept[c + 1] += kept[c];
  const size_t total = kept[threads];
  resize_big(m.positions, total * 3);
  if (rgb) resize_big(m.colors, total * 4);
  if (normal) resize_big(m.normals, total * 3);
  parallel_chunks(points, threads, [&](unsigned c, size_t b, size_t e) {
    size_t w = kept[c];
    for (size_t i = b; i < e; ++i) {
      if (!finite(i)) continue;
      float* pos = &m.positions[w * 3];
      pos[0] = static_cast<float>(x.at(i)), pos[1] = static_cast<float>(y.at(i)), pos[2] = static_cast<float>(z.at(i));
      if (rgb) {
        uint32_t v;
        std::memcpy(&v, rgb->p + i * rgb->stride, 4);  // the float's bit pattern is the packed colour
        uint8_t* col = &m.colors[w * 4];
        col[0] = static_cast<uint8_t>(v >> 16), col[1] = static_cast<uint8_t>(v >> 8), col[2] = static_cast<uint8_t>(v);
        col[3] = alpha ? static_cast<uint8_t>(v >> 24) : uint8_t{255};
      }
      if (normal) {
        for (int k = 0; k < 3; ++k) m.normals[w * 3 + k] = static_cast<float>(normal[k].at(i));
      }
      ++w;
    }
  });
  m.dropped_non_finite += points - total;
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
  const size_t body = std::min(pos, data.size());
  const size_t left = data.size() - body;
  // Binary bodies: field f of point i lies at base + start(f) + i * step (step 0: the field's own
  // size, as binary_compressed stores it).
  auto assemble = [&](const uint8_t* base, auto start, size_t step) {
    auto column = [&](int f) {
      const Field& fd = fields[f];
      return Column{base + start(f), step ? step : fd.size * fd.count, &fd, fd.type == 'F' && fd.size == 4};
    };
    const Column rgb = has_rgb ? column(irgb) : Column{};
    Column normal[3];
    if (has_normals) normal[0] = column(inx), normal[1] = column(iny), normal[2] = column(inz);
    assemble_binary(m, points, column(ix), column(iy), column(iz), has_rgb ? &rgb : nullptr, alpha,
                    has_normals ? normal : nullptr);
  };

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
    const auto* base = reinterpret_cast<const uint8_t*>(data.data() + body);
    assemble(
        base, [&](int f) { return fields[f].offset; }, record);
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
    // binary_compressed stores each field for all points contiguously.
    std::vector<size_t> field_base(fields.size());
    size_t acc = 0;
    for (size_t i = 0; i < fields.size(); ++i) {
      field_base[i] = acc;
      acc += fields[i].size * fields[i].count * points;
    }
    const auto* lzf = reinterpret_cast<const uint8_t*>(data.data() + body + 8);
    const std::string corrupt = name + ": byte offset " + std::to_string(body + 8) + ": corrupt LZF data";
    bool small_values = true;
    for (int f : {ix, iy, iz, irgb, inx, iny, inz})
      small_values = small_values && (f < 0 || fields[f].size * fields[f].count < kLzfKeep);
    if (small_values) {
      // Decoded straight into the model's arrays (one row per declared point) through a small
      // window, each field's values written to their place as the window fills; the non-finite
      // points are then closed up.
      struct Slot {
        size_t begin, value;  // the field's first byte in the stream, its bytes per point
        const Field* f;
        float* dst;  // x, y, z or normal component of point 0; nullptr: the packed colour
        size_t stride;
      };
      resize_big(m.positions, points * 3);
      if (has_rgb) resize_big(m.colors, points * 4);
      if (has_normals) resize_big(m.normals, points * 3);
      std::vector<Slot> slots;
      auto slot = [&](int f, float* dst, size_t stride) {
        slots.push_back({field_base[f], fields[f].size * fields[f].count, &fields[f], dst, stride});
      };
      for (int k = 0; k < 3; ++k) slot(k == 0 ? ix : k == 1 ? iy : iz, m.positions.data() + k, 3);
      if (has_normals)
        for (int k = 0; k < 3; ++k) slot(k == 0 ? inx : k == 1 ? iny : inz, m.normals.data() + k, 3);
      if (has_rgb) slot(irgb, nullptr, 4);
      auto sink = [&](size_t first, const uint8_t* bytes, size_t n) {
        const size_t end = first + n;
        size_t take = end;
        for (const Slot& sl : slots) {
          const size_t lo = std::max(first, sl.begin), hi = std::min(end, sl.begin + points * sl.value);
          if (lo >= hi) continue;
          // `first` never splits a value of a slot's field (a split one is left for the next call).
          const size_t i0 = (lo - sl.begin) / sl.value, i1 = (hi - sl.begin) / sl.value;
          const uint8_t* q = bytes + (sl.begin + i0 * sl.value - first);
          if (!sl.dst) {
            for (size_t i = i0; i < i1; ++i, q += sl.value) {
              uint32_t v;
              std::memcpy(&v, q, 4);  // the float's bit pattern is the packed colour
              uint8_t* col = &m.colors[i * 4];
              col[0] = static_cast<uint8_t>(v >> 16), col[1] = static_cast<uint8_t>(v >> 8);
              col[2] = static_cast<uint8_t>(v), col[3] = alpha ? static_cast<uint8_t>(v >> 24) : uint8_t{255};
            }
          } else if (sl.f->type == 'F' && sl.f->size == 4) {
            for (size_t i = i0; i < i1; ++i, q += sl.value) std::memcpy(sl.dst + i * sl.stride, q, 4);
          } else {
            for (size_t i = i0; i < i1; ++i, q += sl.value)
              sl.dst[i * sl.stride] = static_cast<float>(read_value(q, *sl.f));
          }
          if (hi == end && hi < sl.begin + points * sl.value) take = sl.begin + i1 * sl.value;
        }
        return take - first;
      };
      size_t written = 0;
      if (!lzf_stream(lzf, csize, usize, written, sink) || written != usize) return Error(corrupt);
      size_t w = 0;
      for (size_t i = 0; i < points; ++i) {
        const float* p = &m.positions[i * 3];
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
        if (w != i) {
          std::memcpy(&m.positions[w * 3], p, 12);
          if (has_rgb) std::memcpy(&m.colors[w * 4], &m.colors[i * 4], 4);
          if (has_normals) std::memcpy(&m.normals[w * 3], &m.normals[i * 3], 12);
        }
        ++w;
      }
      m.positions.resize(w * 3);
      if (has_rgb) m.colors.resize(w * 4);
      if (has_normals) m.normals.resize(w * 3);
      m.dropped_non_finite += points - w;
    } else {
      // A wanted field of kLzfKeep bytes or more a point (a huge COUNT): decompressed whole into
      // one buffer of its real size (no zero fill: every byte is written or the data is refused).
      std::unique_ptr<uint8_t[]> raw(new uint8_t[std::max<size_t>(usize, 1)]);
      advise_huge_pages(raw.get(), usize);
      size_t written = 0;
      if (!lzf_decompress(lzf, csize, raw.get(), usize, written) || written != usize) return Error(corrupt);
      assemble(
          raw.get(), [&](int f) { return field_base[f]; }, 0);
    }
  }
  if (height > 1) m.metadata.push_back("organised " + std::to_string(width) + "x" + std::to_string(height));
  m.recompute_bounds();
  if (options.progress) options.progress(1.0);
  return m;
}

}  // namespace fog::scenes
