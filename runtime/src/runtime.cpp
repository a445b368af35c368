#include "fog/runtime/runtime.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <thread>

#include <fmt/format.h>

#include "fog/core/log.hpp"
#include "fog/runtime/signals.hpp"
#include "fog/viewer/hud.hpp"
#include "fog/viewer/placement_check.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {

namespace {
// Hands the heap's free pages back to the system. A scene swap frees hundreds of megabytes that
// the loader thread's allocations had interleaved with long-lived ones; glibc keeps such holes
// mapped, so over a day of swaps the resident size would creep up without any leak (measured:
// +30 MB per 400 s of the demo without this, see docs/runtime.md).
void release_free_memory() {
#if defined(__GLIBC__)
  ::malloc_trim(0);
#endif
}

std::optional<viewer::KeyAction> key_action(const viewer::InputEvent& e) {
  using viewer::Key;
  using viewer::KeyAction;
  if (e.type != viewer::InputEvent::Type::kKey) return std::nullopt;
  switch (e.key) {
    case Key::kLeft:
      return KeyAction::kRotateLeft;
    case Key::kRight:
      return KeyAction::kRotateRight;
    case Key::kUp:
      return KeyAction::kRotateUp;
    case Key::kDown:
      return KeyAction::kRotateDown;
    case Key::kPlus:
      return KeyAction::kScaleUp;
    case Key::kMinus:
      return KeyAction::kScaleDown;
    case Key::kTab:
      return KeyAction::kNextScene;
    case Key::kEscape:
      return KeyAction::kQuit;
    case Key::kCharacter:
      if (e.character == 'r') return KeyAction::kReset;
      if (e.character == 'h') return KeyAction::kToggleHud;
      return std::nullopt;
    default:
      return std::nullopt;
  }
}

// Light text on a dark translucent box, sized for a view image `view_height_px` tall.
viewer::Image caption_image(const std::string& text, int view_height_px) {
  const int scale = std::max(1, view_height_px / 300);
  const auto size = viewer::text_size_px(text, scale);
  const int pad = 4 * scale;
  viewer::Image im{size[0] + 2 * pad, size[1] + 2 * pad, {}};
  im.rgba.resize(static_cast<size_t>(im.width) * im.height * 4);
  for (size_t i = 0; i < im.rgba.size(); i += 4) {
    im.rgba[i] = im.rgba[i + 1] = im.rgba[i + 2] = 16;
    im.rgba[i + 3] = 200;
  }
  viewer::draw_text(im, pad, pad, text, {250, 240, 200, 255}, scale);
  return im;
}

// The ray eye + s * dir against an axis-aligned box: the entry parameter, if it enters ahead.
std::optional<double> ray_box(const Vec3& eye, const Vec3& dir, const Vec3& lo, const Vec3& hi) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-12) {
      if (eye[a] < lo[a] || eye[a] > hi[a]) return std::nullopt;
      continue;
    }
    double n = (lo[a] - eye[a]) / dir[a], f = (hi[a] - eye[a]) / dir[a];
    if (n > f) std::swap(n, f);
    t0 = std::max(t0, n);
    t1 = std::min(t1, f);
    if (t0 > t1) return std::nullopt;
  }
  return t0;
}

constexpr double kMessageShowS = 15.0;
constexpr size_t kMaxFrameSamples = 1 << 20;  // per-frame figures kept for percentiles
constexpr size_t kMaxOverlays = 64;           // an exhibit that never clears cannot grow this
// A late eye closer than this to the planned one is not worth a re-projection pass (auto).
constexpr double kMinLateMoveM = 1e-4;
// A late eye further than this from the planned one is not re-projected to (disocclusions grow
// with the move; the geometric tests cover moves of a few centimetres).
constexpr double kMaxLateMoveM = 0.10;
// A visitor whose eye is this far from the film reaches it with an outstretched arm (touch
// attribution; an adult's reach, shoulder to fingertip, plus a little lean).
constexpr double kArmReachM = 0.8;
// Auto re-projection runs while its late pass costs less than this part of rendering the views.
constexpr double kReprojectionPaysFraction = 0.25;

Side opposite(Side side) { return side == Side::kFront ? Side::kBack : Side::kFront; }

// A running estimate: the first value as it is, then 80 % of the old estimate and 20 % of the new.
void low_pass(double& state, double value) { state = state == 0 ? value : 0.8 * state + 0.2 * value; }
}  // namespace

viewer::ViewPlannerOptions view_planner_options(const Site& site) {
  viewer::ViewPlannerOptions o;
  o.viewer = site.installation.viewer;
  if (site.tracking) {
    // The tracking reader accepts only the policy names, so an unknown one cannot get here.
    o.owner_policy = viewer::owner_policy_from_string(site.tracking->owner_policy).value_or(o.owner_policy);
    o.owner_hysteresis_m = site.tracking->owner_hysteresis_m;
    o.owner_dwell_s = site.tracking->owner_dwell_s;
  }
  return o;
}

double percentile(std::vector<float> values, double p) {
  if (values.empty()) return 0;
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(std::floor(p / 100.0 * double(values.size()))));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

long rss_kb() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::strtol(line.c_str() + 6, nullptr, 10);
  }
  return 0;
}

const char* to_string(Reprojection mode) {
  switch (mode) {
    case Reprojection::kAuto:
      return "auto";
    case Reprojection::kOn:
      return "on";
    case Reprojection::kOff:
      return "off";
    case Reprojection::kAlternate:
      return "alternate";
  }
  return "?";
}

std::optional<double> FrameTiming::sample_to_swap_ms() const {
  const auto stamp = reprojected && late_head_stamp ? late_head_stamp : head_stamp;
  if (!stamp) return std::nullopt;
  return to_seconds(swap - *stamp) * 1e3;
}

RuntimeOptions runtime_options(const RuntimeConfig& c) {
  RuntimeOptions o;
  o.reprojection = c.reprojection == "on"    ? Reprojection::kOn
                   : c.reprojection == "off" ? Reprojection::kOff
                                             : Reprojection::kAuto;
  o.hud = c.hud;
  o.watch_scene = c.watch_scene;
  o.watch_interval_s = c.watch_interval_s;
  o.status_interval_s = c.status_interval_s;
  o.scene_load_timeout_s = c.scene_load_timeout_s;
  o.target_fps = c.target_fps;
  o.target_refresh = c.target_refresh;
  return o;
}

struct Runtime::ModelState {
  std::string name;
  Eigen::Affine3d scene_pose = Eigen::Affine3d::Identity();
  Eigen::Affine3d pose = Eigen::Affine3d::Identity();
  bool visible = true;
  scenes::Bounds bounds;
};

struct Runtime::Overlay {
  std::string tag;
  std::optional<Side> side;  // nullopt: both
  viewer::Image image;
  ViewPosition position{0, 0};
  std::optional<Vec3> anchor_m;
  std::optional<Time> until;
};

