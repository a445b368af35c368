#include "fog/core/side_owners.hpp"

#include <cmath>

namespace fog {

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

void SideOwners::reset() {
  viewers_.clear();
  own_ = {};
}

std::optional<Side> SideOwners::owned_by(int id) const {
  for (Side side : {Side::kFront, Side::kBack})
    if (owner(side) == id) return side;
  return std::nullopt;
}

double SideOwners::score(const Viewer& v) const {
  switch (options_.policy) {
    case OwnerPolicy::kNearest:
      return std::abs(v.eye_m.z());
    case OwnerPolicy::kCentre:
      return std::abs(v.eye_m.x());
    case OwnerPolicy::kFirst:
      return to_seconds(v.first_seen.time_since_epoch());
  }
  return 0;
}

void SideOwners::update(Time now, double dt_s, std::span<const SideOwnersInput> input) {
  std::map<int, Viewer> present;
  for (const SideOwnersInput& in : input) {
    const auto old = viewers_.find(in.id);
    Viewer v;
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
    v.held = in.held;
    present[in.id] = v;
  }
  viewers_ = std::move(present);
  for (Side side : {Side::kFront, Side::kBack}) assign(side, dt_s);
}

void SideOwners::assign(Side side, double dt_s) {
  Ownership& own = own_[static_cast<size_t>(side)];
  const auto owner_it = viewers_.find(own.owner);
  const bool owner_here = owner_it != viewers_.end() && owner_it->second.side == side;
  if (!owner_here) {
    // A free side: the best viewer on it, a fresh one before a held one. Nobody is barred from a
    // free side.
    own = {};
    const Viewer* best = nullptr;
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
  const Viewer& owner = owner_it->second;
  const double margin = options_.policy == OwnerPolicy::kFirst ? 0.0 : options_.hysteresis_m;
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
    own.challenge_s += dt_s;
  }
  if (own.challenge_s >= options_.dwell_s) own = {.owner = best};
}

}  // namespace fog
