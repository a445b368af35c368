// A plain window (GLFW) that shows images drawn on the CPU with OpenCV: the calibration screens
// are simple 2D pictures (targets, grids, handles, text), so a textureless pixel blit is all the
// GL the tool needs. Functions are fetched with glfwGetProcAddress; no GL header or library is
// linked. One window per process, used from the main thread only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fog/core/result.hpp"

namespace fog::calibrate {

struct KeyPress {
  int key = 0;   // GLFW_KEY_*
  int mods = 0;  // GLFW_MOD_*
};

class Window {
 public:
  // `monitor` >= 0: full screen on that monitor (a projector), else a window of width x height.
  static Result<std::unique_ptr<Window>> open(const std::string& title, int width, int height, int monitor = -1);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  bool should_close() const;
  // Shows a BGR image scaled to the framebuffer, then polls events.
  void show(const cv::Mat& bgr);
  void poll(double wait_s = 0.0);
  std::vector<KeyPress> take_keys();
  cv::Point2d cursor() const;  // in image pixels of the last shown image
  bool mouse_down() const;
  bool mouse_pressed();  // a press since the last call
  cv::Size framebuffer() const;

 private:
  struct Impl;
  explicit Window(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Drawing helpers shared by the screens.
void draw_text(cv::Mat& img, const std::string& text, cv::Point origin, double scale = 0.7,
               cv::Scalar color = {255, 255, 255});

}  // namespace fog::calibrate