// The ExhibitContext the exhibits get: a thin window onto the runtime's state.
class Runtime::Context final : public ExhibitContext {
 public:
  explicit Context(Runtime& r) : r_(r) {}
  size_t model_count() const override { return r_.models_.size(); }
  const std::string& model_name(size_t i) const override { return at(i).name; }
  std::optional<size_t> find_model(std::string_view name) const override {
    for (size_t i = 0; i < r_.models_.size(); ++i) {
      if (r_.models_[i].name == name) return i;
    }
    return std::nullopt;
  }
  scenes::Bounds model_bounds(size_t i) const override { return at(i).bounds; }
  Eigen::Affine3d model_pose(size_t i) const override { return at(i).pose; }
  Eigen::Affine3d model_scene_pose(size_t i) const override { return at(i).scene_pose; }
  size_t film_count() const override { return r_.films_.size(); }
  Isometry3 film_to_room(size_t film) const override {
    return film < r_.films_.size() ? r_.films_[film].T_R_from_S : Isometry3::Identity();
  }
  void set_model_pose(size_t i, const Eigen::Affine3d& pose) override {
    if (i < r_.models_.size()) {
      r_.models_[i].pose = pose;
      r_.poses_dirty_ = true;
    }
  }
  bool model_visible(size_t i) const override { return at(i).visible; }
  void set_model_visible(size_t i, bool visible) override {
    if (i < r_.models_.size()) {
      r_.models_[i].visible = visible;
      r_.poses_dirty_ = true;
    }
  }
  Result<size_t> add_model(std::string name, std::shared_ptr<const scenes::Model> model,
                           const Eigen::Affine3d& pose) override {
    if (!model) return Error("add_model " + name + ": no model data");
    viewer::SceneModel m;
    m.name = name;
    m.model = model;
    m.model_to_screen = pose;
    r_.content_.models.push_back(m);
    r_.models_.push_back({std::move(name), pose, pose, true, model->bounds});
    if (Status s = r_.upload_scene(); !s) {
      r_.content_.models.pop_back();
      r_.models_.pop_back();
      return s.error();
    }
    return r_.models_.size() - 1;
  }
  Status replace_model(size_t i, std::shared_ptr<const scenes::Model> data) override {
    if (i >= r_.models_.size() || !data) return Error("replace_model: no model " + std::to_string(i));
    auto old = r_.content_.models[i].model;
    r_.content_.models[i].model = data;
    if (Status s = r_.upload_scene(); !s) {
      r_.content_.models[i].model = old;
      return s;
    }
    r_.models_[i].bounds = data->bounds;
    return {};
  }
  size_t scene_count() const override { return r_.site_.installation.scenes.size(); }
  size_t scene_index() const override { return r_.scene_index_; }
  const std::string& scene_name() const override { return r_.scene_name_; }
  void switch_scene(size_t index, std::string why) override { r_.request_scene(index, why); }
  void show_text(Side side, std::string text, ViewPosition position, double seconds, std::string tag) override {
    add({std::move(tag), side, caption(text), position, std::nullopt, until(seconds)});
  }
  void show_text_at(const Vec3& point_m, std::string text, std::optional<Side> side, double seconds,
                    std::string tag) override {
    add({std::move(tag), side, caption(text), {0, 0}, point_m, until(seconds)});
  }
  void show_image(Side side, viewer::Image image, ViewPosition position, double seconds, std::string tag) override {
    add({std::move(tag), side, std::move(image), position, std::nullopt, until(seconds)});
  }
  void clear_overlays(std::string_view tag) override {
    auto& o = r_.overlays_;
    o.erase(std::remove_if(o.begin(), o.end(), [&](const Overlay& x) { return tag.empty() || x.tag == tag; }), o.end());
  }
  bool hud_visible() const override { return r_.hud_visible_; }
  void set_hud_visible(bool visible) override { r_.hud_visible_ = visible; }
  void note(std::string message) override {
    log().info("exhibit: {}", message);
    r_.note(message, r_.frame_t_);
  }
  void request_quit() override { r_.quit_ = true; }
  Time now() const override { return r_.frame_t_; }

 private:
  const ModelState& at(size_t i) const {
    static const ModelState kNone;
    return i < r_.models_.size() ? r_.models_[i] : kNone;
  }
  // Text is drawn into an image once, when shown, not every frame; sized for the tallest output.
  viewer::Image caption(const std::string& text) const {
    int view_h = 0;
    for (const auto& o : r_.site_.installation.outputs) view_h = std::max(view_h, o.size_px[1]);
    return caption_image(text, view_h);
  }
  std::optional<Time> until(double seconds) const {
    if (seconds <= 0) return std::nullopt;
    return r_.frame_t_ + from_seconds(seconds);
  }
  void add(Overlay o) {
    auto& list = r_.overlays_;
    // A tagged overlay replaces the one with the same tag on the same side.
    if (!o.tag.empty()) {
      list.erase(std::remove_if(list.begin(), list.end(),
                                [&](const Overlay& x) { return x.tag == o.tag && x.side == o.side; }),
                 list.end());
    }
    if (list.size() >= kMaxOverlays) list.erase(list.begin());
    list.push_back(std::move(o));
  }
  Runtime& r_;
};

Runtime::Runtime(const Site& site, Devices& devices, viewer::Presenter& presenter, RuntimeOptions options)
    : site_(site),
      devices_(devices),
      presenter_(presenter),
      options_(std::move(options)),
      present_inst_(options_.outputs.empty() ? site.installation
                                             : scenes::installation_with_outputs(site.installation, options_.outputs)),
      films_(viewer::film_geometry(site.installation)),
      loader_(options_.scene_load_timeout_s, options_.load_model, site.installation.asset_paths,
              site.installation.screen_height_m),
      context_(std::make_unique<Context>(*this)) {
  hud_visible_ = options_.hud;
  // Software rasterisers: the late pass costs a quarter to half of a render there, and its first
  // use compiles the passes for seconds (measured: 5-18 s under load), so `auto` never tries it.
  const std::string gl = presenter_.describe();
  software_gl_ = gl.find("llvmpipe") != std::string::npos || gl.find("softpipe") != std::string::npos;
  if (options_.target_fps <= 0 && options_.target_refresh) {
    if (const auto hz = presenter_.refresh_hz()) {
      options_.target_fps = *hz;
      log().info("runtime: frame deadline at the outputs' refresh rate, {:.0f} Hz", *hz);
    }
  }
  if (options_.target_fps > 0) {
    auto bo = options_.budget;
    bo.target_frame_ms = 1e3 / options_.target_fps;
    budget_.emplace(bo);
  }
  for (size_t f = 0; f < films_.size(); ++f) {
    planners_.emplace_back(view_planner_options(site));
    plans_.push_back(viewer::ViewPlanner::plan_static(view_planner_options(site), std::nullopt));
  }
  plan_ = plans_.front();
  if (options_.sync) {
    // The other ranks have no late head sample: re-projecting on rank 0 alone would show its
    // outputs another frame than theirs.
    options_.reprojection = Reprojection::kOff;
    // A rank's first frame compiles its shaders and uploads the scene: the others wait that long.
    next_sync_timeout_s_ = options_.scene_load_timeout_s;
  }
}

Runtime::~Runtime() = default;

void Runtime::add_exhibit(std::unique_ptr<Exhibit> exhibit) {
  if (exhibit) exhibits_.push_back(std::move(exhibit));
}

