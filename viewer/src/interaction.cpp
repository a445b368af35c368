#include "fog/viewer/interaction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fog::viewer {
namespace {

constexpr double kPi = 3.14159265358979323846;

double side_sign(Side side) { return side == Side::kFront ? 1.0 : -1.0; }

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

// Axis-aligned bounds in S of a model-frame box under `pose`.
void screen_bounds(const InteractiveModel& m, Vec3& lo, Vec3& hi) {
  lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? m.bounds_max.x() : m.bounds_min.x(), (c & 2) ? m.bounds_max.y() : m.bounds_min.y(),
                      (c & 4) ? m.bounds_max.z() : m.bounds_min.z());
    const Vec3 p = m.model_to_screen * corner;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
}

// Slab test of the ray origin + t * dir against the box [lo, hi]; the entry and exit parameters.
bool ray_box(const Vec3& origin, const Vec3& dir, const Vec3& lo, const Vec3& hi, double& t_enter, double& t_exit) {
  t_enter = -std::numeric_limits<double>::infinity();
  t_exit = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dir[a]) < 1e-15) {
      if (origin[a] < lo[a] || origin[a] > hi[a]) return false;
      continue;
    }
    double t0 = (lo[a] - origin[a]) / dir[a], t1 = (hi[a] - origin[a]) / dir[a];
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  }
  return t_enter <= t_exit;
}

}  // namespace

Interaction::Interaction(InteractionOptions options) : options_(options) {}

void Interaction::set_models(std::vector<InteractiveModel> models, size_t scene_count) {
  models_ = std::move(models);
  poses_.assign(models_.size(), Pose{});
  contacts_.clear();
  scene_count_ = std::max<size_t>(scene_count, 1);
  last_touched_.reset();
  reset_.reset();
}

Vec3 Interaction::centre(size_t i) const {
  Vec3 lo, hi;
  screen_bounds(models_[i], lo, hi);
  return 0.5 * (lo + hi);
}

double Interaction::radius(size_t i) const {
  Vec3 lo, hi;
  screen_bounds(models_[i], lo, hi);
  // Half the largest extent: for a roughly round object the distance from its centre to the
  // surface facing the viewer (the box's half diagonal would make drags lag the finger).
  return std::max(0.5 * (hi - lo).maxCoeff() * poses_[i].scale, options_.min_radius_m);
}

Eigen::Affine3d Interaction::model_to_screen(size_t i) const {
  if (i >= models_.size()) return Eigen::Affine3d::Identity();
  Pose p = poses_[i];
  if (reset_ && i < reset_->from.size()) {
    // Easing back: from the pose at the start of the reset towards the file's pose.
    const double w = smoothstep(reset_progress_);
    const Pose& f = reset_->from[i];
    p.rotation = f.rotation.slerp(w, Eigen::Quaterniond::Identity());
    p.scale = f.scale + (1.0 - f.scale) * w;
    p.offset = f.offset * (1.0 - w);
  }
  const Vec3 c = centre(i);
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  t.translate(c + p.offset);
  t.rotate(p.rotation);
  t.scale(p.scale);
  t.translate(-c);
  return t * models_[i].model_to_screen;
}

std::optional<size_t> Interaction::pick(const Vec3& eye_m, const Vec2& film_point_m) const {
  return pick_ray(eye_m, Vec3(film_point_m.x(), film_point_m.y(), 0.0));
}

std::optional<size_t> Interaction::pick_ray(const Vec3& eye_m, const Vec3& target) const {
  const Vec3 dir = target - eye_m;
  if (dir.norm() < 1e-9) return std::nullopt;
  std::optional<size_t> best;
  double best_t = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < models_.size(); ++i) {
    const Eigen::Affine3d to_model = model_to_screen(i).inverse();
    // The same ray in the model frame: its parameter t means the same point in both frames.
    const Vec3 o = to_model * eye_m;
    const Vec3 d = to_model.linear() * dir;
    const auto& m = models_[i];
    double t0 = 0, t1 = 0;
    if (!ray_box(o, d, m.bounds_min, m.bounds_max, t0, t1)) continue;
    if (t0 <= 0.0) continue;  // the eye is inside (a room around the viewer) or the box is behind it
    if (t0 < best_t) {
      best_t = t0;
      best = i;
    }
  }
  return best;
}

