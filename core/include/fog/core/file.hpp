// File helpers: bounded whole-file reads with clear errors, a read-only mapped view for big models,
// atomic writes (write + rename) so a crash never leaves a half-written calibration or recording,
// and gzip reading for recorded logs.
//
// Every input file goes through one gate (read_file, MappedFile::open): the path is followed through
// links and must end at a regular file ("is a directory", "is a FIFO", "is a character device" are
// refused before any byte is read), it is opened with O_NONBLOCK so a FIFO swapped in after the check
// cannot block, and its size is capped; every error names the file (and the limit).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "fog/core/result.hpp"

namespace fog {

// Size caps per kind of input, in bytes. A caller passes its own to read more.
inline constexpr uint64_t kMaxConfigFileBytes = uint64_t{64} << 20;  // JSON installations, scenes, calibrations
inline constexpr uint64_t kMaxModelFileBytes = uint64_t{16} << 30;   // models, textures, recordings, LOD caches
// The cap read_file(path) applies: kMaxModelFileBytes, lowered to the machine's physical memory
// when that is smaller (a file that cannot fit is refused at once instead of swapping).
uint64_t default_max_file_bytes();

// Reads a whole regular file with one read() loop into the returned string. Errors: cannot open
// (errno text), not a regular file, over `max_bytes` ("<file>: is N bytes, over the limit of M
// bytes"), read error. Thread-safe.
Result<std::string> read_file(const std::filesystem::path& path);
Result<std::string> read_file(const std::filesystem::path& path, uint64_t max_bytes);

// A read-only view of a whole regular file, mapped (MAP_POPULATE: the pages are in place before
// parsing starts, no copy into a heap buffer). Same checks and errors as read_file. Move-only;
// unmaps on destruction. The file should be replaced by rename (write_file_atomic) and not
// rewritten in place while a view is alive: a mapped file truncated underneath raises SIGBUS.
class MappedFile {
 public:
  static Result<MappedFile> open(const std::filesystem::path& path, uint64_t max_bytes = default_max_file_bytes());
  MappedFile() = default;
  MappedFile(MappedFile&& o) noexcept;
  MappedFile& operator=(MappedFile&& o) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  std::string_view view() const { return {data_, size_}; }
  size_t size() const { return size_; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  void* map_ = nullptr;  // nullptr for an empty file
};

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
