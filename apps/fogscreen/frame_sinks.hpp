// The `fogscreen` app's video frame sink: an MJPG video of the off-screen preview (OpenCV's video
// writer, which only the app links). PNG frames come from viewer::PngSink.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include "fog/viewer/presenter.hpp"

namespace fog::app {

// An MJPG video of the preview canvas, every frame.
class VideoSink final : public viewer::FrameSink {
 public:
  static Result<std::unique_ptr<VideoSink>> open(const std::filesystem::path& file, double fps,
                                                 std::array<int, 2> size_px);
  ~VideoSink() override;
  bool wants_outputs(const viewer::PresentFrame&) const override { return false; }
  bool wants_preview(const viewer::PresentFrame&) const override { return true; }
  Status consume(const viewer::FrameImages& images) override;
  Status finish() override;
  uint64_t frames() const { return frames_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  struct Impl;
  VideoSink() = default;
  std::unique_ptr<Impl> impl_;
  std::filesystem::path path_;
  uint64_t frames_ = 0;
};

}  // namespace fog::app
