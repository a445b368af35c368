// Window contexts through GLFW. GLFW is initialised with the first window and terminated with
// the last, so processes that never open a window (fogscreen render, CI) never touch X11/Wayland.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <deque>
#include <mutex>

#include "fog/core/log.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/monitors.hpp"
#include "gl_functions.hpp"

namespace fog::viewer {
namespace {

std::mutex g_glfw_mutex;
int g_glfw_windows = 0;
std::string g_glfw_error;

void on_glfw_error(int code, const char* text) {
  g_glfw_error = std::string(text ? text : "unknown") + " (GLFW error " + std::to_string(code) + ")";
}

Status acquire_glfw() {
  std::lock_guard lock(g_glfw_mutex);
  if (g_glfw_windows == 0) {
    glfwSetErrorCallback(on_glfw_error);
    if (!glfwInit()) return Error("GLFW: cannot initialise: " + g_glfw_error);
  }
  ++g_glfw_windows;
  return {};
}

void release_glfw() {
  std::lock_guard lock(g_glfw_mutex);
  if (--g_glfw_windows == 0) glfwTerminate();
}

void* glfw_loader(const char* name, void* /*user*/) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }

GLFWmonitor* find_monitor(const std::string& spec, std::string& available) {
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  for (int i = 0; i < count; ++i) {
    const char* name = glfwGetMonitorName(monitors[i]);
    const std::string n = name ? name : "";
    available += (i ? ", " : "") + std::to_string(i) + ": " + n;
    if (n == spec || std::to_string(i) == spec) return monitors[i];
  }
  return nullptr;
}

std::optional<Key> named_key(int key) {
  switch (key) {
    case GLFW_KEY_ESCAPE:
      return Key::kEscape;
    case GLFW_KEY_ENTER:
    case GLFW_KEY_KP_ENTER:
      return Key::kEnter;
    case GLFW_KEY_TAB:
      return Key::kTab;
    case GLFW_KEY_SPACE:
      return Key::kSpace;
    case GLFW_KEY_BACKSPACE:
      return Key::kBackspace;
    case GLFW_KEY_LEFT:
      return Key::kLeft;
    case GLFW_KEY_RIGHT:
      return Key::kRight;
    case GLFW_KEY_UP:
      return Key::kUp;
    case GLFW_KEY_DOWN:
      return Key::kDown;
    case GLFW_KEY_EQUAL:
    case GLFW_KEY_KP_ADD:
      return Key::kPlus;
    case GLFW_KEY_MINUS:
    case GLFW_KEY_KP_SUBTRACT:
      return Key::kMinus;
    default:
      return std::nullopt;
  }
}

constexpr size_t kMaxQueuedInput = 256;

class GlfwWindow final : public GlWindow {
 public:
  double refresh_hz() const override {
    GLFWmonitor* monitor = glfwGetWindowMonitor(window_);
    if (!monitor) monitor = glfwGetPrimaryMonitor();
    const GLFWvidmode* mode = monitor ? glfwGetVideoMode(monitor) : nullptr;
    return mode && mode->refreshRate > 0 ? double(mode->refreshRate) : 0.0;
  }
  explicit GlfwWindow(GLFWwindow* window) : window_(window) {
    glfwSetWindowUserPointer(window_, this);
    glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
      if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
      InputEvent e;
      if (auto k = named_key(key)) {
        e.key = *k;
      } else if (key >= GLFW_KEY_A && key <= GLFW_KEY_Z) {
        e.key = Key::kCharacter;
        e.character = static_cast<char>('a' + (key - GLFW_KEY_A));
      } else if (key >= GLFW_KEY_0 && key <= GLFW_KEY_9) {
        e.key = Key::kCharacter;
        e.character = static_cast<char>('0' + (key - GLFW_KEY_0));
      }
      e.shift = (mods & GLFW_MOD_SHIFT) != 0;
      e.control = (mods & GLFW_MOD_CONTROL) != 0;
      static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w))->queue(e);
    });
    glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int mods) {
      if (button != GLFW_MOUSE_BUTTON_LEFT || action != GLFW_PRESS) return;
      auto* self = static_cast<GlfwWindow*>(glfwGetWindowUserPointer(w));
      InputEvent e;
      e.type = InputEvent::Type::kMousePress;
      e.shift = (mods & GLFW_MOD_SHIFT) != 0;
      e.control = (mods & GLFW_MOD_CONTROL) != 0;
      e.cursor_px = self->cursor_px();
      self->queue(e);
    });
  }
  ~GlfwWindow() override {
    glfwDestroyWindow(window_);
    release_glfw();
  }

  Status init(bool stereo) {
    if (Status s = make_current(); !s) return s;
    auto gl = load_gl_functions(glfw_loader, nullptr, "GLFW");
    if (!gl) return gl.error();
    gl_ = *gl;
    description_ = "GLFW: " + describe_gl(gl_);
    stereo_ = stereo && glfwGetWindowAttrib(window_, GLFW_STEREO);
    return {};
  }

  Status make_current() override {
    glfwMakeContextCurrent(window_);
    return {};
  }
  const GlFunctions& gl() const override { return gl_; }
  const std::string& description() const override { return description_; }
  bool has_default_framebuffer() const override { return true; }
  std::array<int, 2> framebuffer_size_px() const override {
    std::array<int, 2> size{0, 0};
    glfwGetFramebufferSize(window_, &size[0], &size[1]);
    return size;
  }
  bool quad_buffer_stereo() const override { return stereo_; }
  void swap_buffers() override { glfwSwapBuffers(window_); }
  bool should_close() const override { return glfwWindowShouldClose(window_); }
  void set_should_close(bool close) override { glfwSetWindowShouldClose(window_, close ? GLFW_TRUE : GLFW_FALSE); }
  std::vector<InputEvent> take_input() override {
    std::vector<InputEvent> out(input_.begin(), input_.end());
    input_.clear();
    return out;
  }
  std::array<double, 2> cursor_px() const override {
    double x = 0, y = 0;
    glfwGetCursorPos(window_, &x, &y);
    int ww = 1, wh = 1;
    glfwGetWindowSize(window_, &ww, &wh);
    const auto fb = framebuffer_size_px();
    // Cursor positions are in screen coordinates; on scaled displays the framebuffer is larger.
    return {x * fb[0] / std::max(ww, 1), y * fb[1] / std::max(wh, 1)};
  }
  bool mouse_down() const override { return glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS; }
  GLFWwindow* handle() const { return window_; }

 private:
  void queue(const InputEvent& e) {
    if (input_.size() >= kMaxQueuedInput) input_.pop_front();
    input_.push_back(e);
  }
  std::deque<InputEvent> input_;
  GLFWwindow* window_;
  GlFunctions gl_;
  std::string description_;
  bool stereo_ = false;
};

}  // namespace

