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
  int owner = -1;
  int follows = -1;  // viewer whose eye this is (owner or mirrored), -1: a fixed eye
  double ipd_m = 0;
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

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

}  // namespace

namespace {
SideOwnersOptions owners_options(const ViewPlannerOptions& o) {
  return {o.owner_policy, o.owner_hysteresis_m, o.owner_dwell_s, o.side_hysteresis_m};
}
}  // namespace

ViewPlanner::ViewPlanner(ViewPlannerOptions options)
    : options_(std::move(options)), owners_(owners_options(options_)) {}

void ViewPlanner::reset() {
  started_ = false;
  owners_.reset();
  ipd_m_.clear();
}

ViewPlan ViewPlanner::plan_static(const ViewPlannerOptions& options, const std::optional<Vec3>& eye_m, Time time) {
  std::vector<Vec3> eyes;
  if (eye_m) eyes.push_back(*eye_m);
  return plan_static(options, eyes, time);
}

ViewPlan ViewPlanner::plan_static(const ViewPlannerOptions& options, std::span<const Vec3> eyes_m, Time time) {
  // A fresh planner's first plan has no history: no easing, no hysteresis, eyes not clamped.
  ViewPlannerOptions o = options;
  o.viewer.crossing_zone_m = 0.0;
  o.side_hysteresis_m = 0.0;
  ViewPlanner planner(o);
  std::vector<ViewerSample> viewers;
  for (size_t i = 0; i < eyes_m.size(); ++i) viewers.push_back({int(i), time, eyes_m[i], 0.0});
  return planner.update(time, viewers);
}

ViewPlan ViewPlanner::update(Time now, const std::optional<HeadSample>& newest) {
  std::vector<ViewerSample> viewers;
  if (newest) viewers.push_back({0, newest->stamp, newest->eye_m, 0.0});
  return update(now, viewers);
}

ViewPlan ViewPlanner::update(Time now, std::span<const ViewerSample> input) {
  const auto& viewer = options_.viewer;
  double dt = 0;
  if (started_ && now > last_time_) dt = to_seconds(now - last_time_);
  if (!started_ || now > last_time_) last_time_ = now;

  // Who is here: fresh, lost but within the timeout (held), or gone; the owners from that.
  std::vector<SideOwnersInput> present;
  ipd_m_.clear();
  for (const ViewerSample& in : input) {
    const double age_s = now > in.stamp ? to_seconds(now - in.stamp) : 0.0;
    if (age_s > viewer.tracking_timeout_s) continue;
    present.push_back({in.id, in.eye_m, age_s > options_.lost_after_s});
    ipd_m_[in.id] = in.ipd_m;
  }
  owners_.update(now, dt, present);
  const auto& viewers = owners_.viewers();

  // Targets: an owned side follows its owner; a free side shows the other_side policy of the
  // other side's owner, or the default eye when nobody is tracked.
  std::array<Target, 2> t;
  for (Side side : {Side::kFront, Side::kBack}) {
    const int id = owners_.owner(side);
    Target& target = t[static_cast<size_t>(side)];
    target = {EyeSource::kSpectator, default_eye(viewer, side), 1.0, -1, -1, 0.0};
    if (id < 0) continue;
    const SideOwners::Viewer& v = viewers.at(id);
    target = {v.held ? EyeSource::kHeld : EyeSource::kTracked,
              clamp_to_side(v.eye_m, side, viewer.crossing_zone_m),
              1.0,
              id,
              id,
              ipd_m_.at(id)};
  }
  for (Side side : {Side::kFront, Side::kBack}) {
    Target& target = t[static_cast<size_t>(side)];
    const Target& o = t[static_cast<size_t>(other(side))];
    if (target.owner >= 0 || o.owner < 0) continue;
    switch (viewer.other_side) {
      case scenes::OtherSide::kSpectator:
        break;
      case scenes::OtherSide::kMirror:
        target.source = EyeSource::kMirror;
        target.eye_m = Vec3(o.eye_m.x(), o.eye_m.y(), -o.eye_m.z());
        target.follows = o.owner;
        break;
      case scenes::OtherSide::kOff:
        target.source = EyeSource::kOff;
        target.intensity = 0.0;
        break;
    }
  }

  ViewPlan plan;
  plan.time = now;
  const SideOwners::Viewer* first = nullptr;
  for (Side side : {Side::kFront, Side::kBack}) {
    const auto it = viewers.find(owners_.owner(side));
    if (it == viewers.end()) continue;
    if (!first || it->second.first_seen < first->first_seen) {
      first = &it->second;
      plan.tracked_side = side;
    }
  }
  for (size_t i = 0; i < 2; ++i) {
    SideState& s = state_[i];
    if (!started_) {
      s = {t[i].source, t[i].eye_m, t[i].intensity, t[i].eye_m, t[i].intensity, 1.0, t[i].follows};
    } else if (t[i].source != s.source || t[i].follows != s.follows) {
      // A new source or a new owner: ease from wherever the view is now, so nothing jumps.
      s.source = t[i].source;
      s.follows = t[i].follows;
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
    plan.views[i] = {s.eye_m, s.intensity, s.source, s.progress < 1.0, t[i].owner, t[i].ipd_m};
  }
  started_ = true;
  return plan;
}

}  // namespace fog::viewer
