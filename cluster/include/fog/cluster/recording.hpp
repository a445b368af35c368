// A cluster job's frame states on disk: `fogscreen run --cluster --record-states FILE` writes every
// state rank 0 broadcasts, and `fogscreen run --replay-states FILE` renders them again in one
// process, every output, as any rank would have (docs/cluster.md, "Recording and replay"). The
// file: "FOGR", u32 version (1), then records in call order: 'S', u32 length, one encoded
// FrameState (a broadcast), or 'L', u32 (the answer of an all_loaded call), so that a replay
// switches scenes on the frames the job switched on.
// Threads: the frame loop's only.
#pragma once

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "fog/cluster/frame_sync.hpp"

namespace fog::cluster {

// Passes every call on to `inner` and, on the device rank, appends each broadcast state to the
// file. A write error is reported once by the broadcast that met it (the job goes on unrecorded).
class RecordingSync final : public FrameSync {
 public:
  static Result<std::unique_ptr<RecordingSync>> open(FrameSync& inner, const std::filesystem::path& file);
  ~RecordingSync() override;
  int rank() const override { return inner_.rank(); }
  int size() const override { return inner_.size(); }
  Status broadcast(FrameState& state, std::optional<double> timeout_s) override;
  Status barrier_before_swap(std::optional<double> timeout_s) override { return inner_.barrier_before_swap(timeout_s); }
  Result<uint32_t> all_loaded(uint32_t generation) override;
  bool stopped() const override { return inner_.stopped(); }

 private:
  RecordingSync(FrameSync& inner, std::FILE* out, std::filesystem::path file);
  Status append(char tag, const void* data, uint32_t bytes, bool with_length, uint64_t frame);
  FrameSync& inner_;
  std::FILE* out_;
  std::filesystem::path file_;
  uint64_t frames_ = 0;
  bool failed_ = false;
};

// A job of one follower that takes every frame state from a recording: rank 1 of 1 (so the
// runtime never plans or reads devices itself). After the last recorded frame the state says
// quit. A damaged file is an error naming it and the byte offset, at open or at that frame.
class ReplaySync final : public FrameSync {
 public:
  static Result<std::unique_ptr<ReplaySync>> open(const std::filesystem::path& file);
  ~ReplaySync() override;
  int rank() const override { return 1; }
  int size() const override { return 1; }
  Status broadcast(FrameState& state, std::optional<double> timeout_s) override;
  Status barrier_before_swap(std::optional<double>) override { return {}; }
  // The job's answer, recorded; the runtime then waits for its own load if it is not done yet.
  Result<uint32_t> all_loaded(uint32_t generation) override;

 private:
  ReplaySync(std::FILE* in, std::filesystem::path file) : in_(in), file_(std::move(file)) {}
  // The next record's tag; 0 at the end of the file.
  Result<char> next_tag();
  std::FILE* in_;
  std::filesystem::path file_;
  long offset_ = 8;
  std::optional<FrameState> last_;
};

}  // namespace fog::cluster