Result<std::vector<std::string>> list_monitors() {
  if (Status s = acquire_glfw(); !s) return s.error();
  int count = 0;
  GLFWmonitor** monitors = glfwGetMonitors(&count);
  std::vector<std::string> names;
  for (int i = 0; i < count; ++i) {
    const char* name = glfwGetMonitorName(monitors[i]);
    names.emplace_back(name ? name : "");
  }
  release_glfw();
  return names;
}

Result<std::unique_ptr<GlWindow>> create_window(const WindowOptions& options) {
  if (Status s = acquire_glfw(); !s) return s.error();
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_STEREO, options.quad_buffer_stereo ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);

  GLFWmonitor* monitor = nullptr;
  int width = options.size_px[0], height = options.size_px[1];
  if (!options.monitor.empty()) {
    std::string available;
    monitor = find_monitor(options.monitor, available);
    if (!monitor) {
      release_glfw();
      return Error("GLFW: no monitor \"" + options.monitor +
                   "\" (available: " + (available.empty() ? "none" : available) + ")");
    }
    const GLFWvidmode* mode = glfwGetVideoMode(monitor);
    width = mode->width;
    height = mode->height;
  }
  GLFWwindow* share = nullptr;
  if (options.share) {
    if (const auto* w = dynamic_cast<const GlfwWindow*>(options.share)) share = w->handle();
  }
  g_glfw_error.clear();
  GLFWwindow* window = glfwCreateWindow(width, height, options.title.c_str(), monitor, share);
  if (!window) {
    release_glfw();
    return Error("GLFW: cannot open a " + std::to_string(width) + "x" + std::to_string(height) +
                 " OpenGL 3.3 core window" + (options.quad_buffer_stereo ? " with quad-buffer stereo" : "") + ": " +
                 g_glfw_error);
  }
  auto result = std::make_unique<GlfwWindow>(window);
  if (Status s = result->init(options.quad_buffer_stereo); !s) return s.error();
  glfwSwapInterval(options.vsync ? 1 : 0);
  return std::unique_ptr<GlWindow>(std::move(result));
}

void poll_window_events(double wait_s) {
  std::lock_guard lock(g_glfw_mutex);
  if (g_glfw_windows == 0) return;
  if (wait_s > 0) {
    glfwWaitEventsTimeout(wait_s);
  } else {
    glfwPollEvents();
  }
}

}  // namespace fog::viewer
