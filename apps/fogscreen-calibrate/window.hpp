// The calibration screens' window: images drawn on the CPU with OpenCV (targets, grids, handles,
// text), shown through the viewer's window layer and overlay pass (the same GLFW window code the
// runtime uses; no GL or GLFW here). One window per process, used from the main thread only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "fog/core/result.hpp"
#include "fog/viewer/gl_context.hpp"

namespace fog::calibrate {

struct KeyPress {
  viewer::Key key = viewer::Key::kOther;
  char character = 0;  // key == kCharacter: 'a'..'z', '0'..'9'
  bool shift = false;
  bool control = false;
  bool is(char c) const { return key == viewer::Key::kCharacter && character == c; }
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