Status Runtime::load_first_scene() {
  const auto& list = site_.installation.scenes;
  if (list.empty()) return Error(site_.installation.file.string() + ": scene: the installation has no scene");
  if (!loader_.request(list.front(), 0, "start")) return Error("scene: the loader is busy");
  auto done = loader_.wait([] { return !stop_requested(); });
  if (!done) return Error("scene: stopped while loading " + list.front().string());
  if (!done->result) return done->result.error();
  return apply_scene(std::move(*done->result));
}

Status Runtime::upload_scene() {
  if (Status s = presenter_.set_scene(content_); !s) return s;
  poses_dirty_ = true;
  return {};
}

Status Runtime::apply_scene(LoadedScene loaded) {
  if (Status s = presenter_.set_scene(loaded.content); !s) return s;
  content_ = std::move(loaded.content);
  models_.clear();
  for (const auto& m : content_.models) {
    models_.push_back({m.name, m.model_to_screen, m.model_to_screen, m.visible, m.model->bounds});
  }
  poses_dirty_ = true;
  overlays_.clear();
  live_touches_.clear();
  touch_owners_.clear();  // a touch still down is attributed again by its next event
  scene_index_ = loaded.index;
  scene_name_ = loaded.scene.name;
  scene_files_ = loaded.files;
  failed_files_.clear();
  ++stats_.scene_loads;
  log().info("scene: showing \"{}\" ({}, {} models) at frame {}", scene_name_, loaded.scene.file.string(),
             content_.models.size(), stats_.frames);
  // Once per model and load: placement problems go to the log (loader warnings were logged with
  // their files while loading) and both to the HUD.
  for (const auto& w : viewer::placement_warnings(content_, site_.installation)) {
    log().warn("scene: {}", w);
    note(w, frame_t_);
  }
  for (const auto& w : viewer::model_load_warnings(content_)) note(w, frame_t_);
  for (auto& e : exhibits_) e->on_scene(*context_);
  return {};
}

void Runtime::request_scene(size_t index, const std::string& why) {
  const auto& list = site_.installation.scenes;
  if (list.empty()) return;
  index %= list.size();
  if (options_.sync) {
    // Rank 0 decides (the others' exhibits ask the same and are not heard); every rank loads it.
    if (!leads()) return;
    if (asked_generation_ > applied_generation_) {
      log().info("scene: {} asked for {} while a cluster-wide load is running: dropped", why, list[index].string());
      return;
    }
    ++asked_generation_;
    asked_index_ = static_cast<int32_t>(index);
    log().info("scene: loading {} on every rank ({}, load {})", list[index].string(), why, asked_generation_);
    return;
  }
  if (loader_.request(list[index], index, why)) {
    log().info("scene: loading {} ({})", list[index].string(), why);
  } else if (loader_.busy()) {
    log().info("scene: {} asked for {} while a load is running: dropped (the running load goes on)", why,
               list[index].string());
  }
}

void Runtime::note(const std::string& message, Time t) {
  messages_.emplace_back(t, message);
  if (messages_.size() > 4) messages_.erase(messages_.begin());
}

void Runtime::handle_loader(Time t) {
  auto done = loader_.poll();
  if (!done) return;
  if (done->result.ok()) {
    auto files = done->result->files;
    if (Status s = apply_scene(std::move(*done->result)); !s) {
      ++stats_.scene_load_failures;
      failed_files_ = files;
      log().error("scene: cannot show the new scene ({}): {}; keeping \"{}\"", done->why, s.error().message,
                  scene_name_);
      note("scene not shown: " + s.error().message, t);
    }
  } else {
    ++stats_.scene_load_failures;
    // Remember the broken files so they are tried again only once they change again.
    failed_files_ = restamp(scene_files_);
    log().error("scene: reload failed ({}): {}; keeping \"{}\"", done->why, done->result.error().message, scene_name_);
    note(done->abandoned ? "scene load hung, kept the old scene" : "reload failed, kept the old scene", t);
  }
  done.reset();
  release_free_memory();
}

std::optional<size_t> Runtime::pick(size_t film, const Vec3& eye_s, const Vec2& film_point, Vec3& hit_m,
                                    Vec3& hit_model) const {
  // In R: the eye and the finger of film `film`'s S_i moved into the room, where the models are.
  const Isometry3 T = film < films_.size() ? films_[film].T_R_from_S : Isometry3::Identity();
  const Vec3 eye = T * eye_s;
  const Vec3 target = T * Vec3(film_point.x(), film_point.y(), 0.0);
  std::optional<size_t> best;
  double best_t = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < models_.size(); ++i) {
    const auto& m = models_[i];
    if (!m.visible || m.bounds.empty()) continue;
    const Eigen::Affine3d inv = m.pose.inverse();
    const Vec3 e = inv * eye;
    const Vec3 d = inv.linear() * (target - eye);  // s = 1 at the film
    const Vec3 lo(m.bounds.min[0], m.bounds.min[1], m.bounds.min[2]);
    const Vec3 hi(m.bounds.max[0], m.bounds.max[1], m.bounds.max[2]);
    const bool inside = (e.array() >= lo.array()).all() && (e.array() <= hi.array()).all();
    if (inside) continue;  // a room around the viewer is never picked
    const auto s = ray_box(e, d, lo, hi);
    if (s && *s < best_t) {
      best_t = *s;
      best = i;
      hit_model = e + d * *s;
      hit_m = eye + (target - eye) * *s;
    }
  }
  return best;
}

bool Runtime::reprojection_pays() const {
  // Re-projection moves the image's head sample from before the views were rendered to after:
  // worth it while it costs a small part of what it hides (and of the frame rate).
  if (reproject_frame_ms_ == 0 || render_frame_ms_ == 0) return true;  // not measured yet
  return reproject_frame_ms_ < kReprojectionPaysFraction * render_frame_ms_;
}

int Runtime::followed_viewer(const viewer::ViewPlan& plan, Side side) const {
  const auto& view = plan.view(side);
  if (view.source == viewer::EyeSource::kMirror) return plan.view(opposite(side)).owner;
  if (view.owner >= 0) return view.owner;
  // A view that follows nobody: the longest-standing owner's, else the first viewer's sample.
  if (plan.tracked_side) return plan.view(*plan.tracked_side).owner;
  return heads_.viewers.empty() ? -1 : heads_.viewers.front().id;
}

std::optional<Time> Runtime::planned_head_stamp() const {
  const int id = plan_.tracked_side ? plan_.view(*plan_.tracked_side).owner : -1;
  if (const auto* v = heads_.find(id)) return v->stamp;
  if (!heads_.viewers.empty()) return heads_.viewers.front().stamp;
  return std::nullopt;
}

