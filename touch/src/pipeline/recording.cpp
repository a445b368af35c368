#include "fog/touch/recording.hpp"

#include <zlib.h>

#include <atomic>
#include <condition_variable>
#include <cstring>
#include <mutex>
#include <thread>

namespace fog::touch {
namespace {

constexpr char kFileMagic[8] = {'F', 'O', 'G', 'S', 'C', 'A', 'N', 'S'};
constexpr uint32_t kRecordMagic = 0x4e414353;  // "SCAN" little-endian
// Guards against absurd sizes in a damaged file before allocating.
constexpr uint32_t kMaxBeams = 1u << 16;
constexpr uint32_t kMaxHeaderBytes = 1u << 20;
constexpr size_t kRecordFixedBytes = 8 + 8 + 8 + 8 + 4;  // stamp, sequence, start, step, count

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

template <class T>
T get(const std::string& in, size_t at) {
  T v;
  std::memcpy(&v, in.data() + at, sizeof(T));
  return v;
}

std::string header_bytes(const std::string& source) {
  std::string out(kFileMagic, sizeof(kFileMagic));
  put<uint32_t>(out, kScanRecordingVersion);
  put<uint32_t>(out, static_cast<uint32_t>(source.size()));
  out += source;
  return out;
}

std::string record_bytes(const Scan& s) {
  std::string payload;
  payload.reserve(kRecordFixedBytes + s.size() * 5);
  put<int64_t>(payload, std::chrono::duration_cast<std::chrono::nanoseconds>(s.stamp.time_since_epoch()).count());
  put<uint64_t>(payload, s.sequence);
  put<double>(payload, s.start_angle_rad);
  put<double>(payload, s.angle_step_rad);
  put<uint32_t>(payload, static_cast<uint32_t>(s.size()));
  for (float r : s.range_m) put<float>(payload, r);
  for (size_t i = 0; i < s.size(); ++i) put<uint8_t>(payload, i < s.flags.size() ? s.flags[i] : uint8_t{kBeamOk});
  std::string out;
  put<uint32_t>(out, kRecordMagic);
  put<uint32_t>(out, static_cast<uint32_t>(payload.size()));
  out += payload;
  put<uint32_t>(out, static_cast<uint32_t>(
                         crc32(0, reinterpret_cast<const Bytef*>(payload.data()), static_cast<uInt>(payload.size()))));
  return out;
}

}  // namespace

std::string format_scan_recording(const std::vector<Scan>& scans, const std::string& source) {
  std::string out = header_bytes(source);
  for (const auto& s : scans) out += record_bytes(s);
  return out;
}

Result<std::unique_ptr<ScanRecorder>> ScanRecorder::create(const std::filesystem::path& path,
                                                           const std::string& source) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return Error(path.string() + ": cannot create recording: " + std::strerror(errno));
  std::string h = header_bytes(source);
  if (std::fwrite(h.data(), 1, h.size(), f) != h.size() || std::fflush(f) != 0) {
    std::fclose(f);
    return Error(path.string() + ": cannot write recording header: " + std::strerror(errno));
  }
  return std::unique_ptr<ScanRecorder>(new ScanRecorder(f, path));
}

ScanRecorder::~ScanRecorder() {
  if (file_) std::fclose(file_);
}

Status ScanRecorder::write(const Scan& scan) {
  std::string r = record_bytes(scan);
  if (std::fwrite(r.data(), 1, r.size(), file_) != r.size() || std::fflush(file_) != 0) {
    return Error(path_.string() + ": writing scan " + std::to_string(written_) + ": " + std::strerror(errno));
  }
  ++written_;
  return {};
}

