// CARMEN FLASER reader (see carmen.hpp).
#include "lms200/carmen.hpp"

#include <charconv>
#include <cmath>
#include <limits>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"

namespace fog::touch::detail {
namespace {

// More readings than any planar laser of the era produced: a corrupt count.
constexpr size_t kMaxReadings = 2000;

bool to_double(std::string_view s, double& out) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size() && std::isfinite(out);
}

}  // namespace

Result<std::vector<CarmenScan>> parse_carmen_flaser(const std::string& text, const std::string& name) {
  std::vector<CarmenScan> scans;
  size_t line_no = 0;
  size_t begin = 0;
  while (begin < text.size()) {
    size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + begin, end - begin);
    begin = end + 1;
    ++line_no;
    if (!starts_with(line, "FLASER ")) continue;
    const auto words = split_whitespace(line);
    const std::string where = name + ":" + std::to_string(line_no);
    double count_d = 0;
    if (words.size() < 2 || !to_double(words[1], count_d) || count_d < 1 || count_d > kMaxReadings ||
        count_d != std::floor(count_d)) {
      return Error(where + ": FLASER: bad reading count");
    }
    const size_t count = static_cast<size_t>(count_d);
    if (words.size() < 2 + count) {
      return Error(where + ": FLASER: " + std::to_string(count) + " readings announced, " +
                   std::to_string(words.size() - 2) + " present");
    }
    CarmenScan scan;
    scan.range_m.resize(count);
    for (size_t i = 0; i < count; ++i) {
      double r = 0;
      if (!to_double(words[2 + i], r) || r < 0) {
        return Error(where + ": FLASER: reading " + std::to_string(i) + " is not a range in metres: \"" +
                     std::string(words[2 + i]) + "\"");
      }
      scan.range_m[i] = static_cast<float>(r);
    }
    scans.push_back(std::move(scan));
  }
  if (scans.empty()) return Error(name + ": no FLASER lines");
  return scans;
}

Result<std::vector<CarmenScan>> read_carmen_flaser(const std::filesystem::path& path) {
  auto text = read_file_maybe_gzip(path);
  if (!text) return text.error();
  return parse_carmen_flaser(*text, path.string());
}

float carmen_range_at(const CarmenScan& scan, double angle_deg) {
  const size_t n = scan.range_m.size();
  if (n == 0) return std::numeric_limits<float>::infinity();
  // 180 / 360 readings: 1 / 0.5 deg steps from 0; 181 / 361: the same with the 180 deg end included.
  const double step = (n % 2 == 0) ? 180.0 / static_cast<double>(n) : 180.0 / static_cast<double>(n - 1);
  const double index = std::round(angle_deg / step);
  if (index < 0 || index >= static_cast<double>(n)) return std::numeric_limits<float>::infinity();
  return scan.range_m[static_cast<size_t>(index)];
}

}  // namespace fog::touch::detail
