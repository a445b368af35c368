// Touch and keyboard interaction with the models on show: a touch picks the model under the
// finger (the ray from that side's eye through the touch point on the film), one finger dragging
// turns it about its centre so the surface under the finger follows it (from either side of the
// film), two fingers scale it and move it in the film plane, a tap on empty fog asks for the next
// scene, and after an idle time every model eases back to the pose of the scene file.
// Deterministic and device-free: only the inputs and their time stamps matter. Not thread-safe:
// call from the render loop.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"

namespace fog::viewer {

struct InteractionOptions {
  double tap_max_s = 0.35;       // a touch shorter than this ...
  double tap_max_move_m = 0.03;  // ... that strayed less than this from its start is a tap
  double rotate_rad_per_m = 0;   // drag gain; 0 = 1 / (half the model's largest extent in S),
                                 // so the surface under the finger follows it
  double min_radius_m = 0.05;    // smallest radius used for that gain
  double min_scale = 0.25;       // two-finger scale limits, relative to the scene file's pose
  double max_scale = 4.0;
  double max_offset_m = 1.5;      // two-finger moves keep the centre this close to its start
  double idle_reset_s = 60;       // no input for this long: ease back to the initial poses; 0 = never
  double reset_ease_s = 1.0;      // duration of that ease (0 = jump)
  double key_rotate_deg = 10;     // per arrow key press
  double key_scale_factor = 1.1;  // per +/- key press
};

// A model as interaction sees it: where the scene file puts it and its bounds in its own frame.
struct InteractiveModel {
  std::string name;
  Eigen::Affine3d model_to_screen = Eigen::Affine3d::Identity();  // the scene file's pose (may scale)
  Vec3 bounds_min = Vec3::Zero();                                 // model frame
  Vec3 bounds_max = Vec3::Zero();
};

enum class TouchPhase : uint8_t { kDown, kMove, kUp };

// One touch event, as the touch pipeline delivers it (TouchEvent down/move/up; bodies excluded).
struct TouchInput {
  TouchPhase phase = TouchPhase::kDown;
  uint32_t id = 0;
  Vec2 position_m = Vec2::Zero();  // on the film, in S
  Side side = Side::kFront;        // which face of the film it came from
  Time stamp{};
  // Several films: the touched film (an index; fingers on different films never pinch together)
  // and its frame S_i in the frame the models are posed in (T_R_from_S). position_m, side and the
  // eye given with it are in S_i, and a drag turns and moves a model about S_i's axes, as the same
  // drag on a single film would for that film's viewer. One film: 0 and the identity.
  size_t film = 0;
  Isometry3 film_pose = Isometry3::Identity();
};

enum class KeyAction : uint8_t {
  kRotateLeft,  // arrows: the surface facing the viewer moves left/right/up/down (viewer's view)
  kRotateRight,
  kRotateUp,
  kRotateDown,
  kScaleUp,  // + / -
  kScaleDown,
  kReset,      // R: every model back to the scene file's pose at once
  kToggleHud,  // H
  kNextScene,  // Tab
  kQuit,       // Esc
};

struct InteractionStats {
  uint64_t touches = 0;  // downs seen
  uint64_t picks = 0;    // downs that picked a model
  uint64_t taps_on_fog = 0;
  uint64_t scene_requests = 0;
  uint64_t idle_resets = 0;
};

class Interaction {
 public:
  explicit Interaction(InteractionOptions options = {});

  // A new scene: every pose back to the file's, every touch forgotten. `scene_count` > 1 lets a
  // tap on empty fog (and Tab) ask for the next scene.
  void set_models(std::vector<InteractiveModel> models, size_t scene_count = 1);

  // Feeds one touch. `eye_m` is the eye of the view on touch.side (the tracked eye, or that
  // side's default): picking casts the ray from it through the touch point.
  void touch(const TouchInput& touch, const Vec3& eye_m);
  // Feeds one key press (or repeat); `viewer_side` is the side whose viewer pressed it (the
  // tracked side), so "left" is that viewer's left. `t` counts as input time.
  void key(KeyAction action, Side viewer_side, Time t);
  // Advances the idle reset to `now` (call once per frame).
  void update(Time now);

  size_t model_count() const { return models_.size(); }
  // The pose to render model `i` with (identity for an index out of range).
  Eigen::Affine3d model_to_screen(size_t i) const;
  // The model whose bounds the ray from `eye_m` through `film_point_m` (z = 0) enters first;
  // models that contain the eye (a room around the viewer) are never picked.
  std::optional<size_t> pick(const Vec3& eye_m, const Vec2& film_point_m) const;
  // The model keys act on: the last one touched, else the smallest.
  std::optional<size_t> active_model() const;
  // Whether any model is away from its initial pose.
  bool moved() const;

  // Scene changes asked for (taps on fog, Tab) since the last call.
  int take_scene_steps();
  bool hud_visible() const { return hud_visible_; }
  void set_hud_visible(bool visible) { hud_visible_ = visible; }
  bool quit_requested() const { return quit_; }
  int live_touches() const { return static_cast<int>(contacts_.size()); }
  const InteractionStats& stats() const { return stats_; }
  const InteractionOptions& options() const { return options_; }

 private:
  struct Pose {
    Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // about the centre, in S
    double scale = 1.0;
    Vec3 offset = Vec3::Zero();  // of the centre, in S
  };
  struct Contact {
    Vec2 start_m = Vec2::Zero();
    Vec2 last_m = Vec2::Zero();
    double max_travel_m = 0;
    Time down{};
    Side side = Side::kFront;
    std::optional<size_t> model;
    size_t film = 0;
    Eigen::Matrix3d film_axes = Eigen::Matrix3d::Identity();  // S_i's axes in the models' frame
  };
  struct Reset {
    std::vector<Pose> from;
    Time start{};
  };

  Vec3 centre(size_t i) const;    // centre of the initial bounds, in S
  double radius(size_t i) const;  // half the largest extent in S, at the current scale
  // The model the ray from `eye` through `target` (both in the models' frame) enters first.
  std::optional<size_t> pick_ray(const Vec3& eye, const Vec3& target) const;
  void rotate(size_t i, const Contact& c, const Vec2& delta_m);
  // Yaw about `axes`' y, pitch about its x (the touched film's; keys: S's), through the centre.
  void rotate_angles(size_t i, double yaw_rad, double pitch_rad,
                     const Eigen::Matrix3d& axes = Eigen::Matrix3d::Identity());
  void pinch(size_t i, uint32_t moving_id, const Vec2& from_m, const Vec2& to_m);
  void note_input(Time t);
  void request_scene();
  std::vector<uint32_t> fingers_on(size_t model, size_t film) const;  // on `model` from that film

  InteractionOptions options_;
  std::vector<InteractiveModel> models_;
  std::vector<Pose> poses_;
  std::map<uint32_t, Contact> contacts_;
  size_t scene_count_ = 1;
  std::optional<size_t> last_touched_;
  std::optional<Time> last_input_;
  std::optional<Reset> reset_;
  double reset_progress_ = 0;  // 0..1 through reset_
  int scene_steps_ = 0;
  bool hud_visible_ = false;
  bool quit_ = false;
  InteractionStats stats_;
};

}  // namespace fog::viewer
