// Reader for CARMEN robot logs (the Radish "-corrected" logs of ../shared/data/lms): FLASER lines
// (front laser scans with pose, odometry and time stamp); every other message type is skipped.
// One reader for the whole project: the localization's L1 input (reconstruction) and the LMS200
// emulator's replayed scan content (touch).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog {

struct CarmenScan {
  double stamp_s = 0;          // the message's timestamp field
  std::vector<float> range_m;  // reading i at start_angle_rad + i * angle_step_rad
  double start_angle_rad = 0;  // -90 deg
  double angle_step_rad = 0;   // 180 deg / n (n even) or 180 deg / (n - 1) (n odd)
  Pose2 pose;                  // the laser pose the file carries ("corrected" logs: SLAM result)
  Pose2 odometry;              // raw odometry (the localization ignores it)
};

// Reads a log (gzip or plain). A malformed FLASER line is skipped and described in `skipped`
// (when given) as "intel.log:17: FLASER: ..." (file and line); every other line is still read.
// Fails when the file cannot be read or holds no valid FLASER line (the message then also names
// the first malformed line, if any).
Result<std::vector<CarmenScan>> read_carmen_log(const std::filesystem::path& path,
                                                std::vector<std::string>* skipped = nullptr);
// The same over text in memory; `name` prefixes the messages (fuzzer entry point).
Result<std::vector<CarmenScan>> parse_carmen_log(std::string_view text, const std::string& name,
                                                 std::vector<std::string>* skipped = nullptr);

// The range of `scan` in the direction `angle_rad` of its own frame (0 = straight ahead, as
// start_angle_rad), nearest reading; +infinity outside the scan.
float carmen_range_at(const CarmenScan& scan, double angle_rad);

}  // namespace fog
