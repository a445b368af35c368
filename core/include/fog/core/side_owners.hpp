// Who owns each side of the film: of the tracked viewers on a side, the one the policy prefers,
// kept with hysteresis so that two people at similar distance do not make the view jump between
// them; a viewer who walks through the film into a side somebody owns does not take it. The view
// planner (fog::viewer) eases the eyes on top of these rules; `fogscreen track` prints them without
// loading the renderer. Deterministic: depends only on the viewers and the times given. Not
// thread-safe.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <span>
#include <string>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"

namespace fog {

// Which of the viewers on a side owns its view.
enum class OwnerPolicy {
  kNearest,  // nearest the film (smallest |z|)
  kFirst,    // longest-standing (seen first)
  kCentre,   // nearest the film's centre line (smallest |x|)
};
const char* to_string(OwnerPolicy policy);
// "nearest", "first", "centre"; nullopt for anything else.
std::optional<OwnerPolicy> owner_policy_from_string(const std::string& name);

struct SideOwnersOptions {
  OwnerPolicy policy = OwnerPolicy::kNearest;
  // A viewer takes a side from its owner only when better by this much (nearest: metres nearer the
  // film; centre: metres nearer the centre line; first: any earlier arrival) for dwell_s without
  // a break.
  double hysteresis_m = 0.25;
  double dwell_s = 1.0;
  double side_hysteresis_m = 0.02;  // a viewer's side switches once the eye is this far past z = 0
};

// A viewer present this frame.
struct SideOwnersInput {
  int id = 0;
  Vec3 eye_m = Vec3::Zero();  // in S
  bool held = false;          // its sample is stale (lost for a moment): it keeps a side it owns
                              // but neither challenges nor is preferred on a free side
};

class SideOwners {
 public:
  struct Viewer {
    Time first_seen{};
    Side side = Side::kFront;  // with side_hysteresis_m
    Vec3 eye_m = Vec3::Zero();
    bool held = false;
    int blocked_by = -1;  // walked into a side owned by this viewer: may not challenge it
  };

  explicit SideOwners(SideOwnersOptions options = {}) : options_(options) {}
  // The viewers present at `now` (ids unique; one missing has left), `dt_s` after the last call.
  // Each side is owned by one of the viewers on it; an owner who walks through the film takes the
  // other side only when that side has no owner (else its owner keeps it, and the walker cannot
  // challenge that owner until it leaves).
  void update(Time now, double dt_s, std::span<const SideOwnersInput> viewers);
  int owner(Side side) const { return own_[static_cast<size_t>(side)].owner; }  // -1: none
  const std::map<int, Viewer>& viewers() const { return viewers_; }
  // The side `id` owns, if any.
  std::optional<Side> owned_by(int id) const;
  void reset();

 private:
  struct Ownership {
    int owner = -1;
    int challenger = -1;
    double challenge_s = 0;  // how long `challenger` has been better by the hysteresis
  };
  double score(const Viewer& v) const;  // lower is better
  void assign(Side side, double dt_s);

  SideOwnersOptions options_;
  std::map<int, Viewer> viewers_;
  std::array<Ownership, 2> own_;
};

}  // namespace fog