Result<ScanRecording> parse_scan_recording(const std::string& in, const std::string& file) {
  ScanRecording rec;
  auto fail = [&](size_t at, const std::string& what) {
    return Error(file + ": byte " + std::to_string(at) + ": " + what);
  };
  if (in.size() < 16 || std::memcmp(in.data(), kFileMagic, sizeof(kFileMagic)) != 0) {
    return fail(0, "not a fogscreen scan recording (magic \"FOGSCANS\" missing)");
  }
  rec.version = get<uint32_t>(in, 8);
  if (rec.version != kScanRecordingVersion) {
    return fail(8, "unsupported recording version " + std::to_string(rec.version) + " (this build reads " +
                       std::to_string(kScanRecordingVersion) + ")");
  }
  uint32_t hlen = get<uint32_t>(in, 12);
  if (hlen > kMaxHeaderBytes || 16 + static_cast<size_t>(hlen) > in.size()) {
    return fail(12, "header length " + std::to_string(hlen) + " exceeds the file");
  }
  rec.source = in.substr(16, hlen);
  size_t at = 16 + hlen;
  while (at < in.size()) {
    if (in.size() - at < 8) {
      rec.warning = "truncated after " + std::to_string(rec.scans.size()) + " scans at byte " + std::to_string(at);
      break;
    }
    if (get<uint32_t>(in, at) != kRecordMagic) return fail(at, "record marker \"SCAN\" missing");
    uint32_t len = get<uint32_t>(in, at + 4);
    if (len < kRecordFixedBytes || len > kRecordFixedBytes + 5 * kMaxBeams) {
      return fail(at + 4, "impossible record length " + std::to_string(len));
    }
    if (in.size() - at - 8 < static_cast<size_t>(len) + 4) {
      rec.warning = "truncated after " + std::to_string(rec.scans.size()) + " scans at byte " + std::to_string(at);
      break;
    }
    const size_t p = at + 8;
    uint32_t crc = get<uint32_t>(in, p + len);
    uint32_t actual = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(in.data() + p), len));
    if (crc != actual) return fail(at, "CRC mismatch in scan record " + std::to_string(rec.scans.size()));
    Scan s;
    s.stamp = Time(std::chrono::duration_cast<Duration>(std::chrono::nanoseconds(get<int64_t>(in, p))));
    s.sequence = get<uint64_t>(in, p + 8);
    s.start_angle_rad = get<double>(in, p + 16);
    s.angle_step_rad = get<double>(in, p + 24);
    uint32_t n = get<uint32_t>(in, p + 32);
    if (kRecordFixedBytes + 5ull * n != len) {
      return fail(p + 32, "beam count " + std::to_string(n) + " does not match the record length");
    }
    s.range_m.resize(n);
    s.flags.resize(n);
    if (n) {
      std::memcpy(s.range_m.data(), in.data() + p + kRecordFixedBytes, 4ull * n);
      std::memcpy(s.flags.data(), in.data() + p + kRecordFixedBytes + 4ull * n, n);
    }
    rec.scans.push_back(std::move(s));
    at = p + len + 4;
  }
  return rec;
}

Result<ScanRecording> read_scan_recording(const std::filesystem::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return Error(path.string() + ": cannot open recording: " + std::strerror(errno));
  std::string bytes;
  char buf[1 << 16];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof(buf), f)) > 0) bytes.append(buf, n);
  std::fclose(f);
  return parse_scan_recording(bytes, path.string());
}

namespace {

class ReplaySource : public ScanSource {
 public:
  ReplaySource(ScanRecording rec, ReplayOptions o) : rec_(std::move(rec)), o_(o) {}
  ~ReplaySource() override { stop(); }
  Status start(Callback cb) override {
    stop();
    stop_ = false;
    thread_ = std::thread([this, cb = std::move(cb)] { run(cb); });
    return {};
  }
  void stop() override {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  ScanStats stats() const override {
    std::lock_guard lock(mutex_);
    return stats_;
  }
  std::string describe() const override { return "replay of " + rec_.source; }

 private:
  void run(const Callback& cb) {
    {
      std::lock_guard lock(mutex_);
      stats_.connected = true;
      stats_.state = "replaying";
    }
    do {
      Time wall_start = now();
      for (size_t i = 0; i < rec_.scans.size(); ++i) {
        const Scan& s = rec_.scans[i];
        if (o_.realtime) {
          Time due = wall_start + (s.stamp - rec_.scans.front().stamp);
          std::unique_lock lock(mutex_);
          if (cv_.wait_until(lock, due, [&] { return stop_; })) return;
        } else {
          std::lock_guard lock(mutex_);
          if (stop_) return;
        }
        cb(s);
        std::lock_guard lock(mutex_);
        ++stats_.scans;
      }
    } while (o_.loop && !rec_.scans.empty());
    std::lock_guard lock(mutex_);
    stats_.state = "finished";
  }

  ScanRecording rec_;
  ReplayOptions o_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stop_ = false;
  ScanStats stats_;
  std::thread thread_;
};

}  // namespace

std::unique_ptr<ScanSource> make_replay_source(ScanRecording recording, ReplayOptions options) {
  return std::make_unique<ReplaySource>(std::move(recording), options);
}

}  // namespace fog::touch
