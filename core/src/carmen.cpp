#include "fog/core/carmen.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "fog/core/file.hpp"
#include "fog/core/strings.hpp"
#include "fog/core/units.hpp"

namespace fog {
namespace {

constexpr int kMaxReadings = 10000;  // far above any LMS; guards the reserve() below
constexpr double kFieldOfViewDeg = 180.0;

bool to_double(std::string_view s, double& out) {
  auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(out);
}

// One FLASER line (already split) into a scan; the error says what is wrong with it.
Result<CarmenScan> parse_flaser(const std::vector<std::string_view>& f) {
  auto fail = [](const std::string& what) { return Error(what); };
  double count_d = 0;
  if (f.size() < 2 || !to_double(f[1], count_d) || count_d < 1 || count_d > kMaxReadings ||
      count_d != std::floor(count_d)) {
    return fail("expected the number of readings after FLASER");
  }
  const size_t n = static_cast<size_t>(count_d);
  // n ranges, pose (3), odometry (3), timestamp; host and logger timestamp may follow.
  if (f.size() < 2 + n + 7) {
    return fail("expected " + std::to_string(n) + " ranges, a pose, odometry and a timestamp, got " +
                std::to_string(f.size() - 1) + " fields");
  }
  CarmenScan scan;
  scan.range_m.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    double r = 0;
    if (!to_double(f[2 + i], r) || r < 0) return fail("range " + std::to_string(i + 1) + " is not a number >= 0");
    scan.range_m.push_back(static_cast<float>(r));
  }
  double v[7];
  for (size_t k = 0; k < 7; ++k) {
    if (!to_double(f[2 + n + k], v[k])) {
      static const char* kNames[7] = {"x", "y", "theta", "odom_x", "odom_y", "odom_theta", "timestamp"};
      return fail(std::string("field ") + kNames[k] + " is not a number");
    }
  }
  scan.pose = {v[0], v[1], v[2]};
  scan.odometry = {v[3], v[4], v[5]};
  scan.stamp_s = v[6];
  scan.start_angle_rad = deg_to_rad(-kFieldOfViewDeg / 2);
  scan.angle_step_rad = deg_to_rad(kFieldOfViewDeg / static_cast<double>(n % 2 == 1 && n > 1 ? n - 1 : n));
  return scan;
}

}  // namespace

Result<std::vector<CarmenScan>> parse_carmen_log(std::string_view text, const std::string& name,
                                                 std::vector<std::string>* skipped) {
  std::vector<CarmenScan> out;
  std::string first_problem;
  size_t start = 0;
  int line_no = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    ++line_no;
    std::string_view line = text.substr(start, end - start);
    start = end + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line != "FLASER" && !starts_with(line, "FLASER ") && !starts_with(line, "FLASER\t")) continue;
    Result<CarmenScan> scan = parse_flaser(split_whitespace(line));
    if (!scan) {
      std::string message = name + ":" + std::to_string(line_no) + ": FLASER: " + scan.error().message;
      if (first_problem.empty()) first_problem = message;
      if (skipped) skipped->push_back(std::move(message));
      continue;
    }
    out.push_back(std::move(*scan));
  }
  if (out.empty()) {
    if (!first_problem.empty()) return Error(first_problem + " (and no valid FLASER line)");
    return Error(name + ": no FLASER lines (not a CARMEN laser log?)");
  }
  return out;
}

Result<std::vector<CarmenScan>> read_carmen_log(const std::filesystem::path& path, std::vector<std::string>* skipped) {
  auto text = read_file_maybe_gzip(path);
  if (!text) return text.error();
  return parse_carmen_log(*text, path.string(), skipped);
}

float carmen_range_at(const CarmenScan& scan, double angle_rad) {
  if (scan.range_m.empty() || !(scan.angle_step_rad > 0)) return std::numeric_limits<float>::infinity();
  const double index = std::round((angle_rad - scan.start_angle_rad) / scan.angle_step_rad);
  if (index < 0 || index >= static_cast<double>(scan.range_m.size())) return std::numeric_limits<float>::infinity();
  return scan.range_m[static_cast<size_t>(index)];
}

}  // namespace fog
