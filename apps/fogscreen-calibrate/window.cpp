#include "window.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

#include "fog/viewer/image.hpp"
#include "fog/viewer/renderer.hpp"

namespace fog::calibrate {

struct Window::Impl {
  std::unique_ptr<viewer::GlWindow> window;
  std::unique_ptr<viewer::Renderer> renderer;
  std::vector<KeyPress> keys;
  bool pressed = false;
  cv::Size image_size{1, 1};
  void gather() {
    for (const auto& e : window->take_input()) {
      if (e.type == viewer::InputEvent::Type::kMousePress) {
        pressed = true;
      } else {
        keys.push_back({e.key, e.character, e.shift, e.control});
      }
    }
  }
};

Window::Window(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Window::~Window() {
  if (impl_ && impl_->window && impl_->window->make_current().ok()) impl_->renderer.reset();
}

Result<std::unique_ptr<Window>> Window::open(const std::string& title, int width, int height, int monitor) {
  viewer::WindowOptions wo;
  wo.title = title;
  wo.size_px = {width, height};
  if (monitor >= 0) wo.monitor = std::to_string(monitor);
  auto window = viewer::create_window(wo);
  if (!window) return Error("window: " + window.error().message + " (no display? set DISPLAY, or use --headless)");
  auto impl = std::make_unique<Impl>();
  impl->window = std::move(*window);
  if (Status s = impl->window->make_current(); !s) return s.error();
  auto renderer = viewer::Renderer::create(*impl->window);
  if (!renderer) return Error("window: " + renderer.error().message);
  impl->renderer = std::move(*renderer);
  return std::unique_ptr<Window>(new Window(std::move(impl)));
}

bool Window::should_close() const { return impl_->window->should_close(); }

cv::Size Window::framebuffer() const {
  const auto fb = impl_->window->framebuffer_size_px();
  return {fb[0], fb[1]};
}

void Window::show(const cv::Mat& bgr) {
  const cv::Size fb = framebuffer();
  impl_->image_size = bgr.size();
  if (fb.width > 0 && fb.height > 0 && !bgr.empty()) {
    viewer::Image image{bgr.cols, bgr.rows, std::vector<uint8_t>(static_cast<size_t>(bgr.cols) * bgr.rows * 4)};
    cv::Mat rgba(bgr.rows, bgr.cols, CV_8UC4, image.rgba.data());
    cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
    auto& r = *impl_->renderer;
    (void)impl_->window->make_current();
    // The overlay pass stretches the image over the whole framebuffer (rows top-down).
    if (r.clear_default_framebuffer({0, 0, 0}).ok()) (void)r.draw_overlay(image, {0, 0, fb.width, fb.height});
    impl_->window->swap_buffers();
  }
  poll();
}

void Window::poll(double wait_s) {
  viewer::poll_window_events(wait_s);
  impl_->gather();
}

std::vector<KeyPress> Window::take_keys() {
  impl_->gather();
  std::vector<KeyPress> out;
  out.swap(impl_->keys);
  return out;
}

cv::Point2d Window::cursor() const {
  const auto c = impl_->window->cursor_px();
  const cv::Size fb = framebuffer();
  return {c[0] * impl_->image_size.width / std::max(fb.width, 1),
          c[1] * impl_->image_size.height / std::max(fb.height, 1)};
}

bool Window::mouse_down() const { return impl_->window->mouse_down(); }

bool Window::mouse_pressed() {
  impl_->gather();
  const bool p = impl_->pressed;
  impl_->pressed = false;
  return p;
}

void draw_text(cv::Mat& img, const std::string& text, cv::Point origin, double scale, cv::Scalar color) {
  cv::putText(img, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
  cv::putText(img, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

}  // namespace fog::calibrate
