// GL contexts for the renderer: one interface, an off-screen implementation (OSMesa, llvmpipe; CI,
// tests, `fogscreen render`) and a window implementation (GLFW; projectors and preview). Each
// context loads its own GL entry points through its own loader (OSMesaGetProcAddress or
// glfwGetProcAddress), so libOSMesa and libGL can live in one process without mixing dispatch.
// No GL header here: the function table is private to the viewer library.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::viewer {

struct GlFunctions;  // the loaded entry points (viewer/src/gl_functions.hpp)

// An OpenGL 3.3+ core context. Not thread-safe: use a context from one thread at a time, after
// make_current() on that thread. Non-copyable; destroyed on the thread that uses it.
class GlContext {
 public:
  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  virtual ~GlContext() = default;

  // Makes the context current on the calling thread; an error names the backend.
  virtual Status make_current() = 0;
  virtual const GlFunctions& gl() const = 0;
  // "OSMesa: llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6" and the like.
  virtual const std::string& description() const = 0;
  // Windows have a default framebuffer to present into; off-screen contexts render only to FBOs.
  virtual bool has_default_framebuffer() const { return false; }
  virtual std::array<int, 2> framebuffer_size_px() const { return {0, 0}; }
  // True when the default framebuffer has left and right back buffers (quad-buffer stereo).
  virtual bool quad_buffer_stereo() const { return false; }
  virtual void swap_buffers() {}
};

struct OffscreenOptions {
  int gl_major = 3;  // requested core profile version (OSMesa returns at least this)
  int gl_minor = 3;
};
// An OSMesa core-profile context. Fails (with OSMesa's reason where it gives one) when OSMesa
// cannot make a core context of that version.
Result<std::unique_ptr<GlContext>> create_offscreen_context(const OffscreenOptions& options = {});

struct WindowOptions {
  std::string title = "fogscreen";
  std::array<int, 2> size_px{1280, 800};  // windowed size; full screen uses the monitor's mode
  std::string monitor;                    // "" = window; a monitor name or 0-based index = full screen
  bool visible = true;                    // false: hidden window (tests)
  bool quad_buffer_stereo = false;        // ask for a stereo visual; fails when none exists
  bool vsync = true;                      // swap interval 1
  const GlContext* share = nullptr;       // another GLFW window whose objects this one shares
};

// Input from a window, independent of the window system: no GLFW type or code leaves the viewer.
enum class Key : uint8_t {
  kOther,  // a key this layer does not name
  kEscape,
  kEnter,
  kTab,
  kSpace,
  kBackspace,
  kLeft,
  kRight,
  kUp,
  kDown,
  kPlus,       // = / + and keypad +
  kMinus,      // - and keypad -
  kCharacter,  // a letter or digit: InputEvent::character
};
struct InputEvent {
  enum class Type : uint8_t { kKey, kMousePress };
  Type type = Type::kKey;
  Key key = Key::kOther;  // kKey: pressed or auto-repeated
  char character = 0;     // Key::kCharacter: 'a'..'z' or '0'..'9'
  bool shift = false;
  bool control = false;
  std::array<double, 2> cursor_px{0, 0};  // kMousePress (left button): framebuffer pixels, top-left
};

// A GLFW window with its GL context. GLFW itself is initialised on the first window and
// terminated with the last; create, poll and destroy windows from the main thread (GLFW's rule).
class GlWindow : public GlContext {
 public:
  virtual bool should_close() const = 0;
  virtual void set_should_close(bool close) = 0;
  // Key presses/repeats and left-button presses gathered by poll_window_events() since the last
  // call, oldest first (bounded: a window nobody reads keeps the newest 256).
  virtual std::vector<InputEvent> take_input() = 0;
  virtual std::array<double, 2> cursor_px() const = 0;  // framebuffer pixels from the top-left
  virtual bool mouse_down() const = 0;                  // left button held
  // The refresh rate of the monitor the window is full screen on, else of the primary monitor
  // (a window's swaps wait for it with vsync), in Hz; 0 when the display does not say.
  virtual double refresh_hz() const = 0;
};
Result<std::unique_ptr<GlWindow>> create_window(const WindowOptions& options = {});
// Processes pending window events (glfwPollEvents); main thread only. No-op without GLFW windows.
// wait_s > 0 waits up to that long for an event first.
void poll_window_events(double wait_s = 0.0);

}  // namespace fog::viewer
