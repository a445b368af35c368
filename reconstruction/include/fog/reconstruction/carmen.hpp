// CARMEN logs are read by core (fog/core/carmen.hpp); these names keep the localization's API.
#pragma once

#include "fog/core/carmen.hpp"

namespace fog::reconstruction {
using fog::CarmenScan;
using fog::parse_carmen_log;
using fog::read_carmen_log;
}  // namespace fog::reconstruction
