// What the `fogscreen` sub-commands that show an installation share: finding the bundled
// installation, loading scene models, and the live runtime itself — the installation's device
// sections, the devices (head tracker, touch runtime) behind a hand-over that never makes the
// render loop wait, background scene loading with reload, and one frame loop (view planning,
// interaction, HUD) that draws through a Presenter (windows here, off-screen in `demo`).
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "fog/core/config.hpp"
#include "fog/core/result.hpp"
#include "fog/core/time.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/model.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/touch/touch_config.hpp"
#include "fog/touch/touch_events.hpp"
#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/tracking/tracking_config.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/hud.hpp"
#include "fog/viewer/interaction.hpp"
#include "fog/viewer/renderer.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fog::tracking {
class HeadTracker;
}
namespace fog::touch {
class TouchRuntime;
}

namespace fog::app {

// ---- shared by render, run and demo ----

// The bundled default installation of the build tree, else of the install prefix; empty if neither.
std::filesystem::path default_installation();
// Loads one scene entry: a model file, or an acquisition data set through the reconstruction
// library when the build has it.
Result<scenes::Model> load_model_entry(const scenes::ModelEntry& entry);

// ---- the installation as the live runtime reads it ----

// The installation's `runtime` section (docs/runtime.md).
struct RuntimeConfig {
  double idle_reset_s = 60;         // no touch or key for this long: models ease back; 0 = never
  bool hud = false;                 // HUD shown at start (H toggles)
  bool watch_scene = true;          // reload the scene when its file or a model file changes
  double watch_interval_s = 1.0;    // how often those files are looked at
  std::filesystem::path log_file;   // rotating log file (relative: the installation's folder)
  double status_interval_s = 10.0;  // a status line in the log this often; 0 = never
  double device_retry_s = 2.0;      // a head tracker that cannot start is retried this often
};
void parse_runtime_section(JsonObject& section, RuntimeConfig& out);

struct SiteConfig {
  scenes::Installation installation;
  std::optional<touch::TouchConfig> touch;           // absent section = no touch
  std::optional<tracking::TrackingConfig> tracking;  // absent section or source "none" = no tracker
  RuntimeConfig runtime;
};
// Reads an installation with its tracking, touch and runtime sections validated in the same pass
// (every problem of the file reported at once); relative paths resolved against its folder.
Result<SiteConfig> load_site(const std::filesystem::path& installation_file);

// ---- process signals: SIGINT/SIGTERM stop, SIGHUP reloads the scene ----
void install_runtime_signals();
bool stop_requested();
void request_stop();
bool take_reload_request();

// ---- devices ----

struct DeviceSetup {
  std::unique_ptr<tracking::HeadSource> head_source;  // null: nobody is tracked (default eyes)
  tracking::HeadFilterOptions head_filter;
  std::optional<touch::TouchConfig> touch;  // nullopt: no touch
  // false (live): a frame at time t takes the newest sample (predicted to t) and every queued
  // touch event. true (fixed-step off-screen frames): a frame at t takes only what arrived up to
  // t, so frames may lag the devices without seeing the future.
  bool frame_clock = false;
  double tracking_timeout_s = 1.0;  // viewer.tracking_timeout_s: touches count as from the
                                    // tracked viewer's side while a sample is this fresh
  double device_retry_s = 2.0;
};

class Devices {
 public:
  // Builds the touch runtime (its outputs open now). A touch runtime that cannot be built (an
  // unreadable calibration file, an unwritable recording) is logged and left out: the exhibit
  // runs without touch and status() says why. Nothing starts yet.
  static Result<std::unique_ptr<Devices>> create(DeviceSetup setup);
  ~Devices();
  Devices(const Devices&) = delete;
  Devices& operator=(const Devices&) = delete;

  // Starts every device. Never fails: a head source that cannot start is retried every
  // device_retry_s on a helper thread, and the state shows in status().
  void start();
  void stop();

