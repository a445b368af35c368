// Minimal reader of the FLASER lines of CARMEN logs (range scans of a front laser), used by the
// emulator to replay recorded ranges as scan content. Private to the LMS200 code on purpose: the
// reconstruction module has its own reader and must not depend on touch.
#pragma once

#include <filesystem>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::touch::detail {

struct CarmenScan {
  std::vector<float> range_m;  // readings from the scanner's right (0 deg) counter-clockwise over 180 deg
};

// Reads every FLASER line of a .log or .log.gz; other lines are ignored. An unreadable FLASER line
// is an error naming the file and line number. Empty logs (no FLASER lines) are an error too.
Result<std::vector<CarmenScan>> read_carmen_flaser(const std::filesystem::path& path);
// Parses the text of a log (for tests and fuzzing); `name` appears in errors.
Result<std::vector<CarmenScan>> parse_carmen_flaser(const std::string& text, const std::string& name);
// The range of a CARMEN scan at `angle_deg` (0..180), nearest reading; +inf when out of the scan.
float carmen_range_at(const CarmenScan& scan, double angle_deg);

}  // namespace fog::touch::detail