std::optional<Vec3> Runtime::late_eye(const scenes::OutputConfig& output, Time late_t, std::optional<Time>& asked) {
  const size_t film = output.film_index < plans_.size() ? output.film_index : 0;
  const auto& plan = plans_[film];
  const auto& planned = plan.view(output.view);
  const bool follows_head =
      planned.source == viewer::EyeSource::kTracked || planned.source == viewer::EyeSource::kMirror;
  if (options_.reprojection != Reprojection::kOn && !follows_head) return std::nullopt;
  // The late sample is the one of the viewer this view follows (its owner, or the mirrored one).
  const int id = followed_viewer(plan, output.view);
  const auto* p0 = heads_.find(id);
  if (!p0) return options_.reprojection == Reprojection::kOn ? std::optional<Vec3>(planned.eye_m) : std::nullopt;
  if (!asked) asked = late_t;
  const Time display = late_t + from_seconds(late_to_swap_s_ + output.display_latency_ms * 1e-3);
  const auto p1 = devices_.head_late(late_t, display, id);
  if (!p1) return options_.reprojection == Reprojection::kOn ? std::optional<Vec3>(planned.eye_m) : std::nullopt;
  // The plan's eye moved as the head moved between the two predictions (mirrored through the
  // film for the mirror view), kept on its side of the film as the planner keeps it.
  // The move in the film's S_i (the samples are in R; one film: R = S).
  const Vec3 move_r = p1->eye_m - p0->eye_m;
  Vec3 delta = follows_head ? Vec3(films_.size() > 1 ? Vec3(films_[film].T_S_from_R().linear() * move_r) : move_r)
                            : Vec3::Zero();
  if (planned.source == viewer::EyeSource::kMirror) delta.z() = -delta.z();
  if (options_.reprojection != Reprojection::kOn && delta.norm() < kMinLateMoveM) return std::nullopt;
  // A frame that took long (a first frame compiling shaders, a fixed-step frame behind its time)
  // may see the head far from P0: re-projection is for centimetres, not for a walk.
  if (delta.norm() > kMaxLateMoveM) return std::nullopt;
  Vec3 eye = planned.eye_m + delta;
  const double side = output.view == Side::kFront ? 1.0 : -1.0;
  const double min_z = std::min(std::abs(planned.eye_m.z()), site_.installation.viewer.crossing_zone_m);
  if (side * eye.z() < min_z) eye.z() = side * min_z;
  timing_.late_head_stamp = p1->stamp;
  return eye;
}

std::pair<Side, int> Runtime::attribute_touch(size_t film, const Vec2& film_m) const {
  // Whose hand: with both sides owned, the owner whose hand is likeliest at the touch point. The
  // scanner's plane is parallel to the film and cannot tell which face an arm came through, so the
  // owners' heads decide: a visitor within an arm's reach of the film touches near where they
  // stand along it (their eye projected onto the film), and one farther away would have to lean
  // in by the rest. With one owner, that owner's side; with none, the scan plane's side.
  const auto& plan = plans_[film < plans_.size() ? film : 0];
  std::optional<Side> best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (Side side : {Side::kFront, Side::kBack}) {
    const int owner = plan.view(side).owner;
    if (owner < 0) continue;
    const auto* v = heads_.find(owner);
    const Vec3 eye =
        v ? (films_.size() > 1 ? viewer::eye_in_film(films_[film], v->eye_m).eye_m : v->eye_m) : plan.view(side).eye_m;
    const double cost = (Vec2(eye.x(), eye.y()) - film_m).norm() + std::max(0.0, std::abs(eye.z()) - kArmReachM);
    if (cost < best_cost) {
      best_cost = cost;
      best = side;
    }
  }
  if (!best) return {plan.tracked_side.value_or(devices_.default_touch_side(film)), -1};
  return {*best, plan.view(*best).owner};
}

uint32_t exhibit_touch_id(uint32_t scanner_id, size_t film, size_t films) {
  // Film f's ids are f + 1 modulo the film count: unique over the films (each scanner counts from
  // 1), and the scanner's own id on a single-film site.
  const auto n = static_cast<uint32_t>(std::max<size_t>(films, 1));
  return (scanner_id - 1) * n + static_cast<uint32_t>(film) + 1;
}

std::vector<ExhibitTouch> Runtime::take_touches(Time t) {
  // A touch keeps the side (and viewer) of its down until its up: a drag goes on with the eye of
  // the side it started from, while the other side's visitor touches with theirs. Each event is
  // on the film whose scanner saw it, attributed and picked with that film's plan and pose.
  std::vector<ExhibitTouch> out;
  for (const auto& [event_film, e] : devices_.touches_until(t)) {
    ExhibitTouch touch;
    switch (e.type) {
      case touch::TouchEventType::kDown:
        touch.phase = viewer::TouchPhase::kDown;
        break;
      case touch::TouchEventType::kMove:
        touch.phase = viewer::TouchPhase::kMove;
        break;
      case touch::TouchEventType::kUp:
        touch.phase = viewer::TouchPhase::kUp;
        break;
      default:
        continue;  // bodies walking through never touch
    }
    if (event_film >= plans_.size()) continue;  // a scanner of a film this site does not have
    const size_t film = event_film;
    touch.id = exhibit_touch_id(e.id, film, plans_.size());
    touch.film = film;
    touch.position_m = e.position_m;
    const std::pair<size_t, uint32_t> key{film, e.id};
    auto owner = touch_owners_.find(key);
    if (owner == touch_owners_.end()) owner = touch_owners_.emplace(key, attribute_touch(film, e.position_m)).first;
    touch.side = owner->second.first;
    touch.viewer = owner->second.second;
    touch.eye_m = plans_[film].view(touch.side).eye_m;
    touch.stamp = e.event_stamp;
    touch.model = pick(film, touch.eye_m, touch.position_m, touch.hit_m, touch.hit_model);
    if (touch.phase == viewer::TouchPhase::kUp) touch_owners_.erase(key);
    out.push_back(touch);
  }
  return out;
}

void Runtime::dispatch_touch(const ExhibitTouch& touch) {
  ++stats_.touch_events;
  if (touch.phase == viewer::TouchPhase::kDown) {
    ++stats_.touches;
    ++stats_.touches_by_side[static_cast<size_t>(touch.side)];
    if (touch.model) ++stats_.picks;
    live_touches_.push_back(touch.id);
    log().debug("touch {} down at ({:.3f}, {:.3f}) from the {}{}: {}", touch.id, touch.position_m.x(),
                touch.position_m.y(), to_string(touch.side),
                touch.viewer >= 0 ? fmt::format(" (viewer {})", touch.viewer) : "",
                touch.model && *touch.model < models_.size() ? "picked " + models_[*touch.model].name : "on fog");
  } else if (touch.phase == viewer::TouchPhase::kUp) {
    live_touches_.erase(std::remove(live_touches_.begin(), live_touches_.end(), touch.id), live_touches_.end());
  }
  for (auto& x : exhibits_) {
    if (x->on_touch(*context_, touch)) break;
  }
}

void Runtime::dispatch_key(viewer::KeyAction key) {
  const Side key_side = plan_.tracked_side.value_or(Side::kFront);
  for (auto& x : exhibits_) {
    if (x->on_key(*context_, key, key_side)) break;
  }
}

std::vector<viewer::HudViewer> Runtime::hud_viewers() const {
  std::vector<viewer::HudViewer> out;
  for (const auto& v : heads_.viewers) {
    viewer::HudViewer h;
    h.id = v.id;
    h.eye_m = v.eye_m;
    h.side = side_of_z(v.eye_m.z());
    for (Side side : {Side::kFront, Side::kBack}) {
      if (plan_.view(side).owner != v.id) continue;
      h.side = side;
      h.owner = true;
    }
    h.age_ms = std::max(0.0, to_seconds(frame_t_ - v.stamp) * 1e3);
    out.push_back(h);
  }
  return out;
}

