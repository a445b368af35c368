// gzip reading for recorded logs, bounded: a bomb stops at the output limit, not at the end of memory.
#include <zlib.h>

#include <algorithm>
#include <climits>
#include <cstdlib>
#include <string>

#include "fog/core/file.hpp"

namespace fog {
namespace {

constexpr size_t kChunkBytes = size_t(1) << 16;

std::string mib_text(size_t bytes) {
  if (bytes % (size_t(1) << 20) == 0) return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

bool has_gzip_magic(std::string_view d) {
  return d.size() >= 2 && static_cast<unsigned char>(d[0]) == 0x1f && static_cast<unsigned char>(d[1]) == 0x8b;
}

}  // namespace

size_t gzip_max_output_bytes() {
  const char* env = std::getenv("FOG_GZIP_MAX_MB");
  if (!env || !*env) return kGzipMaxOutputBytes;
  char* end = nullptr;
  unsigned long long mb = std::strtoull(env, &end, 10);
  // Invalid or absurd values fall back to the default rather than to "no limit".
  if (*end != '\0' || mb == 0 || mb > (SIZE_MAX >> 20)) return kGzipMaxOutputBytes;
  return static_cast<size_t>(mb) << 20;
}

Result<std::string> gunzip(std::string_view data, const std::string& name, size_t max_output_bytes) {
  const size_t limit = max_output_bytes ? max_output_bytes : gzip_max_output_bytes();
  z_stream zs{};
  if (inflateInit2(&zs, 15 + 32) != Z_OK) return Error(name + ": zlib init failed");
  size_t fed = 0;  // bytes of `data` handed to zlib so far
  std::string out;
  char buf[kChunkBytes];
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    if (zs.avail_in == 0 && fed < data.size()) {
      // avail_in is 32 bits: hand over at most UINT_MAX bytes at a time.
      const size_t n = std::min<size_t>(data.size() - fed, UINT_MAX);
      zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + fed));
      zs.avail_in = static_cast<uInt>(n);
      fed += n;
    }
    zs.next_out = reinterpret_cast<Bytef*>(buf);
    zs.avail_out = sizeof(buf);
    rc = inflate(&zs, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) {
      size_t at = fed - zs.avail_in;
      inflateEnd(&zs);
      return Error(name + ": corrupt gzip data at compressed byte " + std::to_string(at));
    }
    const size_t produced = sizeof(buf) - zs.avail_out;
    if (produced > limit - out.size()) {
      size_t at = fed - zs.avail_in;
      inflateEnd(&zs);
      return Error(name + ": gzip data expands beyond the limit of " + mib_text(limit) +
                   " (stopped at compressed byte " + std::to_string(at) + " of " + std::to_string(data.size()) +
                   "); set FOG_GZIP_MAX_MB to read a larger log");
    }
    // Grow by doubling but never past the limit, so a file near the limit does not cost twice it.
    if (out.size() + produced > out.capacity()) {
      out.reserve(std::min(limit, std::max(out.capacity() * 2, out.size() + produced)));
    }
    out.append(buf, produced);
    if (rc == Z_OK && zs.avail_in == 0 && fed == data.size() && zs.avail_out != 0) {
      inflateEnd(&zs);
      return Error(name + ": truncated gzip data after " + std::to_string(out.size()) + " bytes");
    }
  }
  inflateEnd(&zs);
  return out;
}

Result<std::string> read_file_maybe_gzip(const std::filesystem::path& path, size_t max_output_bytes) {
  auto raw = read_file(path);
  if (!raw) return raw.error();
  if (!has_gzip_magic(*raw)) return raw;
  return gunzip(*raw, path.string(), max_output_bytes);
}

}  // namespace fog
