// Logging: spdlog to stderr and, for the live runtime, a rotating file. Modules log through
// fog::log() so one configuration applies everywhere.
#pragma once

#include <filesystem>
#include <string>

#include <spdlog/spdlog.h>

namespace fog {

struct LogOptions {
  std::string level = "info";         // trace, debug, info, warn, error, off
  std::filesystem::path file;         // empty = stderr only
  size_t max_file_bytes = 10u << 20;  // per rotated file
  size_t max_files = 5;               // rotated files kept
};

// Sets up the process-wide logger; safe to call again (replaces the sinks).
void init_logging(const LogOptions& options);
// The process-wide logger (stderr, level info, until init_logging is called).
spdlog::logger& log();

}  // namespace fog