std::vector<viewer::ViewOverlay> Runtime::overlays(Time t) {
  overlays_.erase(
      std::remove_if(overlays_.begin(), overlays_.end(), [&](const Overlay& o) { return o.until && t >= *o.until; }),
      overlays_.end());
  std::vector<viewer::ViewOverlay> out;
  for (const auto& o : overlays_) {
    for (Side side : {Side::kFront, Side::kBack}) {
      if (o.side && *o.side != side) continue;
      viewer::ViewOverlay v;
      v.side = side;
      v.image = o.image;
      v.position = o.position;
      if (o.anchor_m) v.anchor_m = *o.anchor_m;
      out.push_back(std::move(v));
    }
  }
  return out;
}

void Runtime::build_hud(Time t, const std::vector<viewer::HudDevice>& devices) {
  while (!messages_.empty() && to_seconds(t - messages_.front().first) > kMessageShowS) {
    messages_.erase(messages_.begin());
  }
  viewer::HudInfo info;
  info.title = site_.installation.name;
  info.scene = scene_name_;
  info.fps = fps_;
  info.frame_time_ms = last_frame_ms_;
  if (heads_.age_s) info.head_age_ms = *heads_.age_s * 1e3;
  info.sample_to_swap_ms = last_sample_to_swap_ms_;
  info.reprojected = last_reprojected_;
  if (auto a = devices_.touch_age_s(t)) info.touch_age_ms = *a * 1e3;
  info.devices = devices;
  if (options_.sync) {
    viewer::HudDevice d;
    d.name = "cluster";
    d.ok = true;
    d.status = fmt::format("{} ranks in step", options_.sync->size());
    info.devices.push_back(d);
  }
  for (Side s : {Side::kFront, Side::kBack}) {
    info.eyes[static_cast<size_t>(s)] = plan_.view(s).eye_m;
    info.eye_sources[static_cast<size_t>(s)] = viewer::to_string(plan_.view(s).source);
  }
  info.active_side = plan_.tracked_side;
  if (devices_.several_viewers()) info.viewers = hud_viewers();
  info.live_touches = static_cast<int>(live_touches_.size());
  for (const auto& [when, m] : messages_) info.messages.push_back(m);
  hud_ = viewer::hud_lines(info);
}

namespace {
cluster::PlanView to_state(const viewer::PlannedView& v) {
  return {v.eye_m, v.intensity, v.ipd_m, static_cast<uint8_t>(v.source), v.easing, v.owner};
}
viewer::PlannedView from_state(const cluster::PlanView& v) {
  viewer::PlannedView p;
  p.eye_m = v.eye_m;
  p.intensity = v.intensity;
  p.ipd_m = v.ipd_m;
  p.source = static_cast<viewer::EyeSource>(v.source);
  p.easing = v.easing;
  p.owner = v.owner;
  return p;
}
}  // namespace

void Runtime::fill_state(Time t, const std::vector<ExhibitTouch>& touches, const std::vector<viewer::KeyAction>& keys) {
  cluster::FrameState& s = state_;
  s = cluster::FrameState{};
  s.frame = stats_.frames;
  s.time_s = to_seconds(t - first_frame_);
  for (const auto& v : heads_.viewers) s.viewers.push_back({v.id, v.eye_m, v.ipd_m});
  for (const auto& plan : plans_) {
    cluster::FilmPlan p;
    p.tracked_side = plan.tracked_side ? static_cast<uint8_t>(*plan.tracked_side) : 2;
    for (Side side : {Side::kFront, Side::kBack}) p.views[static_cast<size_t>(side)] = to_state(plan.view(side));
    s.plans.push_back(p);
  }
  const auto& outputs = site_.installation.outputs;
  for (size_t i = 0; i < outputs.size(); ++i) {
    const auto& planned =
        plans_[outputs[i].film_index < plans_.size() ? outputs[i].film_index : 0].view(outputs[i].view);
    s.views.push_back({static_cast<uint32_t>(i), planned.eye_m, planned.intensity, planned.ipd_m});
  }
  for (const auto& m : models_) {
    cluster::ModelPose p;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) p.affine[size_t(r * 4 + c)] = m.pose.matrix()(r, c);
    }
    p.visible = m.visible;
    s.models.push_back(p);
  }
  s.scene_index = static_cast<int32_t>(scene_index_);
  for (const auto& e : touches) {
    cluster::TouchState ts;
    ts.id = static_cast<int32_t>(e.id);
    ts.film = static_cast<uint32_t>(e.film);
    ts.side = e.side;
    ts.position_m = e.position_m;
    ts.viewer_id = e.viewer;
    ts.phase = static_cast<uint8_t>(e.phase);
    ts.eye_m = e.eye_m;
    ts.stamp_s = to_seconds(e.stamp - first_frame_);
    ts.model = e.model ? static_cast<int32_t>(*e.model) : -1;
    ts.hit_m = e.hit_m;
    ts.hit_model = e.hit_model;
    s.touches.push_back(ts);
  }
  for (auto k : keys) s.keys.push_back(static_cast<uint8_t>(k));
  s.load_scene_index = asked_index_;
  s.load_generation = asked_generation_;
  s.hud_visible = hud_visible_;
  for (const auto& line : hud_) {
    if (s.hud.size() == cluster::kMaxHudLines) break;
    s.hud.push_back(line.substr(0, cluster::kMaxHudLineBytes));
  }
  s.quit = stop_requested() || quit_ || presenter_.closed();
}

void Runtime::take_state(std::vector<ExhibitTouch>& touches, std::vector<viewer::KeyAction>& keys) {
  const cluster::FrameState& s = state_;
  // Rank 0's exhibit time on this rank's clock: every rank's exhibits see the same times.
  frame_t_ = first_frame_ + from_seconds(s.time_s);
  heads_.viewers.clear();
  for (const auto& v : s.viewers) {
    viewer::ViewerSample sample;
    sample.id = v.id;
    sample.eye_m = v.eye_m;
    sample.ipd_m = v.ipd_m;
    sample.stamp = frame_t_;
    heads_.viewers.push_back(sample);
  }
  for (size_t f = 0; f < plans_.size() && f < s.plans.size(); ++f) {
    auto& plan = plans_[f];
    plan.time = frame_t_;
    plan.tracked_side =
        s.plans[f].tracked_side < 2 ? std::optional<Side>(static_cast<Side>(s.plans[f].tracked_side)) : std::nullopt;
    for (Side side : {Side::kFront, Side::kBack})
      plan.view(side) = from_state(s.plans[f].views[static_cast<size_t>(side)]);
  }
  plan_ = plans_.front();
  touches.clear();
  for (const auto& ts : s.touches) {
    ExhibitTouch e;
    e.id = static_cast<uint32_t>(ts.id);
    e.phase = static_cast<viewer::TouchPhase>(ts.phase);
    e.film = ts.film;
    e.position_m = ts.position_m;
    e.side = ts.side;
    e.viewer = ts.viewer_id;
    e.eye_m = ts.eye_m;
    e.stamp = first_frame_ + from_seconds(ts.stamp_s);
    if (ts.model >= 0) e.model = static_cast<size_t>(ts.model);
    e.hit_m = ts.hit_m;
    e.hit_model = ts.hit_model;
    touches.push_back(e);
  }
  keys.clear();
  for (uint8_t k : s.keys) keys.push_back(static_cast<viewer::KeyAction>(k));
  hud_visible_ = s.hud_visible;
  hud_ = s.hud;
}

