// The monitors of the display, for `fogscreen check` (outputs name monitors by name or index).
// No GLFW type leaves the viewer: names only.
#pragma once

#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::viewer {

// The monitors GLFW sees, by name in index order (what WindowOptions::monitor and an output's
// `monitor` name). Fails without a display. Main thread only (GLFW is initialised for the call
// when no window is open, and terminated again).
Result<std::vector<std::string>> list_monitors();

}  // namespace fog::viewer
