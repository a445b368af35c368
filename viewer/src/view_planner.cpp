#include "fog/viewer/view_planner.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace fog::viewer {

const char* to_string(EyeSource source) {
  switch (source) {
    case EyeSource::kTracked:
      return "tracked";
    case EyeSource::kHeld:
      return "held";
    case EyeSource::kSpectator:
      return "spectator";
    case EyeSource::kMirror:
      return "mirror";
    case EyeSource::kOff:
      return "off";
  }
  return "?";
}

namespace {

struct Target {
  EyeSource source = EyeSource::kSpectator;
  Vec3 eye_m = Vec3::Zero();
  double intensity = 1.0;
};

double side_sign(Side side) { return side == Side::kFront ? 1.0 : -1.0; }

const Vec3& default_eye(const scenes::ViewerConfig& viewer, Side side) {
  return side == Side::kFront ? viewer.default_eye_front : viewer.default_eye_back;
}

// Keeps an eye on `side` at least `min_distance_m` from the film (inside the crossing zone the
// projection would explode; the viewer is inside the fog and sees nothing sharp anyway).
Vec3 clamp_to_side(const Vec3& eye, Side side, double min_distance_m) {
  const double s = side_sign(side);
  Vec3 out = eye;
  out.z() = s * std::max(s * eye.z(), min_distance_m);
  return out;
}

Side other(Side side) { return side == Side::kFront ? Side::kBack : Side::kFront; }

// The targets of both views for a viewer at `eye` on `side` (nullopt: nobody tracked).
std::array<Target, 2> targets(const ViewPlannerOptions& options, const std::optional<Vec3>& eye,
                              std::optional<Side> side, bool held, double min_distance_m) {
  const auto& viewer = options.viewer;
  std::array<Target, 2> out;
  for (Side s : {Side::kFront, Side::kBack}) {
    out[static_cast<size_t>(s)] = {EyeSource::kSpectator, default_eye(viewer, s), 1.0};
  }
  if (!eye || !side) return out;
  const Vec3 viewer_eye = clamp_to_side(*eye, *side, min_distance_m);
  out[static_cast<size_t>(*side)] = {held ? EyeSource::kHeld : EyeSource::kTracked, viewer_eye, 1.0};
  const Side o = other(*side);
  Target& t = out[static_cast<size_t>(o)];
  switch (viewer.other_side) {
    case scenes::OtherSide::kSpectator:
      break;
    case scenes::OtherSide::kMirror:
      t.source = EyeSource::kMirror;
      t.eye_m = Vec3(viewer_eye.x(), viewer_eye.y(), -viewer_eye.z());
      break;
    case scenes::OtherSide::kOff:
      t.source = EyeSource::kOff;
      t.intensity = 0.0;
      break;
  }
  return out;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace

ViewPlanner::ViewPlanner(ViewPlannerOptions options) : options_(std::move(options)) {}

void ViewPlanner::reset() {
  started_ = false;
  side_.reset();
  last_eye_m_.reset();
}

ViewPlan ViewPlanner::plan_static(const ViewPlannerOptions& options, const std::optional<Vec3>& eye_m, Time time) {
  std::optional<Side> side;
  if (eye_m) side = side_of_z(eye_m->z());
  const auto t = targets(options, eye_m, side, false, 0.0);
  ViewPlan plan;
  plan.time = time;
  plan.tracked_side = side;
  for (size_t i = 0; i < 2; ++i) plan.views[i] = {t[i].eye_m, t[i].intensity, t[i].source, false};
  return plan;
}

ViewPlan ViewPlanner::update(Time now, const std::optional<HeadSample>& newest) {
  const auto& viewer = options_.viewer;
  double dt = 0;
  if (started_ && now > last_time_) dt = to_seconds(now - last_time_);
  if (!started_ || now > last_time_) last_time_ = now;

  // Classify the newest sample: fresh, lost but within the timeout (held), or timed out.
  std::optional<Vec3> eye;
  bool held = false;
  if (newest) {
    const double age_s = now > newest->stamp ? to_seconds(now - newest->stamp) : 0.0;
    if (age_s <= viewer.tracking_timeout_s) {
      eye = newest->eye_m;
      held = age_s > options_.lost_after_s;
    }
  }
  if (eye) {
    const double z = eye->z();
    if (!side_) {
      side_ = side_of_z(z);
    } else if (*side_ == Side::kFront && z < -options_.side_hysteresis_m) {
      side_ = Side::kBack;
    } else if (*side_ == Side::kBack && z > options_.side_hysteresis_m) {
      side_ = Side::kFront;
    }
  } else {
    side_.reset();
  }

  const auto t = targets(options_, eye, side_, held, viewer.crossing_zone_m);
  ViewPlan plan;
  plan.time = now;
  plan.tracked_side = side_;
  for (size_t i = 0; i < 2; ++i) {
    SideState& s = state_[i];
    if (!started_) {
      s = {t[i].source, t[i].eye_m, t[i].intensity, t[i].eye_m, t[i].intensity, 1.0};
    } else if (t[i].source != s.source) {
      // A new source: ease from wherever the view is now, so nothing jumps.
      s.source = t[i].source;
      s.from_eye_m = s.eye_m;
      s.from_intensity = s.intensity;
      s.progress = 0.0;
    } else if (s.progress < 1.0) {
      s.progress = viewer.ease_time_s > 0 ? std::min(1.0, s.progress + dt / viewer.ease_time_s) : 1.0;
    }
    const double w = smoothstep(s.progress);
    s.eye_m = s.from_eye_m + (t[i].eye_m - s.from_eye_m) * w;
    s.intensity = s.from_intensity + (t[i].intensity - s.from_intensity) * w;
    if (s.progress >= 1.0) {
      s.eye_m = t[i].eye_m;
      s.intensity = t[i].intensity;
    }
    plan.views[i] = {s.eye_m, s.intensity, s.source, s.progress < 1.0};
  }
  started_ = true;
  return plan;
}

}  // namespace fog::viewer