void Runtime::take_models() {
  const cluster::FrameState& s = state_;
  // Rank 0's model poses after its exhibits are the truth; this rank's exhibits, run on the same
  // input (and seeing the same poses before they ran), should agree.
  if (s.models.size() == models_.size()) {
    for (size_t i = 0; i < models_.size(); ++i) {
      Eigen::Affine3d pose = Eigen::Affine3d::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) pose.matrix()(r, c) = s.models[i].affine[size_t(r * 4 + c)];
      }
      if (pose.matrix() != models_[i].pose.matrix() || models_[i].visible != s.models[i].visible) {
        models_[i].pose = pose;
        models_[i].visible = s.models[i].visible;
        poses_dirty_ = true;
      }
    }
  } else if (!models_mismatch_logged_) {
    models_mismatch_logged_ = true;
    log().warn(
        "cluster: rank 0's frame state has {} models, this rank's scene {}: model poses not taken (an "
        "exhibit adds models on one rank only?)",
        s.models.size(), models_.size());
  }
}

Status Runtime::agree_on_scene(Time t) {
  const auto& list = site_.installation.scenes;
  const uint32_t generation = state_.load_generation;
  if (generation <= applied_generation_) return {};
  // A new load asked for by rank 0: every rank starts it once.
  if (generation > loading_generation_ && !loader_.busy() && state_.load_scene_index >= 0 && !list.empty()) {
    const size_t index = size_t(state_.load_scene_index) % list.size();
    if (loader_.request(list[index], index, "cluster load " + std::to_string(generation))) {
      loading_generation_ = generation;
      ready_.reset();
    }
  }
  auto take = [&](std::optional<SceneLoader::Done> done) {
    if (!done) return;
    if (done->result.ok()) {
      ready_ = std::move(*done->result);
    } else {
      log().error("scene: cluster load {} failed on this rank: {}", loading_generation_, done->result.error().message);
      ready_.reset();
    }
    loaded_generation_ = loading_generation_;
    release_free_memory();
  };
  take(loader_.poll());
  // Collective: every rank calls these on the same frames (the state and applied_generation_ are
  // the same everywhere).
  auto everyone_done = options_.sync->all_loaded(loaded_generation_);
  if (!everyone_done) return everyone_done.error();
  if (*everyone_done < generation) return {};
  // Only a replay gets here before its own load is done (a job's answer counts this rank too).
  if (loaded_generation_ < generation && loading_generation_ == generation) {
    take(loader_.wait([] { return !stop_requested(); }));
  }
  const bool mine_ok = ready_.has_value() && loaded_generation_ == generation;
  auto everyone_ok = options_.sync->all_loaded(mine_ok ? generation : generation - 1);
  if (!everyone_ok) return everyone_ok.error();
  applied_generation_ = generation;
  if (*everyone_ok < generation) {
    ++stats_.scene_load_failures;
    log().error("scene: cluster load {} failed on at least one rank: every rank keeps \"{}\"", generation, scene_name_);
    note("scene load failed on a rank, kept the old scene", t);
    // As alone: the broken files are tried again only once they change again.
    failed_files_ = restamp(scene_files_);
    ready_.reset();
    return {};
  }
  auto files = ready_->files;
  if (Status s = apply_scene(std::move(*ready_)); !s) {
    ++stats_.scene_load_failures;
    failed_files_ = files;
    log().error("scene: cannot show the new scene on this rank: {}; keeping \"{}\"", s.error().message, scene_name_);
  }
  ready_.reset();
  // This frame uploads the new scene on every rank before the barrier, and the next frame's
  // broadcast waits for the slowest upload.
  next_sync_timeout_s_ = options_.scene_load_timeout_s;
  return {};
}

Result<bool> Runtime::sync_failed(const Error& error, Time t) {
  if (!options_.sync->stopped()) return cluster_failure(error, t);
  request_stop();  // every rank alive: the job is being stopped, this rank ends as for SIGTERM
  return false;
}

Error Runtime::cluster_failure(const Error& error, Time t) {
  // (ClusterSync has logged it; the caller logs the error it gets.) One last frame on this rank alone (no sync), the
  // HUD shown with what happened.
  note("cluster: " + error.message, t);
  note("cluster: this rank stops; the job exits for a restart", t);
  std::vector<std::string> hud = hud_;
  for (const auto& [when, m] : messages_) hud.push_back(m);
  viewer::PresentFrame pf;
  pf.installation = &present_inst_;
  pf.plan = &plan_;
  if (films_.size() > 1) pf.film_plans = &plans_;
  pf.hud = &hud;
  pf.index = stats_.frames;
  pf.t = frame_t_;
  if (Status s = presenter_.present(pf); !s) log().warn("cluster: the last frame: {}", s.error().message);
  return error;
}

