// Presenting frames of an installation: one Presenter interface with two backends — GLFW windows
// (one full-screen window per output, or one preview window tiling them) and off-screen images
// (OSMesa) handed to frame sinks (PNG files, a video) — sharing one compositor: the same preview
// layout (tiles, labels, HUD placement), the same GL compose and overlay passes. Main thread only;
// every call needs the presenter's GL context, which it makes current itself.
#pragma once

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fog/core/result.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/image.hpp"
#include "fog/viewer/renderer.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fog::viewer {

// ---- the preview layout ----

// Where an output lands on a preview canvas (pixels from the top-left) and its label.
struct Tile {
  size_t output = 0;
  std::array<int, 4> rect{0, 0, 0, 0};  // x, y, width, height; origin top-left
  std::string label;
};
inline constexpr int kLabelBarPx = 20;
// Every output side by side, scaled to fit `canvas` below a label bar.
std::vector<Tile> tile_outputs(const scenes::Installation& installation, std::array<int, 2> canvas);
// A canvas that shows every output side by side at most `max_width` wide (even sizes).
std::array<int, 2> preview_canvas_size(const scenes::Installation& installation, int max_width = 1600);
// "front-projector (front view, mirrored)".
std::string output_label(const scenes::OutputConfig& output);

// ---- frames ----

// Something drawn into one side's view (before mirroring, so that side's viewer reads it): at a
// pixel position of the view image, or at a point of the scene (S), projected from that view's eye.
struct ViewOverlay {
  Side side = Side::kFront;
  Image image;                              // RGBA8, alpha-blended
  std::array<double, 2> position{0, 0};     // top-left corner: fractions 0..1 of the view image
  std::optional<Eigen::Vector3d> anchor_m;  // set: centred above this point of S instead
};

// When present() did what for one output's view (steady clock).
struct ViewTiming {
  size_t output = 0;  // index into installation.outputs
  Side side = Side::kFront;
  Time render_start{}, render_end{};      // render_end after the GL work finished (glFinish)
  std::optional<Time> reproject_start{};  // set when the view was re-projected to a late eye
  std::optional<Time> reproject_end{};
  size_t points = 0;  // points the view drew (LOD selection and full clouds)
};
struct PresentTiming {
  std::vector<ViewTiming> views;  // in the order rendered; empty when nothing was drawn
  std::optional<Time> swap;       // windows: after the swaps; off-screen: once the images are done
};

// Late re-projection: after every view of the frame is rendered, present() asks once per output
// for the eye to re-project that output's view to (the head sampled again, just before the
// swap); nullopt keeps the view as rendered. Called on the presenter's (main) thread.
using LateEye = std::function<std::optional<Vec3>(size_t output, const scenes::OutputConfig& config)>;

struct PresentFrame {
  const scenes::Installation* installation = nullptr;
  const ViewPlan* plan = nullptr;
  // Several films: each film's plan, by OutputConfig::film_index, in that film's S_i (null: `plan`
  // for every output). The presenter's model transforms are then model -> R, and it moves the
  // models into each film's S_i before rendering that film's outputs (films.hpp).
  const std::vector<ViewPlan>* film_plans = nullptr;
  const std::vector<std::string>* hud = nullptr;  // null: HUD hidden
  const std::vector<ViewOverlay>* overlays = nullptr;
  uint64_t index = 0;
  Time t{};
  LateEye late_eye;                 // empty: no re-projection
  PresentTiming* timing = nullptr;  // filled by present() when set (costs a glFinish per view)
  // Per-view point budget for this frame (the frame-deadline controller); nullopt = the
  // renderer's RendererOptions::point_budget_per_view.
  std::optional<size_t> point_budget_per_view;
  // Called once every output of the frame is drawn, just before the swap (windows) or before the
  // images go to the sinks (off-screen): a cluster job's swap barrier. An error ends present()
  // with it, nothing swapped or written.
  std::function<Status()> before_swap;
  const PlannedView& planned(const scenes::OutputConfig& output) const {
    if (film_plans && output.film_index < film_plans->size()) return (*film_plans)[output.film_index].view(output.view);
    return plan->view(output.view);
  }
};

