// Recordings of raw scans: a versioned binary file (docs/touch.md) written while the daemon runs
// and replayed through the whole pipeline later. Scans keep their original stamps, so a replay
// gives the same events bit for bit. Each record carries a CRC-32; a file cut short by a crash
// reads up to its last complete record.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/touch/scan.hpp"

namespace fog::touch {

inline constexpr uint32_t kScanRecordingVersion = 1;

struct ScanRecording {
  uint32_t version = kScanRecordingVersion;
  std::string source;  // ScanSource::describe() of what was recorded
  std::vector<Scan> scans;
  std::string warning;  // e.g. "truncated after 1234 scans at byte 56789"; empty if clean
};

// Appends scans to a file. Not thread-safe (one thread writes). Each scan is flushed to the OS as
// it is written, so a crash loses at most the record being written.
class ScanRecorder {
 public:
  static Result<std::unique_ptr<ScanRecorder>> create(const std::filesystem::path& path,
                                                      const std::string& source_description);
  ~ScanRecorder();
  ScanRecorder(const ScanRecorder&) = delete;
  ScanRecorder& operator=(const ScanRecorder&) = delete;
  Status write(const Scan& scan);  // the error names the file
  uint64_t written() const { return written_; }

 private:
  ScanRecorder(std::FILE* file, std::filesystem::path path) : file_(file), path_(std::move(path)) {}
  std::FILE* file_;
  std::filesystem::path path_;
  uint64_t written_ = 0;
};

// Reads a whole recording; errors name the file and the byte offset (bad magic, unsupported
// version, CRC mismatch, impossible sizes). A truncated last record is not an error: see warning.
Result<ScanRecording> read_scan_recording(const std::filesystem::path& path);
Result<ScanRecording> parse_scan_recording(const std::string& bytes, const std::string& file_name);
// The file's bytes for `scans` (what ScanRecorder writes).
std::string format_scan_recording(const std::vector<Scan>& scans, const std::string& source_description);

struct ReplayOptions {
  bool realtime = true;  // pace scans by their stamp differences; false = as fast as possible
  bool loop = false;     // start again at the end (realtime only makes sense then)
};

// A ScanSource that plays a recording on its own thread with the recorded stamps (and sequences).
std::unique_ptr<ScanSource> make_replay_source(ScanRecording recording, ReplayOptions options = {});

}  // namespace fog::touch