Result<bool> Runtime::frame(Time t) {
  const Time work_start = now();
  frame_t_ = t;
  const bool leader = leads();
  if (!started_) {
    started_ = true;
    first_frame_ = t;
    for (auto& m : messages_) m.first = t;  // noted by the first scene, before frame times began
    for (auto& e : exhibits_) e->on_start(*context_);
  }
  // A cluster job ends on rank 0's word (its quit travels in the frame state) or when the sync
  // fails (a stop signal stops every rank's sync call, docs/cluster.md); alone, here.
  const bool stopping = stop_requested() || quit_ || presenter_.closed();
  if (!options_.sync && stopping) return false;

  // Scenes: SIGHUP, changed files, exhibits ask; loads run in the background. In a cluster job
  // rank 0 asks and every rank loads (agree_on_scene).
  if (const uint32_t hups = take_reload_requests(); hups && leader) {
    if (hups > 1) {
      stats_.reloads_coalesced += hups - 1;
      log().info("scene: {} SIGHUPs since the last frame: one reload", hups);
    }
    request_scene(scene_index_, "SIGHUP");
  }
  if (leader && options_.watch_scene && !loader_.busy() &&
      (!last_watch_ || to_seconds(t - *last_watch_) >= options_.watch_interval_s)) {
    last_watch_ = t;
    if (files_changed(scene_files_) && (failed_files_.empty() || files_changed(failed_files_))) {
      request_scene(scene_index_, "scene files changed");
    }
  }
  if (!options_.sync) handle_loader(t);

  // Eyes, predicted to when this frame is expected to reach the film: the swap (as far ahead of
  // the frame's start as recent frames took) plus the projector's own latency.
  auto frame_clock = [&](Time wall) { return t + (wall - work_start); };
  timing_ = FrameTiming{};
  timing_.t = t;
  std::vector<ExhibitTouch> touches;
  std::vector<viewer::KeyAction> keys;
  std::vector<viewer::HudDevice> devices;
  if (leader) {
    double latency_s = 0;
    for (const auto& o : site_.installation.outputs) {
      if (!plan_.tracked_side || plan_.view(o.view).owner >= 0)
        latency_s = std::max(latency_s, o.display_latency_ms * 1e-3);
    }
    timing_.predicted_for = t + from_seconds(expected_swap_s_ + latency_s);
    heads_ = devices_.heads_at(t, timing_.predicted_for);
    // Each film plans its own two sides from the viewers in R, moved into its S_i (one film: R = S).
    for (size_t f = 0; f < films_.size(); ++f) {
      plans_[f] = films_.size() == 1 ? planners_[f].update(t, heads_.viewers)
                                     : planners_[f].update(t, viewer::samples_in_film(films_[f], heads_.viewers));
    }
    plan_ = plans_.front();
    timing_.head_stamp = planned_head_stamp();
    touches = take_touches(t);

    // Keys: H, Tab and Esc are the runtime's; the rest go to the exhibits.
    for (const auto& in : presenter_.take_input()) {
      const auto k = key_action(in);
      if (!k) continue;
      if (*k == viewer::KeyAction::kQuit) {
        quit_ = true;
        continue;
      }
      if (*k == viewer::KeyAction::kToggleHud) {
        hud_visible_ = !hud_visible_;
        continue;
      }
      if (*k == viewer::KeyAction::kNextScene) {
        request_scene(scene_index_ + 1, "next scene");
        continue;
      }
      keys.push_back(*k);
    }
    if (!options_.sync && quit_) return false;
  } else {
    (void)presenter_.take_input();  // rank 0's keyboard drives the job
  }

  ExhibitFrame ef;
  ef.index = stats_.frames;
  ef.plan = &plan_;
  ef.plans = &plans_;
  auto run_exhibits = [&] {
    for (const auto& touch : touches) dispatch_touch(touch);
    for (auto k : keys) dispatch_key(k);
    ef.t = frame_t_;
    ef.exhibit_s = to_seconds(frame_t_ - first_frame_);
    ef.tracked_side = plan_.tracked_side;
    for (auto& x : exhibits_) x->on_frame(*context_, ef);
  };
  {
    // The rate frames are actually made at (wall clock), also when fixed-step frames lag or lead.
    const Time wall = now();
    recent_frames_.push_back(wall);
    while (recent_frames_.size() > 2 && to_seconds(wall - recent_frames_.front()) > 1.0) {
      recent_frames_.erase(recent_frames_.begin());
    }
    const double span = recent_frames_.size() > 1 ? to_seconds(recent_frames_.back() - recent_frames_.front()) : 0;
    fps_ = span > 0 ? double(recent_frames_.size() - 1) / span : 0;
  }
  if (leader) {
    run_exhibits();
    if (!options_.sync && quit_) return false;
    devices = devices_.status(t, plan_.tracked_side.has_value());
    build_hud(t, devices);
  }

  if (options_.sync) {
    if (leader) fill_state(t, touches, keys);
    const auto timeout = std::exchange(next_sync_timeout_s_, std::nullopt);
    if (Status s = options_.sync->broadcast(state_, timeout); !s) return sync_failed(s.error(), t);
    if (state_.quit) return false;
    if (!leader) {
      take_state(touches, keys);
      run_exhibits();
      take_models();
    }
    if (Status s = agree_on_scene(t); !s) return sync_failed(s.error(), t);
  }

  if (poses_dirty_) {
    for (size_t i = 0; i < models_.size(); ++i) {
      if (Status s = presenter_.set_model_transform(i, models_[i].pose); !s) return s.error();
      if (Status s = presenter_.set_model_visible(i, models_[i].visible); !s) return s.error();
    }
    poses_dirty_ = false;
  }

  const auto view_overlays = overlays(frame_t_);
  viewer::PresentFrame pf;
  pf.installation = &present_inst_;
  pf.plan = &plan_;
  if (films_.size() > 1) pf.film_plans = &plans_;
  pf.t = frame_t_;
  pf.hud = hud_visible_ ? &hud_ : nullptr;
  pf.overlays = &view_overlays;
  pf.index = stats_.frames;
  viewer::PresentTiming present_timing;
  pf.timing = &present_timing;
  if (budget_) pf.point_budget_per_view = budget_->budget();
  const bool late_pass = options_.reprojection == Reprojection::kOn ||
                         (options_.reprojection == Reprojection::kAuto && !software_gl_ &&
                          (reprojection_pays() || stats_.frames % 100 == 0)) ||
                         (options_.reprojection == Reprojection::kAlternate && stats_.frames % 2 == 0);
  std::optional<Time> late_asked;
  if (late_pass && !heads_.viewers.empty()) {
    pf.late_eye = [&](size_t, const scenes::OutputConfig& output) -> std::optional<Vec3> {
      return late_eye(output, frame_clock(now()), late_asked);
    };
  }
  bool barrier_failed = false;
  if (options_.sync) {
    // The swap barrier: every rank's outputs of this frame are drawn before any is swapped.
    pf.before_swap = [&]() -> Status {
      const Status s = options_.sync->barrier_before_swap(next_sync_timeout_s_);
      barrier_failed = !s.ok();
      return s;
    };
  }
  if (Status s = presenter_.present(pf); !s) {
    if (barrier_failed) return sync_failed(s.error(), t);
    return s.error();
  }

  const Time done = now();
  last_frame_ms_ = to_seconds(done - work_start) * 1e3;
  // On the frame clock, like every stamp of the timing.
  timing_.swap = frame_clock(present_timing.swap.value_or(done));
  for (auto v : present_timing.views) {
    v.render_start = frame_clock(v.render_start);
    v.render_end = frame_clock(v.render_end);
    if (v.reproject_start) {
      v.reproject_start = frame_clock(*v.reproject_start);
      v.reproject_end = frame_clock(*v.reproject_end);
      timing_.reprojected = true;
    }
    timing_.views.push_back(v);
  }
  if (!timing_.reprojected) timing_.late_head_stamp.reset();
  {
    double render_ms = 0, reproject_ms = 0;
    for (const auto& v : timing_.views) {
      render_ms += to_seconds(v.render_end - v.render_start) * 1e3;
      if (v.reproject_start) reproject_ms += to_seconds(*v.reproject_end - *v.reproject_start) * 1e3;
    }
    if (!timing_.views.empty()) low_pass(render_frame_ms_, render_ms);
    if (timing_.reprojected) low_pass(reproject_frame_ms_, reproject_ms);
  }
  const double to_swap_s = to_seconds(timing_.swap - t);
  // The deadline holds the frame rate, so it counts the whole frame: the swap and what the
  // outputs do after it (off-screen: the video and PNG writers), up to this frame's end.
  const double to_end_s = std::max(to_swap_s, to_seconds(frame_clock(done) - t));
  if (budget_) {
    size_t points = 0;
    for (const auto& v : timing_.views) points = std::max(points, v.points);
    if (stats_.point_budget.size() < kMaxFrameSamples)
      stats_.point_budget.push_back(uint32_t(std::min<size_t>(budget_->budget(), UINT32_MAX)));
    budget_->update(to_end_s * 1e3, points);
  }
  if (stats_.to_end_ms.size() < kMaxFrameSamples) stats_.to_end_ms.push_back(static_cast<float>(to_end_s * 1e3));
  if (stats_.to_swap_ms.size() < kMaxFrameSamples) stats_.to_swap_ms.push_back(static_cast<float>(to_swap_s * 1e3));
  expected_swap_s_ = stats_.frames == 0 ? to_swap_s : 0.8 * expected_swap_s_ + 0.2 * to_swap_s;
  if (late_asked) {
    const double late_s = std::max(0.0, to_seconds(timing_.swap - *late_asked));
    low_pass(late_to_swap_s_, late_s);
  }
  ++stats_.frames;
  const auto sample_to_swap = timing_.sample_to_swap_ms();
  last_sample_to_swap_ms_ = sample_to_swap;
  last_reprojected_ = timing_.reprojected;
  if (stats_.frame_ms.size() < kMaxFrameSamples) {
    stats_.frame_ms.push_back(static_cast<float>(last_frame_ms_));
    if (heads_.age_s) stats_.head_age_ms.push_back(static_cast<float>(*heads_.age_s * 1e3));
    if (sample_to_swap) {
      const auto ms = static_cast<float>(*sample_to_swap);
      stats_.sample_to_swap_ms.push_back(ms);
      (timing_.reprojected ? stats_.sample_to_swap_reprojected_ms : stats_.sample_to_swap_plain_ms).push_back(ms);
    }
    for (const auto& v : timing_.views) {
      stats_.render_ms.push_back(static_cast<float>(to_seconds(v.render_end - v.render_start) * 1e3));
      if (v.reproject_start) {
        stats_.reproject_ms.push_back(static_cast<float>(to_seconds(*v.reproject_end - *v.reproject_start) * 1e3));
      }
    }
  }
  if (options_.status_interval_s > 0 &&
      (!last_status_ || to_seconds(t - *last_status_) >= options_.status_interval_s)) {
    last_status_ = t;
    std::string dev;
    for (const auto& d : devices) dev += fmt::format("; {} {}", d.name, d.status);
    if (options_.sync) dev += fmt::format("; cluster rank {} of {}", options_.sync->rank(), options_.sync->size());
    log().info("runtime: {:.1f} fps, frame {:.1f} ms, head age {}, sample to swap {}, RSS {} MB{}", fps_,
               last_frame_ms_, heads_.age_s ? fmt::format("{:.0f} ms", *heads_.age_s * 1e3) : std::string("-"),
               sample_to_swap
                   ? fmt::format("{:.0f} ms{}", *sample_to_swap, timing_.reprojected ? " (re-projected)" : "")
                   : std::string("-"),
               rss_kb() / 1024, dev);
  }
  return true;
}