// What an off-screen frame produced, for the sinks.
struct FrameImages {
  const PresentFrame* frame = nullptr;
  const std::vector<Image>* outputs = nullptr;  // per installation output (mirrored, warped)
  const Image* preview = nullptr;               // the outputs tiled with labels and HUD
};
// Receives off-screen frames (writes PNGs, a video, compares them in a test). Main thread.
class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // Whether this frame's output images / preview are wanted (reading back costs time).
  virtual bool wants_outputs(const PresentFrame& frame) const = 0;
  virtual bool wants_preview(const PresentFrame& frame) const = 0;
  virtual Status consume(const FrameImages& images) = 0;
  virtual Status finish() { return {}; }
};

// Writes <output>.png of every output (and preview.png) into `folder` at each of `times_s` (seconds
// since `t0`, each once a frame reaches it), named frame_<t>s_<output>.png.
class PngSink final : public FrameSink {
 public:
  PngSink(std::filesystem::path folder, std::vector<double> times_s, Time t0)
      : folder_(std::move(folder)), times_s_(std::move(times_s)), t0_(t0) {}
  void set_start(Time t0) { t0_ = t0; }
  bool wants_outputs(const PresentFrame& f) const override { return due(f); }
  bool wants_preview(const PresentFrame& f) const override { return due(f); }
  Status consume(const FrameImages& images) override;
  const std::vector<std::filesystem::path>& written() const { return written_; }  // output PNGs

 private:
  bool due(const PresentFrame& f) const;
  std::filesystem::path folder_;
  std::vector<double> times_s_;
  size_t next_ = 0;
  Time t0_;
  std::vector<std::filesystem::path> written_;
};

class Presenter {
 public:
  virtual ~Presenter() = default;
  // Uploads to every renderer; an error leaves each renderer's previous scene in place. The
  // models' transforms are model -> S, or with several films model -> R (PresentFrame::film_plans).
  virtual Status set_scene(const SceneContent& content) = 0;
  virtual Status set_model_transform(size_t model, const Eigen::Affine3d& model_to_screen) = 0;
  // Hidden models are not drawn (the scene keeps them).
  virtual Status set_model_visible(size_t model, bool visible) = 0;
  virtual Status present(const PresentFrame& frame) = 0;
  // Input from the windows since the last call (none off-screen).
  virtual std::vector<InputEvent> take_input() { return {}; }
  virtual bool closed() const { return false; }
  virtual std::string describe() const = 0;
  // The rate the outputs are swapped at: windows, the lowest refresh rate of their monitors (Hz);
  // nullopt off-screen, without windows, or when the display does not say.
  virtual std::optional<double> refresh_hz() const { return std::nullopt; }
  // The next present() writes its first window's (or the preview's) image to `file` (PNG).
  virtual void request_screenshot(const std::filesystem::path& file) = 0;
};

struct WindowPresenterOptions {
  bool preview = false;  // one window tiling every output (also when an output has no monitor)
  std::string title = "fogscreen";
  bool visible = true;
  RendererOptions renderer;
};
// GLFW windows: one per output full-screen on its `monitor`, or one preview window. The first
// window is vsync'd, the others swap without waiting (one vsync per frame).
Result<std::unique_ptr<Presenter>> create_window_presenter(const scenes::Installation& installation,
                                                           WindowPresenterOptions options);

struct OffscreenPresenterOptions {
  int preview_width_px = 960;  // the preview canvas (outputs side by side) is at most this wide
  RendererOptions renderer;
  std::vector<FrameSink*> sinks;  // not owned; each consume()d in order
};
// An OSMesa context; every present() renders every output, and hands the images to the sinks.
Result<std::unique_ptr<Presenter>> create_offscreen_presenter(const scenes::Installation& installation,
                                                              OffscreenPresenterOptions options);

// Draws nothing (no GL): for runtime tests and headless tools that need the loop but no pixels.
// Checks model indices like the others, counts frames.
Result<std::unique_ptr<Presenter>> create_null_presenter();

}  // namespace fog::viewer