  struct Head {
    std::optional<viewer::HeadSample> sample;  // eye in S; stamp = arrival of the newest sample
    std::optional<double> age_s;               // frame time - that arrival
  };
  // Main thread, once per frame. Never waits for a device.
  Head head_at(Time t);
  std::vector<touch::TouchEvent> touches_until(Time t);
  // Age at t of the newest touch event handed out so far (scan arrival to t).
  std::optional<double> touch_age_s(Time t) const;
  // One entry per device for the HUD; a device that went down or came back is logged once.
  std::vector<viewer::HudDevice> status(Time t);
  bool has_head() const { return tracker_ != nullptr; }
  bool has_touch() const { return touch_ != nullptr; }
  touch::TouchRuntime* touch_runtime() { return touch_.get(); }

 private:
  Devices() = default;
  void on_head_sample(const tracking::HeadSample& s);
  Side touch_side() const;

  DeviceSetup setup_;
  std::unique_ptr<tracking::HeadTracker> tracker_;
  std::unique_ptr<touch::TouchRuntime> touch_;
  Side default_touch_side_ = Side::kFront;
  std::string touch_error_;  // why there is no touch runtime although the installation has touch

  mutable std::mutex head_mutex_;
  std::optional<tracking::HeadSample> newest_head_;  // newest filtered sample (S)
  std::vector<tracking::HeadSample> head_history_;   // frame_clock: not yet handed to a frame
  std::optional<tracking::HeadSample> frame_head_;   // frame_clock: what the last frame used

  std::vector<touch::TouchEvent> pending_touches_;  // drained, later than the last frame
  std::optional<Time> newest_touch_scan_;
  std::atomic<bool> touch_learning_{true};

  std::atomic<bool> head_started_{false};
  std::atomic<bool> stopping_{false};
  std::string head_start_error_;  // guarded by head_mutex_
  std::thread head_retry_;
  std::vector<bool> last_ok_;  // per status() entry, for logging changes
};

// ---- scenes ----

struct LoadedScene {
  size_t index = 0;  // in the installation's scene list
  scenes::Scene scene;
  viewer::SceneContent content;
  std::vector<viewer::InteractiveModel> interactive;
  // The scene file and every model file with their modification times (reload on change).
  std::vector<std::pair<std::filesystem::path, std::filesystem::file_time_type>> files;
};
Result<LoadedScene> load_scene_files(const std::filesystem::path& scene_file, size_t index);
// Whether any of the files changed (or vanished) since they were loaded.
bool scene_files_changed(const std::vector<std::pair<std::filesystem::path, std::filesystem::file_time_type>>& files);

// Loads scenes on a helper thread, one at a time, so the render loop keeps running.
class SceneLoader {
 public:
  ~SceneLoader();
  // Starts loading unless a load is running (then false).
  bool request(const std::filesystem::path& file, size_t index, std::string why);
  bool busy() const { return future_.valid(); }
  // The finished load, if any (with the reason it was asked for).
  std::optional<std::pair<std::string, Result<LoadedScene>>> poll();

 private:
  std::future<Result<LoadedScene>> future_;
  std::string why_;
};

// ---- presentation ----

// Where an output lands on a preview canvas (pixels from the top-left) and its label.
struct Tile {
  size_t output = 0;
  std::array<int, 4> rect{0, 0, 0, 0};  // x, y, width, height; origin top-left
  std::string label;
};
inline constexpr int kLabelBarPx = 20;
// Every output side by side, scaled to fit `canvas` below a label bar, centred vertically.
std::vector<Tile> tile_outputs(const scenes::Installation& installation, std::array<int, 2> canvas);
// A canvas that shows every output side by side at most `max_width` wide (even sizes).
std::array<int, 2> preview_canvas_size(const scenes::Installation& installation, int max_width = 1600);
// "front-projector (front view, mirrored)".
std::string output_label(const scenes::OutputConfig& output);

struct PresentFrame {
  const scenes::Installation* installation = nullptr;
  const viewer::ViewPlan* plan = nullptr;
  const std::vector<std::string>* hud = nullptr;  // null: HUD hidden
  uint64_t index = 0;
  Time t{};
};

// Draws frames somewhere: windows, off-screen images, a video.
class Presenter {
 public:
  virtual ~Presenter() = default;
  // Uploads to every renderer; an error leaves each renderer's previous scene in place.
  virtual Status set_scene(const viewer::SceneContent& content) = 0;
  virtual Status set_model_transform(size_t model, const Eigen::Affine3d& model_to_screen) = 0;
  virtual Status present(const PresentFrame& frame) = 0;
  virtual std::vector<viewer::KeyAction> take_keys() { return {}; }
  virtual bool closed() const { return false; }
};

struct WindowPresenterOptions {
  bool preview = false;  // one window tiling every output (also when an output has no monitor)
  std::string title = "fogscreen";
  bool visible = true;
  std::filesystem::path screenshot;  // written by the next present() after request_screenshot()
  viewer::RendererOptions renderer;
};
// GLFW windows: one per output full-screen on its `monitor`, or one preview window. The first
// window is vsync'd, the others swap without waiting (one vsync per frame).
class WindowPresenter final : public Presenter {
 public:
  static Result<std::unique_ptr<WindowPresenter>> create(const scenes::Installation& installation,
                                                         WindowPresenterOptions options);
  ~WindowPresenter() override;
  Status set_scene(const viewer::SceneContent& content) override;
  Status set_model_transform(size_t model, const Eigen::Affine3d& model_to_screen) override;
  Status present(const PresentFrame& frame) override;
  std::vector<viewer::KeyAction> take_keys() override;
  bool closed() const override;
  // The next present() writes the first window's back buffer to options.screenshot (PNG).
  void request_screenshot() { screenshot_pending_ = true; }
  bool preview() const { return preview_; }
  std::string describe() const;