std::vector<std::string> Runtime::summary(double wall_s) const {
  std::vector<std::string> lines;
  lines.push_back(fmt::format("frames: {} in {:.1f} s of wall time: {:.1f} frames per second", stats_.frames, wall_s,
                              wall_s > 0 ? double(stats_.frames) / wall_s : 0.0));
  double busy = 0;
  for (float ms : stats_.frame_ms) busy += ms;
  lines.push_back(fmt::format("frame time: p50 {:.1f} ms, p99 {:.1f} ms (as fast as {:.1f} fps)",
                              percentile(stats_.frame_ms, 50), percentile(stats_.frame_ms, 99),
                              busy > 0 ? 1e3 * double(stats_.frame_ms.size()) / busy : 0.0));
  if (stats_.head_age_ms.empty()) {
    lines.push_back("head sample age: no head samples");
  } else {
    lines.push_back(fmt::format("head sample age per frame: p50 {:.1f} ms, p99 {:.1f} ms ({} frames)",
                                percentile(stats_.head_age_ms, 50), percentile(stats_.head_age_ms, 99),
                                stats_.head_age_ms.size()));
  }
  auto p50_p99 = [](const std::vector<float>& v) {
    return fmt::format("p50 {:.1f} ms, p99 {:.1f} ms ({} frames)", percentile(v, 50), percentile(v, 99), v.size());
  };
  if (stats_.sample_to_swap_ms.empty()) {
    lines.push_back("head sample to swap: no head samples");
  } else {
    lines.push_back("head sample to swap: " + p50_p99(stats_.sample_to_swap_ms));
    if (!stats_.sample_to_swap_reprojected_ms.empty()) {
      lines.push_back("head sample to swap with re-projection: " + p50_p99(stats_.sample_to_swap_reprojected_ms));
      lines.push_back("head sample to swap without re-projection: " + p50_p99(stats_.sample_to_swap_plain_ms));
    }
  }
  if (!stats_.render_ms.empty()) {
    std::string line = fmt::format("render per view: p50 {:.1f} ms, p99 {:.1f} ms", percentile(stats_.render_ms, 50),
                                   percentile(stats_.render_ms, 99));
    if (!stats_.reproject_ms.empty()) {
      line += fmt::format("; re-projection per view: p50 {:.1f} ms, p99 {:.1f} ms ({} views)",
                          percentile(stats_.reproject_ms, 50), percentile(stats_.reproject_ms, 99),
                          stats_.reproject_ms.size());
    }
    lines.push_back(line);
  }
  if (budget_ && !stats_.to_swap_ms.empty()) {
    std::vector<float> budgets(stats_.point_budget.begin(), stats_.point_budget.end());
    lines.push_back(fmt::format(
        "frame deadline: target {:.1f} fps ({:.1f} ms), frame start to end p50 {:.1f} ms, p99 {:.1f} ms (to swap "
        "p50 {:.1f} ms); point budget per view p50 {:.0f}, last {}",
        options_.target_fps, 1e3 / options_.target_fps, percentile(stats_.to_end_ms, 50),
        percentile(stats_.to_end_ms, 99), percentile(stats_.to_swap_ms, 50), percentile(budgets, 50),
        budget_->budget()));
  }
  std::string touch =
      fmt::format("touch: {} events, {} touches, {} on a model", stats_.touch_events, stats_.touches, stats_.picks);
  for (const auto& e : exhibits_) {
    const std::string s = e->summary();
    if (!s.empty()) touch += ", " + s;
  }
  lines.push_back(touch);
  return lines;
}

Result<LoopResult> run_loop(Runtime& rt, const LoopOptions& o, std::optional<Time> start_at) {
  LoopResult out;
  out.start = start_at.value_or(now());
  const uint64_t frames = o.fixed_fps ? static_cast<uint64_t>(std::llround(o.duration_s * *o.fixed_fps))
                                      : std::numeric_limits<uint64_t>::max();
  for (uint64_t i = 0; i < frames; ++i) {
    Time t;
    if (o.fixed_fps) {
      t = out.start + from_seconds(double(i) / *o.fixed_fps);
      const Time ready = t + from_seconds(o.device_margin_s);
      while (now() < ready && !stop_requested())
        std::this_thread::sleep_until(std::min(ready, now() + from_seconds(0.05)));
    } else {
      t = now();
      if (o.duration_s > 0 && to_seconds(t - out.start) >= o.duration_s) break;
    }
    const double exhibit_s = to_seconds(t - out.start);
    if (o.before_frame) o.before_frame(t, exhibit_s);
    auto r = rt.frame(t);
    if (!r) return r.error();
    if (!*r) break;
    ++out.frames;
    if (o.after_frame) o.after_frame(t, exhibit_s);
  }
  out.wall_s = to_seconds(now() - out.start);
  return out;
}

}  // namespace fog::runtime
