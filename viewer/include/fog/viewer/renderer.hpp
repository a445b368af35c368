// The renderer: uploads a scene's models once (point clouds with fixed, attenuated or round
// splats; meshes with vertex colours, textures or simple lighting; an LOD tree for big clouds),
// renders views (a side's off-axis frustum, mono or stereo) into off-screen targets, and composes
// each output from its view with mirror_x and the corner-pin warp — into an image (off-screen) or
// a window's framebuffer. One code path for OSMesa and GLFW contexts.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/side.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/model.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/viewer/gl_context.hpp"
#include "fog/viewer/image.hpp"
#include "fog/viewer/lod.hpp"
#include "fog/viewer/projection.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fog::viewer {

struct RendererOptions {
  size_t point_budget_per_view = 4'000'000;  // points drawn per view and frame over all LOD clouds
  size_t lod_min_points = 2'000'000;         // clouds with more points get an LOD tree
  LodOptions lod;                            // tree parameters
  bool lod_cache = true;                     // keep "<model file>.foglod" next to a model file
  double attenuation_reference_m = 2.0;      // attenuated/round points have point_size_px at this depth
  double max_point_size_px = 64.0;           // clamp for attenuated sizes very close to the eye
  // Late re-projection through compute shaders where the context has OpenGL 4.3 (false: the
  // OpenGL 3.3 point pass everywhere; benchmarks compare the two).
  bool compute_reprojection = true;
};

// One model placed in S.
struct SceneModel {
  std::string name;
  std::shared_ptr<const scenes::Model> model;
  Eigen::Affine3d model_to_screen = Eigen::Affine3d::Identity();  // may include a uniform scale
  double point_size_px = 2.0;
  scenes::PointStyle point_style = scenes::PointStyle::kRound;
  std::filesystem::path source;  // the model file, for the LOD cache; empty = no cache
  bool visible = true;           // false: uploaded but not drawn
};

struct SceneContent {
  std::vector<SceneModel> models;
  std::array<double, 3> background{0.0, 0.0, 0.0};  // linear 0..1 RGB
  Vec3 light_dir{0.3, 0.8, 0.5};                    // towards the light, S
};

// Everything that determines one rendered view image.
struct ViewSpec {
  Side side = Side::kFront;
  Vec3 eye_m{0, 0, 2};     // eye midpoint in S
  double intensity = 1.0;  // 0..1: the view fades to black (other_side = off)
  scenes::StereoMode stereo = scenes::StereoMode::kMono;
  double ipd_m = 0.064;
  double near_m = 0.05;  // the closest the near plane may come (viewer.near_m)
  double far_m = 200.0;  // the farthest the far plane may go (viewer.far_m); within these the
                         // planes fit the scene's bounds and the film (fit_clip_range)
  std::array<int, 2> size_px{1280, 800};
  double screen_width_m = 2.0;
  double screen_height_m = 1.5;
};
// The view an output shows, from the installation and the frame's plan.
ViewSpec make_view_spec(const scenes::Installation& installation, const scenes::OutputConfig& output,
                        const PlannedView& planned);

struct RenderStats {
  size_t points_drawn = 0;  // summed over views and eyes since the last reset
  size_t triangles_drawn = 0;
  size_t lod_nodes_drawn = 0;
  size_t draw_calls = 0;
  size_t models_uploaded = 0;  // by set_scene (buffers made, LOD trees built or read)
  size_t models_kept = 0;      // by set_scene: already shown by the scene before, buffers kept
};

// A rendered view, valid until the next render_view() with the same slot.
struct ViewHandle {
  int slot = -1;
};

