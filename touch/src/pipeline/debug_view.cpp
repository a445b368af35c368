#include "fog/touch/debug_view.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include <stb_image_write.h>

#include "fog/core/file.hpp"

namespace fog::touch {
namespace {

// Room around the film and the scanner, as a fraction of the drawn extent.
constexpr double kMarginFraction = 0.08;
// Beams are drawn up to this far past the film, so far walls do not shrink the film to a dot.
constexpr double kBeamClipM = 1.0;

struct View {
  double scale = 1;  // px per m
  Vec2 origin;       // S point at the image centre
  int size = 0;
  cv::Point px(const Vec2& p) const {
    return {static_cast<int>(std::lround(size / 2.0 + (p.x() - origin.x()) * scale)),
            static_cast<int>(std::lround(size / 2.0 - (p.y() - origin.y()) * scale))};
  }
};

}  // namespace

DebugImage render_debug_view(const Scan& scan, const TouchFrame& frame, const TouchPipeline& pipeline, int size_px) {
  const auto& film = pipeline.options().film_size_m;
  const ScanToScreen& map = pipeline.map();
  Vec2 scanner = map.to_screen({0, 0});
  Vec2 lo(std::min(-film[0] / 2, scanner.x()), std::min(-film[1] / 2, scanner.y()));
  Vec2 hi(std::max(film[0] / 2, scanner.x()), std::max(film[1] / 2, scanner.y()));
  double extent = std::max(hi.x() - lo.x(), hi.y() - lo.y()) * (1 + 2 * kMarginFraction);
  View v{size_px / std::max(extent, 1e-3), (lo + hi) / 2, size_px};
  cv::Mat img(size_px, size_px, CV_8UC3, cv::Scalar(20, 20, 20));

  auto on_screen = [&](double range, size_t i) {
    double a = scan.angle(i);
    return map.to_screen({range * std::cos(a), range * std::sin(a)});
  };
  auto clip = [&](const Vec2& p) {
    return Vec2(std::clamp(p.x(), lo.x() - kBeamClipM, hi.x() + kBeamClipM),
                std::clamp(p.y(), lo.y() - kBeamClipM, hi.y() + kBeamClipM));
  };
  const auto& bg = pipeline.background().background_m();
  const double max_range = pipeline.background().options().max_range_m;
  for (size_t i = 0; i < scan.size(); ++i) {
    bool ok = (i >= scan.flags.size() || scan.flags[i] == kBeamOk) && std::isfinite(scan.range_m[i]);
    if (ok && i % 2 == 0) {
      cv::line(img, v.px(scanner), v.px(clip(on_screen(scan.range_m[i], i))), cv::Scalar(45, 45, 45), 1);
    }
  }
  cv::rectangle(img, v.px({-film[0] / 2, film[1] / 2}), v.px({film[0] / 2, -film[1] / 2}), cv::Scalar(60, 160, 60), 2);
  for (size_t i = 0; i < scan.size() && i < bg.size(); ++i) {
    if (bg[i] <= max_range) cv::circle(img, v.px(clip(on_screen(bg[i], i))), 1, cv::Scalar(200, 120, 40), -1);
  }
  for (size_t i = 0; i < scan.size(); ++i) {
    bool ok = (i >= scan.flags.size() || scan.flags[i] == kBeamOk) && std::isfinite(scan.range_m[i]);
    if (!ok) continue;
    bool fg = i < frame.foreground.size() && frame.foreground[i];
    cv::circle(img, v.px(clip(on_screen(scan.range_m[i], i))), fg ? 2 : 1,
               fg ? cv::Scalar(60, 60, 255) : cv::Scalar(200, 200, 200), -1);
  }
  for (const auto& c : frame.contacts) {
    int r = std::max(3, static_cast<int>(c.size_m / 2 * v.scale));
    cv::circle(img, v.px(c.position_m), r,
               c.kind == Contact::Kind::kBody ? cv::Scalar(255, 60, 255) : cv::Scalar(0, 220, 255), 1);
  }
  for (const auto& t : frame.touches) {
    cv::circle(img, v.px(t.position_m), 8, t.occluded ? cv::Scalar(128, 128, 128) : cv::Scalar(255, 255, 255), 2);
    cv::putText(img, std::to_string(t.id), v.px(t.position_m) + cv::Point(10, -10), cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(255, 255, 255), 1);
  }
  cv::circle(img, v.px(scanner), 5, cv::Scalar(0, 200, 0), -1);
  std::string status = frame.learning ? "learning background" : std::to_string(frame.touches.size()) + " touches";
  cv::putText(img, "scan " + std::to_string(frame.scan_sequence) + "  " + status, {10, 20}, cv::FONT_HERSHEY_SIMPLEX,
              0.5, cv::Scalar(230, 230, 230), 1);

  DebugImage out;
  out.width = out.height = size_px;
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_BGR2RGB);
  out.rgb.assign(rgb.data, rgb.data + rgb.total() * rgb.elemSize());
  return out;
}

Status write_debug_png(const DebugImage& image, const std::filesystem::path& path) {
  // stb's encoder rather than OpenCV's imgcodecs: that one library would pull 120 shared
  // libraries (TIFF, OpenEXR, GDAL, ...) into every touch and scan process.
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
    return Error(path.string() + ": PNG encoding failed: the image is empty or its size disagrees with its pixels");
  std::string png;
  const auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
  };
  if (!stbi_write_png_to_func(append, &png, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    return Error(path.string() + ": PNG encoding failed");
  return write_file_atomic(path, png);
}

}  // namespace fog::touch
