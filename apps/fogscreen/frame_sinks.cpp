#include "frame_sinks.hpp"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace fs = std::filesystem;

namespace fog::app {

struct VideoSink::Impl {
  cv::VideoWriter writer;
  cv::Mat bgr;
};

Result<std::unique_ptr<VideoSink>> VideoSink::open(const fs::path& file, double fps, std::array<int, 2> size_px) {
  std::unique_ptr<VideoSink> v(new VideoSink());
  v->impl_ = std::make_unique<Impl>();
  v->path_ = file;
  // FFmpeg's MJPG (OpenCV's default backend here) makes ~150 kB frames at 960 px; OpenCV's
  // built-in MJPEG writer makes larger ones even at a lower quality setting.
  v->impl_->writer.open(file.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), fps,
                        cv::Size(size_px[0], size_px[1]), true);
  if (!v->impl_->writer.isOpened()) return Error(file.string() + ": OpenCV cannot open an MJPG video writer here");
  return v;
}

VideoSink::~VideoSink() { (void)finish(); }

Status VideoSink::consume(const viewer::FrameImages& images) {
  if (!images.preview || !impl_->writer.isOpened()) return {};
  const auto& p = *images.preview;
  cv::Mat rgba(p.height, p.width, CV_8UC4, const_cast<uint8_t*>(p.rgba.data()));
  cv::cvtColor(rgba, impl_->bgr, cv::COLOR_RGBA2BGR);
  impl_->writer.write(impl_->bgr);
  ++frames_;
  return {};
}

Status VideoSink::finish() {
  if (impl_ && impl_->writer.isOpened()) impl_->writer.release();
  return {};
}

}  // namespace fog::app
