// The sub-commands of fogscreen-calibrate, one file each; main.cpp only dispatches.
#pragma once

#include <functional>

#include <CLI/CLI.hpp>

namespace fog::calibrate {

// Each declares its options on a new sub-command of `app` and returns the function that runs it
// (the process exit code) once the arguments are parsed.
using Runner = std::function<int()>;
Runner add_touch_command(CLI::App& app);
Runner add_tracker_command(CLI::App& app);
Runner add_projector_command(CLI::App& app);
Runner add_camera_command(CLI::App& app);

// Exit codes shared by the commands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;   // the procedure ran but did not give a usable calibration
inline constexpr int kExitUsage = 2;    // bad arguments or unreadable input files
inline constexpr int kExitAborted = 3;  // the operator aborted

}  // namespace fog::calibrate