std::optional<size_t> Interaction::active_model() const {
  if (last_touched_ && *last_touched_ < models_.size()) return last_touched_;
  std::optional<size_t> best;
  double smallest = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < models_.size(); ++i) {
    Vec3 lo, hi;
    screen_bounds(models_[i], lo, hi);
    const double r = (hi - lo).norm();
    if (r < smallest) {
      smallest = r;
      best = i;
    }
  }
  return best;
}

bool Interaction::moved() const {
  if (reset_) return true;
  for (const auto& p : poses_) {
    if (p.rotation.angularDistance(Eigen::Quaterniond::Identity()) > 1e-9 || std::abs(p.scale - 1.0) > 1e-9 ||
        p.offset.norm() > 1e-9) {
      return true;
    }
  }
  return false;
}

int Interaction::take_scene_steps() {
  const int steps = scene_steps_;
  scene_steps_ = 0;
  return steps;
}

void Interaction::note_input(Time t) {
  if (!last_input_ || t > *last_input_) last_input_ = t;
  if (reset_) {
    // Input interrupts an idle reset where it is: the eased poses become the poses.
    for (size_t i = 0; i < poses_.size() && i < reset_->from.size(); ++i) {
      const double w = smoothstep(reset_progress_);
      const Pose& f = reset_->from[i];
      poses_[i].rotation = f.rotation.slerp(w, Eigen::Quaterniond::Identity());
      poses_[i].scale = f.scale + (1.0 - f.scale) * w;
      poses_[i].offset = f.offset * (1.0 - w);
    }
    reset_.reset();
  }
}

void Interaction::request_scene() {
  if (scene_count_ < 2) return;
  ++scene_steps_;
  ++stats_.scene_requests;
}

std::vector<uint32_t> Interaction::fingers_on(size_t model, size_t film) const {
  std::vector<uint32_t> ids;
  for (const auto& [id, c] : contacts_) {
    if (c.model && *c.model == model && c.film == film) ids.push_back(id);
  }
  return ids;  // std::map: ascending ids, i.e. in the order the fingers came down
}

void Interaction::rotate_angles(size_t i, double yaw_rad, double pitch_rad, const Eigen::Matrix3d& axes) {
  Pose& p = poses_[i];
  // Turns about the film's axes through the model's centre: yaw about +y, pitch about +x.
  p.rotation =
      (Eigen::AngleAxisd(pitch_rad, axes.col(0)) * Eigen::AngleAxisd(yaw_rad, axes.col(1)) * p.rotation).normalized();
}

void Interaction::rotate(size_t i, const Contact& c, const Vec2& delta_m) {
  const double k = options_.rotate_rad_per_m > 0 ? options_.rotate_rad_per_m : 1.0 / radius(i);
  const double s = side_sign(c.side);
  // In the touched film's S: the point of the model nearest this side's viewer is at centre +
  // s * r * z. A yaw of a about +y moves it by s * r * a along x, a pitch of b about +x by
  // -s * r * b along y: so these angles make it follow the finger, seen from the front or the back.
  rotate_angles(i, s * k * delta_m.x(), -s * k * delta_m.y(), c.film_axes);
}

void Interaction::pinch(size_t i, uint32_t moving_id, const Vec2& from_m, const Vec2& to_m) {
  const Contact& moving = contacts_.at(moving_id);
  const auto ids = fingers_on(i, moving.film);
  const uint32_t other = ids[0] == moving_id ? ids[1] : ids[0];
  const Vec2 anchor = contacts_.at(other).last_m;
  Pose& p = poses_[i];
  const double before = (from_m - anchor).norm(), after = (to_m - anchor).norm();
  if (before > 1e-3 && after > 1e-3) {
    p.scale = std::clamp(p.scale * after / before, options_.min_scale, options_.max_scale);
  }
  // The midpoint of the two fingers moves by half the moving finger's step.
  const Vec2 mid_step = 0.5 * (to_m - from_m);
  p.offset += moving.film_axes * Vec3(mid_step.x(), mid_step.y(), 0.0);  // in the film's plane
  if (p.offset.norm() > options_.max_offset_m) p.offset *= options_.max_offset_m / p.offset.norm();
}