  struct Window;  // one GLFW window, its renderer, the outputs it shows

 private:
  WindowPresenter() = default;
  std::vector<std::unique_ptr<Window>> windows_;
  bool preview_ = false;
  bool screenshot_pending_ = false;
  WindowPresenterOptions options_;
  std::shared_ptr<std::vector<viewer::KeyAction>> keys_;
};

// ---- the frame loop ----

struct RuntimeOptions {
  viewer::InteractionOptions interaction;
  bool hud = false;  // shown at start
  bool watch_scene = true;
  double watch_interval_s = 1.0;
  double status_interval_s = 10.0;
};

struct RuntimeStats {
  uint64_t frames = 0;
  std::vector<float> frame_ms;     // CPU time per frame (plan, interaction, render, present)
  std::vector<float> head_age_ms;  // head sample age per frame (frames with a sample)
  uint64_t touch_events = 0;
  uint64_t scene_loads = 0, scene_load_failures = 0;
};

// p in 0..100 over `values` (0 when empty).
double percentile(std::vector<float> values, double p);
// Resident set size of this process in kilobytes (Linux /proc/self/status), 0 if unknown.
long rss_kb();

class Runtime {
 public:
  Runtime(const SiteConfig& site, Devices& devices, Presenter& presenter, RuntimeOptions options);
  ~Runtime();
  // Loads the installation's first scene synchronously (a command fails if this fails).
  Status load_first_scene();
  // One frame at time t (steady clock; live: now, fixed-step: the frame's exhibit time). False
  // when the runtime should stop (signal, Esc, window closed). Errors are GL failures.
  Result<bool> frame(Time t);
  const RuntimeStats& stats() const { return stats_; }
  const viewer::Interaction& interaction() const { return interaction_; }
  const viewer::ViewPlan& plan() const { return plan_; }
  // Log lines of the run's figures (fps over `wall_s`, frame time and head age p50/p99).
  std::vector<std::string> summary(double wall_s) const;
  const std::string& scene_name() const { return scene_name_; }

 private:
  void request_scene(size_t index, const std::string& why);
  Status apply_scene(LoadedScene loaded);
  void note(const std::string& message, Time t);

  const SiteConfig& site_;
  Devices& devices_;
  Presenter& presenter_;
  RuntimeOptions options_;
  viewer::ViewPlanner planner_;
  viewer::Interaction interaction_;
  viewer::ViewPlan plan_;
  SceneLoader loader_;
  size_t scene_index_ = 0;
  std::string scene_name_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::file_time_type>> scene_files_;
  std::vector<std::pair<std::filesystem::path, std::filesystem::file_time_type>> failed_files_;
  std::optional<Time> last_watch_;
  std::optional<Time> last_status_;
  std::vector<std::pair<Time, std::string>> messages_;  // shown in the HUD for a while
  std::vector<Time> recent_frames_;                     // for the HUD's fps
  double last_frame_ms_ = 0;
  RuntimeStats stats_;
};

}  // namespace fog::app
