#include "window.hpp"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <opencv2/imgproc.hpp>

namespace fog::calibrate {
namespace {

// The handful of GL 1.x entry points and constants the blit needs (values from the GL spec).
using GlClearColor = void (*)(float, float, float, float);
using GlClear = void (*)(unsigned int);
using GlViewport = void (*)(int, int, int, int);
using GlRasterPos2f = void (*)(float, float);
using GlPixelZoom = void (*)(float, float);
using GlPixelStorei = void (*)(unsigned int, int);
using GlDrawPixels = void (*)(int, int, unsigned int, unsigned int, const void*);
constexpr unsigned int kGlColorBufferBit = 0x4000;
constexpr unsigned int kGlBgr = 0x80E0;
constexpr unsigned int kGlUnsignedByte = 0x1401;
constexpr unsigned int kGlUnpackAlignment = 0x0CF5;

}  // namespace

struct Window::Impl {
  GLFWwindow* window = nullptr;
  GlClearColor clear_color = nullptr;
  GlClear clear = nullptr;
  GlViewport viewport = nullptr;
  GlRasterPos2f raster_pos = nullptr;
  GlPixelZoom pixel_zoom = nullptr;
  GlPixelStorei pixel_store = nullptr;
  GlDrawPixels draw_pixels = nullptr;
  std::vector<KeyPress> keys;
  bool pressed = false;
  cv::Size image_size{1, 1};
};

Window::Window(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Window::~Window() {
  if (impl_ && impl_->window) glfwDestroyWindow(impl_->window);
  glfwTerminate();
}

Result<std::unique_ptr<Window>> Window::open(const std::string& title, int width, int height, int monitor) {
  if (!glfwInit()) {
    return Error("window: GLFW could not initialise (no display? set DISPLAY, or use --headless)");
  }
  GLFWmonitor* mon = nullptr;
  if (monitor >= 0) {
    int count = 0;
    GLFWmonitor** mons = glfwGetMonitors(&count);
    if (monitor >= count) {
      glfwTerminate();
      return Error("window: monitor " + std::to_string(monitor) + " does not exist (" + std::to_string(count) +
                   " connected)");
    }
    mon = mons[monitor];
    const GLFWvidmode* mode = glfwGetVideoMode(mon);
    width = mode->width;
    height = mode->height;
  }
  auto impl = std::make_unique<Impl>();
  impl->window = glfwCreateWindow(width, height, title.c_str(), mon, nullptr);
  if (!impl->window) {
    glfwTerminate();
    return Error("window: could not create a " + std::to_string(width) + "x" + std::to_string(height) + " window");
  }
  glfwMakeContextCurrent(impl->window);
  glfwSwapInterval(1);
  impl->clear_color = reinterpret_cast<GlClearColor>(glfwGetProcAddress("glClearColor"));
  impl->clear = reinterpret_cast<GlClear>(glfwGetProcAddress("glClear"));
  impl->viewport = reinterpret_cast<GlViewport>(glfwGetProcAddress("glViewport"));
  impl->raster_pos = reinterpret_cast<GlRasterPos2f>(glfwGetProcAddress("glRasterPos2f"));
  impl->pixel_zoom = reinterpret_cast<GlPixelZoom>(glfwGetProcAddress("glPixelZoom"));
  impl->pixel_store = reinterpret_cast<GlPixelStorei>(glfwGetProcAddress("glPixelStorei"));
  impl->draw_pixels = reinterpret_cast<GlDrawPixels>(glfwGetProcAddress("glDrawPixels"));
  if (!impl->clear || !impl->viewport || !impl->raster_pos || !impl->pixel_zoom || !impl->draw_pixels ||
      !impl->pixel_store || !impl->clear_color) {
    glfwDestroyWindow(impl->window);
    glfwTerminate();
    return Error("window: the GL context lacks the compatibility pixel functions (glDrawPixels)");
  }
  glfwSetWindowUserPointer(impl->window, impl.get());
  glfwSetKeyCallback(impl->window, [](GLFWwindow* w, int key, int, int action, int mods) {
    auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
    if (self && (action == GLFW_PRESS || action == GLFW_REPEAT)) self->keys.push_back({key, mods});
  });
  glfwSetMouseButtonCallback(impl->window, [](GLFWwindow* w, int button, int action, int) {
    auto* self = static_cast<Impl*>(glfwGetWindowUserPointer(w));
    if (self && button == GLFW_MOUSE_BUTTON_LEFT && action == GLFW_PRESS) self->pressed = true;
  });
  return std::unique_ptr<Window>(new Window(std::move(impl)));
}

bool Window::should_close() const { return glfwWindowShouldClose(impl_->window) != 0; }

cv::Size Window::framebuffer() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(impl_->window, &w, &h);
  return {w, h};
}

void Window::show(const cv::Mat& bgr) {
  const cv::Size fb = framebuffer();
  impl_->image_size = bgr.size();
  cv::Mat img = bgr.isContinuous() ? bgr : bgr.clone();
  impl_->viewport(0, 0, fb.width, fb.height);
  impl_->clear_color(0, 0, 0, 1);
  impl_->clear(kGlColorBufferBit);
  impl_->pixel_store(kGlUnpackAlignment, 1);
  // Rows go top-down in the image and bottom-up in GL: draw from the top-left with a negative zoom.
  impl_->raster_pos(-1.0f, 1.0f);
  impl_->pixel_zoom(static_cast<float>(fb.width) / img.cols, -static_cast<float>(fb.height) / img.rows);
  impl_->draw_pixels(img.cols, img.rows, kGlBgr, kGlUnsignedByte, img.data);
  glfwSwapBuffers(impl_->window);
  poll();
}

void Window::poll(double wait_s) {
  if (wait_s > 0) {
    glfwWaitEventsTimeout(wait_s);
  } else {
    glfwPollEvents();
  }
}

std::vector<KeyPress> Window::take_keys() {
  std::vector<KeyPress> out;
  out.swap(impl_->keys);
  return out;
}

cv::Point2d Window::cursor() const {
  double x = 0, y = 0;
  glfwGetCursorPos(impl_->window, &x, &y);
  int ww = 1, wh = 1;
  glfwGetWindowSize(impl_->window, &ww, &wh);
  return {x * impl_->image_size.width / std::max(ww, 1), y * impl_->image_size.height / std::max(wh, 1)};
}

bool Window::mouse_down() const { return glfwGetMouseButton(impl_->window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS; }

bool Window::mouse_pressed() {
  const bool p = impl_->pressed;
  impl_->pressed = false;
  return p;
}

void draw_text(cv::Mat& img, const std::string& text, cv::Point origin, double scale, cv::Scalar color) {
  cv::putText(img, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
  cv::putText(img, text, origin, cv::FONT_HERSHEY_SIMPLEX, scale, color, 1, cv::LINE_AA);
}

}  // namespace fog::calibrate