void Interaction::touch(const TouchInput& in, const Vec3& eye_m) {
  switch (in.phase) {
    case TouchPhase::kDown: {
      note_input(in.stamp);
      ++stats_.touches;
      // The ray from the eye through the finger, both carried from the film's S_i to the models.
      std::optional<size_t> picked =
          pick_ray(in.film_pose * eye_m, in.film_pose * Vec3(in.position_m.x(), in.position_m.y(), 0.0));
      // A finger landing on fog while another on the same film holds a model joins it (two-finger
      // scale/move).
      for (const auto& [id, c] : contacts_) {
        if (c.model && c.film == in.film && (!picked || *picked == *c.model)) {
          picked = c.model;
          break;
        }
      }
      if (picked) {
        ++stats_.picks;
        last_touched_ = picked;
      }
      contacts_[in.id] =
          Contact{in.position_m, in.position_m, 0.0, in.stamp, in.side, picked, in.film, in.film_pose.linear()};
      break;
    }
    case TouchPhase::kMove: {
      auto it = contacts_.find(in.id);
      if (it == contacts_.end()) return;  // its down came before a scene change
      note_input(in.stamp);
      Contact& c = it->second;
      const Vec2 from = c.last_m;
      c.max_travel_m = std::max(c.max_travel_m, (in.position_m - c.start_m).norm());
      if (c.model && *c.model < models_.size()) {
        const auto ids = fingers_on(*c.model, c.film);
        if (ids.size() >= 2) {
          if (in.id == ids[0] || in.id == ids[1]) pinch(*c.model, in.id, from, in.position_m);
        } else {
          rotate(*c.model, c, in.position_m - from);
        }
      }
      c.last_m = in.position_m;
      break;
    }
    case TouchPhase::kUp: {
      auto it = contacts_.find(in.id);
      if (it == contacts_.end()) return;
      note_input(in.stamp);
      const Contact& c = it->second;
      const bool tap = to_seconds(in.stamp - c.down) <= options_.tap_max_s && c.max_travel_m <= options_.tap_max_move_m;
      if (tap && !c.model) {
        ++stats_.taps_on_fog;
        request_scene();
      }
      contacts_.erase(it);
      break;
    }
  }
}

void Interaction::key(KeyAction action, Side viewer_side, Time t) {
  const double step = options_.key_rotate_deg * kPi / 180.0;
  const double s = side_sign(viewer_side);
  const auto active = active_model();
  switch (action) {
    case KeyAction::kRotateLeft:
    case KeyAction::kRotateRight:
    case KeyAction::kRotateUp:
    case KeyAction::kRotateDown: {
      note_input(t);
      if (!active) return;
      // As a drag by the viewer: their right is +x in S from the front and -x from the back, so
      // the yaw has the same sign on both sides (see rotate()).
      double yaw = 0, pitch = 0;
      if (action == KeyAction::kRotateLeft) yaw = -step;
      if (action == KeyAction::kRotateRight) yaw = step;
      if (action == KeyAction::kRotateUp) pitch = -s * step;
      if (action == KeyAction::kRotateDown) pitch = s * step;
      rotate_angles(*active, yaw, pitch);
      break;
    }
    case KeyAction::kScaleUp:
    case KeyAction::kScaleDown: {
      note_input(t);
      if (!active) return;
      const double f = action == KeyAction::kScaleUp ? options_.key_scale_factor : 1.0 / options_.key_scale_factor;
      poses_[*active].scale = std::clamp(poses_[*active].scale * f, options_.min_scale, options_.max_scale);
      break;
    }
    case KeyAction::kReset:
      note_input(t);
      poses_.assign(models_.size(), Pose{});
      break;
    case KeyAction::kToggleHud:
      hud_visible_ = !hud_visible_;
      break;
    case KeyAction::kNextScene:
      note_input(t);
      request_scene();
      break;
    case KeyAction::kQuit:
      quit_ = true;
      break;
  }
}

void Interaction::update(Time now) {
  if (reset_) {
    reset_progress_ = options_.reset_ease_s > 0 ? to_seconds(now - reset_->start) / options_.reset_ease_s : 1.0;
    if (reset_progress_ >= 1.0) {
      poses_.assign(models_.size(), Pose{});
      reset_.reset();
    }
    return;
  }
  if (options_.idle_reset_s <= 0 || !contacts_.empty() || !last_input_ || !moved()) return;
  if (to_seconds(now - *last_input_) < options_.idle_reset_s) return;
  reset_ = Reset{poses_, now};
  reset_progress_ = 0.0;
  ++stats_.idle_resets;
  if (options_.reset_ease_s <= 0) update(now);
}

}  // namespace fog::viewer
