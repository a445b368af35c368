// File helpers: whole-file reads with clear errors, atomic writes (write + rename) so a crash never
// leaves a half-written calibration or recording, and gzip reading for recorded logs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog {

Result<std::string> read_file(const std::filesystem::path& path);
// Reads a file, gunzipping it when it starts with the gzip magic.
Result<std::string> read_file_maybe_gzip(const std::filesystem::path& path);
// Writes to "<path>.tmp" then renames over `path`.
Status write_file_atomic(const std::filesystem::path& path, std::string_view contents);

}  // namespace fog
