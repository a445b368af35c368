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

const char* to_string(OwnerPolicy policy) {
  switch (policy) {
    case OwnerPolicy::kNearest:
      return "nearest";
    case OwnerPolicy::kFirst:
      return "first";
    case OwnerPolicy::kCentre:
      return "centre";
  }
  return "?";
}

std::optional<OwnerPolicy> owner_policy_from_string(const std::string& name) {
  for (OwnerPolicy p : {OwnerPolicy::kNearest, OwnerPolicy::kFirst, OwnerPolicy::kCentre})
    if (name == to_string(p)) return p;
  return std::nullopt;
}

ViewPlanner::ViewPlanner(ViewPlannerOptions options) : options_(std::move(options)) {}

void ViewPlanner::reset() {
  started_ = false;
  viewers_.clear();
  own_ = {};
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

double ViewPlanner::score(const ViewerState& v) const {
  switch (options_.owner_policy) {
    case OwnerPolicy::kNearest:
      return std::abs(v.eye_m.z());
    case OwnerPolicy::kCentre:
      return std::abs(v.eye_m.x());
    case OwnerPolicy::kFirst:
      return to_seconds(v.first_seen.time_since_epoch());
  }
  return 0;
}

void ViewPlanner::assign(Side side, double dt) {
  Ownership& own = own_[static_cast<size_t>(side)];
  const auto owner_it = viewers_.find(own.owner);
  const bool owner_here = owner_it != viewers_.end() && owner_it->second.side == side;
  if (!owner_here) {
    // A free side: the best viewer on it, a fresh one before a held one. Nobody is barred from a
    // free side.
    own = {};
    const ViewerState* best = nullptr;
    for (auto& [id, v] : viewers_) {
      if (v.side != side) continue;
      if (!best || (best->held && !v.held) || (best->held == v.held && score(v) < score(*best))) {
        best = &v;
        own.owner = id;
      }
    }
    for (auto& [id, v] : viewers_)
      if (v.side == side) v.blocked_by = -1;
    return;
  }
  // Kept unless a challenger is better by the hysteresis without a break for the dwell time.
  const ViewerState& owner = owner_it->second;
  const double margin = options_.owner_policy == OwnerPolicy::kFirst ? 0.0 : options_.owner_hysteresis_m;
  int best = -1;
  double best_score = score(owner) - margin;
  for (auto& [id, v] : viewers_) {
    if (id == own.owner || v.side != side || v.held || v.blocked_by == own.owner) continue;
    const double sc = score(v);
    if (sc < best_score) {
      best_score = sc;
      best = id;
    }
  }
  if (best < 0) {
    own.challenger = -1;
    own.challenge_s = 0;
    return;
  }
  if (best != own.challenger) {
    own.challenger = best;
    own.challenge_s = 0;
  } else {
    own.challenge_s += dt;
  }
  if (own.challenge_s >= options_.owner_dwell_s) own = {.owner = best};
}

ViewPlan ViewPlanner::update(Time now, std::span<const ViewerSample> input) {
  const auto& viewer = options_.viewer;
  double dt = 0;
  if (started_ && now > last_time_) dt = to_seconds(now - last_time_);
  if (!started_ || now > last_time_) last_time_ = now;

  // Who is here: fresh, lost but within the timeout (held), or gone. Sides with hysteresis.
  std::map<int, ViewerState> present;
  for (const ViewerSample& in : input) {
    const double age_s = now > in.stamp ? to_seconds(now - in.stamp) : 0.0;
    if (age_s > viewer.tracking_timeout_s) continue;
    const auto old = viewers_.find(in.id);
    ViewerState v;
    if (old != viewers_.end()) {
      v = old->second;
      const double z = in.eye_m.z();
      if (v.side == Side::kFront && z < -options_.side_hysteresis_m) {
        v.side = Side::kBack;
      } else if (v.side == Side::kBack && z > options_.side_hysteresis_m) {
        v.side = Side::kFront;
      }
      if (v.side != old->second.side) {
        // Walked through the film into a side somebody owns: that owner keeps it.
        const int there = own_[static_cast<size_t>(v.side)].owner;
        v.blocked_by = there != in.id ? there : -1;
      }
    } else {
      v.first_seen = now;
      v.side = side_of_z(in.eye_m.z());
    }
    v.eye_m = in.eye_m;
    v.ipd_m = in.ipd_m;
    v.held = age_s > options_.lost_after_s;
    present[in.id] = v;
  }
  viewers_ = std::move(present);
  for (Side side : {Side::kFront, Side::kBack}) assign(side, dt);

  // Targets: an owned side follows its owner; a free side shows the other_side policy of the
  // other side's owner, or the default eye when nobody is tracked.
  std::array<Target, 2> t;
  for (Side side : {Side::kFront, Side::kBack}) {
    const int id = own_[static_cast<size_t>(side)].owner;
    Target& target = t[static_cast<size_t>(side)];
    target = {EyeSource::kSpectator, default_eye(viewer, side), 1.0, -1, -1, 0.0};
    if (id < 0) continue;
    const ViewerState& v = viewers_.at(id);
    target = {v.held ? EyeSource::kHeld : EyeSource::kTracked,
              clamp_to_side(v.eye_m, side, viewer.crossing_zone_m),
              1.0,
              id,
              id,
              v.ipd_m};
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
  const ViewerState* first = nullptr;
  for (Side side : {Side::kFront, Side::kBack}) {
    const auto it = viewers_.find(own_[static_cast<size_t>(side)].owner);
    if (it == viewers_.end()) continue;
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