class Renderer {
 public:
  // The context must be current on the calling thread for every call, including destruction.
  static Result<std::unique_ptr<Renderer>> create(GlContext& context, const RendererOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Uploads the models (replacing any previous scene) and builds LOD trees for big clouds, with
  // `progress` (0..1, calling thread). An error names the model; nothing is half-replaced.
  // A model whose data the current scene already shows (the same shared_ptr), or the scene the
  // call before replaced (a model taken out and added back before the next render_view, as the
  // runtime does for an exhibit's model at a scene switch), keeps its buffers and LOD tree: only
  // its placement, visibility and style are taken from `content`. Models taken out are freed at
  // the next render_view.
  Status set_scene(const SceneContent& content, const std::function<void(double)>& progress = {});
  const SceneContent& scene() const;
  // Moves model `model` (index into the scene's models) for the following renders without
  // uploading anything (interaction); an index out of range is an error.
  Status set_model_transform(size_t model, const Eigen::Affine3d& model_to_screen);
  // Shows or hides model `model` for the following renders; an index out of range is an error.
  Status set_model_visible(size_t model, bool visible);

  // Renders `view` into target `slot` (0..7; one per view in flight per frame). Stereo modes:
  // side-by-side/top-bottom pack both eyes, anaglyph masks red/cyan, quad-buffer renders both eyes
  // for a stereo window (compose_output presents them) and the left eye for images.
  Result<ViewHandle> render_view(const ViewSpec& view, int slot = 0);
  // Late re-projection: re-projects the finished view in its slot to `eye_m` (P1) through its
  // depth buffer, per pixel — each pixel unprojected with the frustum it was rendered with (P0)
  // and projected into P1's off-axis frustum (clip planes fitted for P1) — with the holes that
  // leaves (disocclusions, cracks, the border P0 did not see) filled from their farthest
  // neighbours. The slot's image and frustum() become P1's; its depth stays P0's. Mono views only:
  // stereo and dark (intensity 0) views are left as they are and the result is false. Costs three
  // compute passes over the pixels (OpenGL 4.3), else one point per pixel plus a full-screen pass;
  // independent of the scene (docs/rendering.md).
  Result<bool> reproject_view(ViewHandle view, const Vec3& eye_m);
  // Whether reproject_view runs the compute passes (RendererOptions::compute_reprojection and a
  // context with OpenGL 4.3 compute shaders).
  bool reprojects_with_compute() const;
  // The points per view of the following renders (the frame-deadline budget); at least 1.
  void set_point_budget_per_view(size_t points);
  size_t point_budget_per_view() const;
  // The view image as a viewer on that side sees it (no mirroring, no warp).
  Result<Image> read_view(ViewHandle view);
  // The output image: `view` mirrored (mirror_x) and corner-pinned (warp_corners_px); the view must
  // have been rendered at the output's size_px.
  Result<Image> render_output_image(ViewHandle view, const scenes::OutputConfig& output);
  // Draws the output into the current context's default framebuffer inside `viewport_px`
  // (x, y from the bottom-left, width, height; the aspect is the caller's business): a window's, or
  // the canvas of an off-screen context.
  Status compose_output(ViewHandle view, const scenes::OutputConfig& output, std::array<int, 4> viewport_px);

  // Off-screen contexts: a canvas of `size_px` that stands in for a window's default framebuffer,
  // so clear_default_framebuffer, compose_output, draw_overlay and read_default_framebuffer work
  // the same on both (one compositor for windows and images). A no-op on windows.
  Status set_canvas_size(std::array<int, 2> size_px);
  // The window's framebuffer size, else the canvas's ({0, 0} before set_canvas_size).
  std::array<int, 2> canvas_size_px() const;
  // Draws `image` (alpha-blended) into the rendered view's image at `rect_px` (x, y from the view
  // image's top-left, width, height), before mirroring and warp: text on one side's view.
  Status draw_view_overlay(ViewHandle view, const Image& image, std::array<int, 4> rect_px);

  // Clears the whole window or canvas (colour and depth).
  Status clear_default_framebuffer(std::array<double, 3> color = {0, 0, 0});
  // Draws `image` (RGBA8, row 0 = top; alpha-blended, nearest sampling) into the window's default
  // framebuffer inside `viewport_px` (x, y from the bottom-left, width, height): HUD text and
  // labels (or the canvas). The image is uploaded on every call, so keep it small.
  Status draw_overlay(const Image& image, std::array<int, 4> viewport_px);

  // Reads back a rectangle (x, y from the bottom-left, width, height) of the window's back buffer
  // (screenshots, window tests), or of the canvas.
  Result<Image> read_default_framebuffer(std::array<int, 4> rect_px);

  // The frustum render_view used for `eye` (0 = left/mono, 1 = right) of the last view in `slot`.
  std::optional<Frustum> frustum(ViewHandle view, int eye = 0) const;
  // Blocks until every GL command issued so far has executed (timing, benchmarks).
  void finish();
  const RenderStats& stats() const;
  void reset_stats();

 private:
  struct Impl;
  explicit Renderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Converts the scene file's entries into SceneContent, loading each model with `load` (e.g.
// fog::scenes::load_model, or the reconstruction library for data sets) and placing it with
// ModelEntry::placement (units, up axis, fit, then position, rotation, scale). `film_height_m`
// (the installation's screen.height_m) is needed by entries anchored on the `floor`; without it
// such an entry is an error. Errors name the scene file and the entry.
using ModelLoader = std::function<Result<scenes::Model>(const scenes::ModelEntry& entry)>;
Result<SceneContent> load_scene_content(const scenes::Scene& scene, const ModelLoader& load,
                                        std::optional<double> film_height_m = std::nullopt);

}  // namespace fog::viewer
