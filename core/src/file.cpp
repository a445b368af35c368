#include "fog/core/file.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

namespace fog {

namespace {

std::string describe_type(mode_t mode) {
  if (S_ISDIR(mode)) return "is a directory";
  if (S_ISFIFO(mode)) return "is a FIFO (named pipe), not a regular file";
  if (S_ISCHR(mode)) return "is a character device, not a regular file";
  if (S_ISBLK(mode)) return "is a block device, not a regular file";
  if (S_ISSOCK(mode)) return "is a socket, not a regular file";
  return "is not a regular file";
}

std::string errno_text(int e) { return std::strerror(e); }

// Opens `path` for reading after checking it is a regular file no bigger than `max_bytes`; the
// check is repeated on the open descriptor (the path may have been swapped in between).
Result<int> open_bounded(const std::filesystem::path& path, uint64_t max_bytes, uint64_t& size) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    return Error(path.string() + ": cannot open (" + errno_text(errno) + ")");
  }
  if (!S_ISREG(st.st_mode)) return Error(path.string() + ": " + describe_type(st.st_mode));
  int fd = -1;
  do {
    fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) return Error(path.string() + ": cannot open (" + errno_text(errno) + ")");
  if (::fstat(fd, &st) != 0) {
    const int e = errno;
    ::close(fd);
    return Error(path.string() + ": cannot stat (" + errno_text(e) + ")");
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error(path.string() + ": " + describe_type(st.st_mode));
  }
  size = static_cast<uint64_t>(st.st_size);
  if (size > max_bytes) {
    ::close(fd);
    return Error(path.string() + ": is " + std::to_string(size) + " bytes, over the limit of " +
                 std::to_string(max_bytes) + " bytes for this kind of file");
  }
  return fd;
}

}  // namespace

uint64_t default_max_file_bytes() {
  static const uint64_t cap = [] {
    const long pages = ::sysconf(_SC_PHYS_PAGES);
    const long page = ::sysconf(_SC_PAGESIZE);
    if (pages <= 0 || page <= 0) return kMaxModelFileBytes;
    return std::min<uint64_t>(kMaxModelFileBytes, static_cast<uint64_t>(pages) * static_cast<uint64_t>(page));
  }();
  return cap;
}

Result<std::string> read_file(const std::filesystem::path& path) { return read_file(path, default_max_file_bytes()); }

Result<std::string> read_file(const std::filesystem::path& path, uint64_t max_bytes) {
  uint64_t size = 0;
  auto fd = open_bounded(path, max_bytes, size);
  if (!fd) return fd.error();
  std::string out;
  out.resize(static_cast<size_t>(size));
  size_t have = 0;
  char extra[4096];
  while (true) {
    // Fill what fstat promised straight into the result; past it (a file that grew meanwhile, or a
    // /proc-style file reporting size 0) read small chunks up to the cap.
    const bool in_place = have < out.size();
    ssize_t n = in_place ? ::read(*fd, out.data() + have, out.size() - have) : ::read(*fd, extra, sizeof(extra));
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      ::close(*fd);
      return Error(path.string() + ": read error after " + std::to_string(have) + " bytes (" + errno_text(e) + ")");
    }
    if (n == 0) break;
    if (!in_place) {
      if (have + static_cast<uint64_t>(n) > max_bytes) {
        ::close(*fd);
        return Error(path.string() + ": grew past the limit of " + std::to_string(max_bytes) +
                     " bytes for this kind of file while being read");
      }
      out.append(extra, static_cast<size_t>(n));
    }
    have += static_cast<size_t>(n);
  }
  ::close(*fd);
  out.resize(have);
  return out;
}

Result<MappedFile> MappedFile::open(const std::filesystem::path& path, uint64_t max_bytes) {
  uint64_t size = 0;
  auto fd = open_bounded(path, max_bytes, size);
  if (!fd) return fd.error();
  MappedFile f;
  if (size == 0) {
    ::close(*fd);
    return f;
  }
  void* p = ::mmap(nullptr, static_cast<size_t>(size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, *fd, 0);
  const int e = errno;
  ::close(*fd);
  if (p == MAP_FAILED)
    return Error(path.string() + ": cannot map " + std::to_string(size) + " bytes (" + errno_text(e) + ")");
  ::madvise(p, static_cast<size_t>(size), MADV_SEQUENTIAL);
  f.map_ = p;
  f.data_ = static_cast<const char*>(p);
  f.size_ = static_cast<size_t>(size);
  return f;
}

MappedFile::MappedFile(MappedFile&& o) noexcept : data_(o.data_), size_(o.size_), map_(o.map_) {
  o.data_ = nullptr;
  o.size_ = 0;
  o.map_ = nullptr;
}

MappedFile& MappedFile::operator=(MappedFile&& o) noexcept {
  if (this != &o) {
    if (map_) ::munmap(map_, size_);
    data_ = o.data_;
    size_ = o.size_;
    map_ = o.map_;
    o.data_ = nullptr;
    o.size_ = 0;
    o.map_ = nullptr;
  }
  return *this;
}

MappedFile::~MappedFile() {
  if (map_) ::munmap(map_, size_);
}

Status write_file_atomic(const std::filesystem::path& path, std::string_view contents) {
  auto tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return Error(tmp.string() + ": cannot write (" + std::strerror(errno) + ")");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.flush();
    if (!out) return Error(tmp.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) return Error(path.string() + ": cannot replace (" + ec.message() + ")");
  return Status::Ok();
}

}  // namespace fog
