// The frame loop of a live exhibit: each frame() takes every tracked viewer's newest sample and
// the touches from the Devices, plans both sides' views of every film (each side rendered for its
// owner; several films: each planned in its own S_i from the viewers in R),
// assigns each touch its side and viewer, runs the exhibits, keeps the scene (background loads on
// SIGHUP, file changes, exhibit requests; a broken reload keeps the old scene), builds the HUD and
// draws through a viewer::Presenter. The clock is the caller's: live loops pass now(), fixed-step
// and simulated runs (tests) their own times. Main thread only; frame() never waits for a device
// or a scene load. In a cluster job (RuntimeOptions::sync) frame() also waits for the other ranks:
// the frame state, the scene-load agreement and the swap barrier, each with the job's deadline.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fog/cluster/frame_sync.hpp"
#include "fog/core/result.hpp"
#include "fog/core/time.hpp"
#include "fog/runtime/devices.hpp"
#include "fog/runtime/exhibit.hpp"
#include "fog/runtime/scene_loader.hpp"
#include "fog/runtime/site.hpp"
#include "fog/viewer/films.hpp"
#include "fog/viewer/frame_budget.hpp"
#include "fog/viewer/presenter.hpp"

namespace fog::runtime {

// Late re-projection of each view to a head sample taken just before the swap (docs/runtime.md).
enum class Reprojection {
  kAuto,       // views whose eye follows the head (tracked, mirror) when the late eye moved, while
               // it pays: the measured re-projection of a frame's views costs under a quarter of
               // rendering them (else only one frame in 100 re-projects, to measure again); never
               // on a software rasteriser (llvmpipe compiles the passes for seconds on first use)
  kOn,         // every mono view, every frame (benchmarks)
               // (all modes: never to a late eye more than 10 cm from the planned one)
  kOff,        // never
  kAlternate,  // kAuto on even frames, kOff on odd ones: both figures from one run (demo --stats)
};
const char* to_string(Reprojection mode);

struct RuntimeOptions {
  bool hud = false;  // shown at start (H toggles)
  bool watch_scene = true;
  double watch_interval_s = 1.0;
  double status_interval_s = 10.0;  // a status line in the log this often; 0 = never
  double scene_load_timeout_s = 120.0;
  Reprojection reprojection = Reprojection::kAuto;
  // Frame-deadline point budget: > 0 adapts every view's point budget to hold this frame rate
  // (frame start to the frame's end: the swap and the outputs' writers after it); 0 keeps the renderer's fixed budget
  // (RendererOptions).
  double target_fps = 0;
  // With target_fps 0: hold the presenter's refresh rate where it has one (windows on monitors;
  // Presenter::refresh_hz), else keep the fixed budget. An installation's default (docs/runtime.md).
  bool target_refresh = false;
  viewer::FrameBudgetOptions budget;                  // its target_frame_ms is set from target_fps
  viewer::ModelLoader load_model = load_model_entry;  // tests hand in their own
  // A cluster job (docs/cluster.md); null: one process. Rank 0 (the device rank) takes the devices'
  // input, plans every film, attributes and picks the touches, runs the exhibits and broadcasts the
  // frame state; every other rank takes the plans, touches, keys, model poses, HUD and quit from it
  // and runs the same exhibits on the same input. A scene switch is loaded by every rank and shown
  // on the same frame everywhere; every rank meets the others before the swap. No late
  // re-projection (only rank 0 has the late head samples). Not owned; outlives the runtime.
  cluster::FrameSync* sync = nullptr;
  // The outputs this process presents (indices into installation.outputs); empty: every output.
  // The presenter must be made for scenes::installation_with_outputs(installation, outputs).
  std::vector<size_t> outputs;
};
// The options an installation's `runtime` section gives.
RuntimeOptions runtime_options(const RuntimeConfig& config);
// The view planner's options a site gives: its `viewer` section and the tracking section's
// ownership rules (owner_policy, owner_hysteresis_m, owner_dwell_s).
viewer::ViewPlannerOptions view_planner_options(const Site& site);

// When one frame did what. Times are on the frame's clock: its time t plus the steady time since
// frame() began, so a fixed-step frame drawn late (run_loop's device margin) reads as if it had
// started at t; for live frames this is the steady clock.
struct FrameTiming {
  Time t{};                               // the frame's time (frame() start)
  std::optional<Time> head_stamp;         // arrival of the head sample the views were planned with (P0;
                                          // several viewers: the longest-standing owner's)
  Time predicted_for{};                   // P0 was predicted to this: expected swap + display latency
  std::optional<Time> late_head_stamp;    // arrival of the late sample (P1) the re-projection used
  std::vector<viewer::ViewTiming> views;  // per output view: render start/end, re-projection
  Time swap{};                            // the swap (off-screen: the images done)
  bool reprojected = false;               // at least one view was re-projected
  // Head sample arrival (the late one when re-projected) to the swap, milliseconds.
  std::optional<double> sample_to_swap_ms() const;
};

struct RuntimeStats {
  uint64_t frames = 0;
  std::vector<float> frame_ms;     // CPU time per frame (plan, exhibits, render, present)
  std::vector<float> head_age_ms;  // head sample age per frame (frames with a sample)
  // Head sample to swap per frame with a sample, all, and split by whether the frame was
  // re-projected (kAlternate gives both from one run).
  std::vector<float> sample_to_swap_ms, sample_to_swap_reprojected_ms, sample_to_swap_plain_ms;
  std::vector<float> render_ms;                   // per view rendered: render start to end (GL finished)
  std::vector<float> reproject_ms;                // per view re-projected: its late pass
  std::vector<float> to_swap_ms;                  // per frame: frame start to swap
  std::vector<float> to_end_ms;                   // per frame: frame start to its end, writers after the
                                                  // swap included (what target_fps holds)
  std::vector<uint32_t> point_budget;             // per frame with target_fps: the per-view budget used
  uint64_t touch_events = 0;                      // down/move/up events handed to the exhibits
  uint64_t touches = 0;                           // downs
  uint64_t picks = 0;                             // downs on a model
  std::array<uint64_t, 2> touches_by_side{0, 0};  // downs per Side the runtime attributed them to
  uint64_t scene_loads = 0, scene_load_failures = 0;
  uint64_t reloads_coalesced = 0;  // SIGHUPs folded into another reload
};

// p in 0..100 over `values` (0 when empty).
double percentile(std::vector<float> values, double p);
// Resident set size of this process in kilobytes (Linux /proc/self/status), 0 if unknown.
long rss_kb();

class Runtime {
 public:
  // `site`, `devices` and `presenter` must outlive the runtime.
  Runtime(const Site& site, Devices& devices, viewer::Presenter& presenter, RuntimeOptions options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  // Exhibits run in the order added; add them before the first frame.
  void add_exhibit(std::unique_ptr<Exhibit> exhibit);
  // Loads the installation's first scene before frames start, giving up on SIGTERM or after the
  // scene load timeout (then the error says so).
  Status load_first_scene();
  // One frame at time t. False when the runtime should stop (signal, Esc, a closed window, an
  // exhibit's request_quit). Errors are GL failures.
  Result<bool> frame(Time t);

  const RuntimeStats& stats() const { return stats_; }
  const FrameTiming& last_timing() const { return timing_; }
  const viewer::ViewPlan& plan() const { return plan_; }                 // the first film's
  const std::vector<viewer::ViewPlan>& plans() const { return plans_; }  // every film's, in its S_i
  const std::string& scene_name() const { return scene_name_; }
  size_t scene_index() const { return scene_index_; }
  bool scene_loading() const { return loader_.busy(); }
  // The HUD lines of the last frame (also when the HUD is hidden), for tests and logs.
  const std::vector<std::string>& hud_lines() const { return hud_; }
  // Log lines of the run's figures (fps over `wall_s`, frame time, head age and sample-to-swap
  // p50/p99 — with and without re-projection when the run had both — render and re-projection
  // time per view, touches).
  std::vector<std::string> summary(double wall_s) const;

 private:
  class Context;
  struct ModelState;
  struct Overlay;
  void request_scene(size_t index, const std::string& why);
  Status apply_scene(LoadedScene loaded);
  Status upload_scene();
  void note(const std::string& message, Time t);
  void handle_loader(Time t);
  // The model the ray from `eye` (film `film`'s S_i) through `film_point` enters first; hit_m in R.
  std::optional<size_t> pick(size_t film, const Vec3& eye, const Vec2& film_point, Vec3& hit_m, Vec3& hit_model) const;
  std::vector<viewer::ViewOverlay> overlays(Time t);
  std::optional<Vec3> late_eye(const scenes::OutputConfig& output, Time late_t, std::optional<Time>& asked);
  // The viewer whose sample a side's view of `plan` follows (its owner, the mirrored owner, else
  // the longest-standing owner or the first viewer); -1: none.
  int followed_viewer(const viewer::ViewPlan& plan, Side side) const;
  std::optional<Time> planned_head_stamp() const;
  // The side of film `film` a touch at `film_m` comes from and the viewer (-1: nobody owns a side).
  std::pair<Side, int> attribute_touch(size_t film, const Vec2& film_m) const;
  // This frame's touch events, attributed and picked (device rank / one process).
  std::vector<ExhibitTouch> take_touches(Time t);
  void dispatch_touch(const ExhibitTouch& touch);
  void dispatch_key(viewer::KeyAction key);
  std::vector<viewer::HudViewer> hud_viewers() const;
  void build_hud(Time t, const std::vector<viewer::HudDevice>& devices);
  // Cluster job: what rank 0 sends, and what the others take from it.
  void fill_state(Time t, const std::vector<ExhibitTouch>& touches, const std::vector<viewer::KeyAction>& keys);
  void take_state(std::vector<ExhibitTouch>& touches, std::vector<viewer::KeyAction>& keys);
  void take_models();  // after this rank's exhibits ran
  // Cluster job: starts the load rank 0 asked for, and switches once every rank has it.
  Status agree_on_scene(Time t);
  // Cluster job: a failed sync call. Shows the error on this rank's HUD for one last frame (drawn
  // without the others) and returns it.
  Error cluster_failure(const Error& error, Time t);
  Result<bool> sync_failed(const Error& error, Time t);  // a stopped job ends the loop, else cluster_failure

  const Site& site_;
  Devices& devices_;
  viewer::Presenter& presenter_;
  RuntimeOptions options_;
  scenes::Installation present_inst_;          // what the presenter draws: every output, or options.outputs
  std::vector<viewer::FilmGeometry> films_;    // every film, posed in R
  std::vector<viewer::ViewPlanner> planners_;  // one per film
  std::vector<viewer::ViewPlan> plans_;        // per film, this frame's
  viewer::ViewPlan plan_;                      // plans_[0]
  Devices::Heads heads_;                       // this frame's viewers, in R
  SceneLoader loader_;
  std::vector<std::unique_ptr<Exhibit>> exhibits_;
  std::unique_ptr<Context> context_;
  bool started_ = false;
  Time first_frame_{};
  Time frame_t_{};
  bool hud_visible_ = false;
  bool quit_ = false;

  size_t scene_index_ = 0;
  std::string scene_name_;
  viewer::SceneContent content_;
  std::vector<ModelState> models_;
  bool poses_dirty_ = true;
  FileStamps scene_files_;
  FileStamps failed_files_;
  std::optional<Time> last_watch_;
  std::optional<Time> last_status_;
  std::vector<std::pair<Time, std::string>> messages_;  // shown in the HUD for a while
  std::vector<Overlay> overlays_;
  std::vector<Time> recent_frames_;  // for the HUD's fps
  double fps_ = 0;
  std::vector<uint32_t> live_touches_;  // exhibit ids (exhibit_touch_id)
  // Live touch (film, scanner id) -> side and viewer of its down (two scanners' ids may be equal).
  std::map<std::pair<size_t, uint32_t>, std::pair<Side, int>> touch_owners_;
  std::vector<std::string> hud_;
  double last_frame_ms_ = 0;
  double expected_swap_s_ = 0;     // frame start to swap, low-passed: how far ahead P0 is predicted
  double late_to_swap_s_ = 0;      // late head sample to swap, low-passed: how far ahead P1 is predicted
  double render_frame_ms_ = 0;     // all views of a frame rendered, low-passed (auto re-projection)
  double reproject_frame_ms_ = 0;  // the late pass of a frame that re-projected, low-passed
  bool reprojection_pays() const;
  bool software_gl_ = false;  // the presenter draws with llvmpipe/softpipe: auto never re-projects
  FrameTiming timing_;
  std::optional<viewer::FrameBudget> budget_;     // with target_fps
  std::optional<double> last_sample_to_swap_ms_;  // for the HUD
  bool last_reprojected_ = false;
  RuntimeStats stats_;

  // Cluster job.
  bool leads() const { return !options_.sync || options_.sync->is_device_rank(); }
  cluster::FrameState state_;
  uint32_t asked_generation_ = 0;              // rank 0: the newest scene load asked for
  int32_t asked_index_ = -1;                   // rank 0: its scene
  uint32_t loading_generation_ = 0;            // the load this rank started last
  uint32_t loaded_generation_ = 0;             // ... and finished (loaded or failed)
  uint32_t applied_generation_ = 0;            // switched to (or given up) on every rank
  std::optional<LoadedScene> ready_;           // loaded, waiting for the other ranks
  std::optional<double> next_sync_timeout_s_;  // longer for the frame after a first frame or a switch
  bool models_mismatch_logged_ = false;
};

// The id exhibits see for touch `scanner_id` of film `film`'s scanner on a site of `films` films:
// (scanner_id - 1) * films + film + 1, unique over every film's scanner and, on a single-film site,
// the scanner's own id (docs/exhibit-api.md).
uint32_t exhibit_touch_id(uint32_t scanner_id, size_t film, size_t films);

// Runs frames until the runtime stops or `duration_s` of exhibit time passed. Live (fixed_fps unset):
// frame times are now(). Fixed-step (off-screen videos, tests, examples): frame i is at
// start + i / fixed_fps and is drawn only once that time plus `device_margin_s` has passed, so
// every sample and touch of that time has come through the devices (use DeviceSetup::frame_clock).
struct LoopOptions {
  double duration_s = 0;  // 0 = until stopped (live) ; required > 0 with fixed_fps
  std::optional<double> fixed_fps;
  double device_margin_s = 0.08;
  std::function<void(Time t, double exhibit_s)> before_frame;  // e.g. EmulatedScanner::tick
  std::function<void(Time t, double exhibit_s)> after_frame;   // e.g. statistics
};
struct LoopResult {
  Time start{};
  double wall_s = 0;
  uint64_t frames = 0;
};
// `start`: exhibit time 0 (default now()). Errors are the runtime's frame errors.
Result<LoopResult> run_loop(Runtime& runtime, const LoopOptions& options, std::optional<Time> start = std::nullopt);

}  // namespace fog::runtime
