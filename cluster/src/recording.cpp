#include "fog/cluster/recording.hpp"

#include <array>
#include <cerrno>
#include <cstring>
#include <vector>

namespace fog::cluster {
namespace {
constexpr std::array<char, 4> kMagic{'F', 'O', 'G', 'R'};
constexpr uint32_t kVersion = 1;
}  // namespace

Result<std::unique_ptr<RecordingSync>> RecordingSync::open(FrameSync& inner, const std::filesystem::path& file) {
  if (!inner.is_device_rank()) return std::unique_ptr<RecordingSync>(new RecordingSync(inner, nullptr, file));
  std::FILE* out = std::fopen(file.c_str(), "wb");
  if (!out) return Error(file.string() + ": cannot write the frame-state recording: " + std::strerror(errno));
  const uint32_t version = kVersion;
  if (std::fwrite(kMagic.data(), 1, 4, out) != 4 || std::fwrite(&version, 4, 1, out) != 1) {
    std::fclose(out);
    return Error(file.string() + ": cannot write the frame-state recording");
  }
  return std::unique_ptr<RecordingSync>(new RecordingSync(inner, out, file));
}

RecordingSync::RecordingSync(FrameSync& inner, std::FILE* out, std::filesystem::path file)
    : inner_(inner), out_(out), file_(std::move(file)) {}

RecordingSync::~RecordingSync() {
  if (out_) std::fclose(out_);
}

Status RecordingSync::append(char tag, const void* data, uint32_t n, bool with_length, uint64_t frame) {
  if (!out_ || failed_) return {};
  const bool ok = std::fwrite(&tag, 1, 1, out_) == 1 && (!with_length || std::fwrite(&n, 4, 1, out_) == 1) &&
                  std::fwrite(data, 1, n, out_) == n && std::fflush(out_) == 0;
  if (ok) return {};
  failed_ = true;
  return Error(file_.string() + ": cannot append frame " + std::to_string(frame) +
               " to the recording: " + std::strerror(errno));
}

Status RecordingSync::broadcast(FrameState& state, std::optional<double> timeout_s) {
  if (Status s = inner_.broadcast(state, timeout_s); !s) return s;
  if (!out_) return {};
  auto bytes = encode_frame_state(state);
  if (!bytes) return bytes.error();
  ++frames_;
  return append('S', bytes->data(), static_cast<uint32_t>(bytes->size()), true, state.frame);
}

Result<uint32_t> RecordingSync::all_loaded(uint32_t generation) {
  auto answer = inner_.all_loaded(generation);
  if (!answer) return answer;
  const uint32_t value = *answer;
  if (Status s = append('L', &value, 4, false, frames_); !s) return s.error();
  return answer;
}

Result<std::unique_ptr<ReplaySync>> ReplaySync::open(const std::filesystem::path& file) {
  std::FILE* in = std::fopen(file.c_str(), "rb");
  if (!in) return Error(file.string() + ": cannot read the frame-state recording: " + std::strerror(errno));
  std::array<char, 4> magic{};
  uint32_t version = 0;
  if (std::fread(magic.data(), 1, 4, in) != 4 || magic != kMagic) {
    std::fclose(in);
    return Error(file.string() + ": offset 0: not a frame-state recording (no \"FOGR\")");
  }
  if (std::fread(&version, 4, 1, in) != 1 || version != kVersion) {
    std::fclose(in);
    return Error(file.string() + ": offset 4: recording version " + std::to_string(version) + " is not " +
                 std::to_string(kVersion));
  }
  return std::unique_ptr<ReplaySync>(new ReplaySync(in, file));
}

ReplaySync::~ReplaySync() {
  if (in_) std::fclose(in_);
}

Result<char> ReplaySync::next_tag() {
  char tag = 0;
  const size_t got = std::fread(&tag, 1, 1, in_);
  if (got == 0 && std::feof(in_)) return char{0};
  if (got != 1) return Error(file_.string() + ": offset " + std::to_string(offset_) + ": cannot read");
  if (tag != 'S' && tag != 'L') {
    return Error(file_.string() + ": offset " + std::to_string(offset_) + ": unknown record '" + std::string(1, tag) +
                 "'");
  }
  offset_ += 1;
  return tag;
}

Result<uint32_t> ReplaySync::all_loaded(uint32_t) {
  const long at = offset_;
  auto tag = next_tag();
  if (!tag) return tag.error();
  uint32_t value = 0;
  if (*tag != 'L' || std::fread(&value, 4, 1, in_) != 1) {
    return Error(file_.string() + ": offset " + std::to_string(at) +
                 ": the recording has no scene-load answer here (a recording of another site or build?)");
  }
  offset_ += 4;
  return value;
}

Status ReplaySync::broadcast(FrameState& state, std::optional<double>) {
  const long at = offset_;
  auto tag = next_tag();
  if (!tag) return tag.error();
  if (*tag == 0) {
    // The end: the frame after the last recorded one ends the run.
    state = last_.value_or(FrameState{});
    state.quit = true;
    return {};
  }
  if (*tag != 'S') {
    return Error(file_.string() + ": offset " + std::to_string(at) +
                 ": a scene-load answer where a frame was expected");
  }
  uint32_t n = 0;
  if (std::fread(&n, 4, 1, in_) != 1) {
    return Error(file_.string() + ": offset " + std::to_string(offset_) + ": truncated frame length");
  }
  if (n > kMaxFrameStateBytes) {
    return Error(file_.string() + ": offset " + std::to_string(offset_) + ": frame of " + std::to_string(n) +
                 " bytes is over the limit of " + std::to_string(kMaxFrameStateBytes));
  }
  std::vector<uint8_t> bytes(n);
  if (std::fread(bytes.data(), 1, n, in_) != n) {
    return Error(file_.string() + ": offset " + std::to_string(offset_) + ": truncated frame (" + std::to_string(n) +
                 " bytes announced)");
  }
  auto decoded = decode_frame_state(bytes);
  if (!decoded) {
    return Error(file_.string() + ": frame at offset " + std::to_string(offset_ + 4) + ": " + decoded.error().message);
  }
  offset_ += 4 + long(n);
  state = *decoded;
  last_ = state;
  return {};
}

}  // namespace fog::cluster
