// File helpers: whole-file reads with clear errors, atomic writes (write + rename) so a crash never
// leaves a half-written calibration or recording, and gzip reading for recorded logs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog {

Result<std::string> read_file(const std::filesystem::path& path);
// Most bytes read_file_maybe_gzip() inflates a file to: 256 MiB, far above a recorded log (the Radish
// CARMEN logs are 1-2 MB) and far below what a gzip bomb asks for (1000:1, so a 9 MB file could
// expand to 9 GB). The environment variable FOG_GZIP_MAX_MB overrides the default for every
// reader (a positive whole number of MiB); an explicit argument overrides both.
inline constexpr size_t kGzipMaxOutputBytes = size_t(256) << 20;
// The default limit: FOG_GZIP_MAX_MB when set and valid, else kGzipMaxOutputBytes.
size_t gzip_max_output_bytes();

// Reads a file, gunzipping it when it starts with the gzip magic. Inflating past
// `max_output_bytes` (0 = gzip_max_output_bytes()) stops at once with an error naming the file and
// the limit; memory stays under about the limit plus the compressed size. Compressed files of any
// size (over 4 GB too) are fed to zlib in pieces.
Result<std::string> read_file_maybe_gzip(const std::filesystem::path& path, size_t max_output_bytes = 0);
// The same on bytes already in memory; `name` is used in messages.
Result<std::string> gunzip(std::string_view data, const std::string& name, size_t max_output_bytes = 0);
// Writes to "<path>.tmp" then renames over `path`.
Status write_file_atomic(const std::filesystem::path& path, std::string_view contents);

}  // namespace fog
