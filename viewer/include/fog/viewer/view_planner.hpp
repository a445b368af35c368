// Two-sided view planning: per frame, from the newest sample of every tracked viewer, gives each
// side an owner (the viewer on that side the policy prefers, kept with hysteresis), decides what a
// side without an owner shows (viewer.other_side), and eases eye positions whenever a view's owner
// or source changes: a viewer crossing the film, tracking lost, timed out or regained, a new
// owner — so no view ever jumps. Deterministic: the plan depends only on the samples and the
// frame times given.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/core/side_owners.hpp"
#include "fog/core/time.hpp"
#include "fog/scenes/installation.hpp"

namespace fog::viewer {

// One head-tracker sample: the eye midpoint in S and when it arrived (steady clock).
struct HeadSample {
  Time stamp{};
  Vec3 eye_m = Vec3::Zero();
};

// One tracked viewer's newest sample for a frame (the multi-viewer input).
struct ViewerSample {
  int id = 0;  // persistent viewer id (tracking's viewer_id)
  Time stamp{};
  Vec3 eye_m = Vec3::Zero();
  double ipd_m = 0;  // this viewer's IPD for stereo; 0: the installation's (viewer.ipd_m)
};

// Which of the viewers on a side owns its view (the rules live in core's SideOwners, so that
// light tools apply them too).
using fog::owner_policy_from_string;
using fog::OwnerPolicy;
using fog::to_string;

// Where a view's eye comes from in a plan.
enum class EyeSource {
  kTracked,    // the tracked eye (held at crossing_zone_m from the film while crossing)
  kHeld,       // tracking was lost less than tracking_timeout_s ago: the last tracked eye
  kSpectator,  // the side's default eye (other_side = spectator, or no viewer tracked)
  kMirror,     // the tracked (or held) eye reflected through z = 0
  kOff,        // other_side = off: the view fades to black
};
const char* to_string(EyeSource source);

struct PlannedView {
  Vec3 eye_m = Vec3::Zero();  // eye midpoint in S, always on the view's side
  double intensity = 1.0;     // 0 = black (off), 1 = full; eased like the eye
  EyeSource source = EyeSource::kSpectator;
  bool easing = false;  // a transition towards `source` is in progress
  int owner = -1;       // id of the viewer who owns this side (kTracked / kHeld); -1: none
  double ipd_m = 0;     // the owner's IPD (ViewerSample::ipd_m); 0: the installation's
};

struct ViewPlan {
  Time time{};
  std::array<PlannedView, 2> views;  // indexed by static_cast<size_t>(Side)
  std::optional<Side> tracked_side;  // the side the tracked (or held) viewer is on; with several, the
                                     // side of the longest-standing owner
  const PlannedView& view(Side side) const { return views[static_cast<size_t>(side)]; }
  PlannedView& view(Side side) { return views[static_cast<size_t>(side)]; }
};

struct ViewPlannerOptions {
  scenes::ViewerConfig viewer;      // defaults, other_side, crossing_zone_m, ease_time_s, timeout
  double lost_after_s = 0.25;       // a sample older than this counts as lost (tracker stalled)
  double side_hysteresis_m = 0.02;  // the tracked side switches once the eye is this far past z = 0
  OwnerPolicy owner_policy = OwnerPolicy::kNearest;
  // A viewer takes a side from its owner only when better by this much (nearest: metres nearer the
  // film; centre: metres nearer the centre line; first: any earlier arrival) for owner_dwell_s
  // without a break: two people at similar distance do not make the view jump between them.
  double owner_hysteresis_m = 0.25;
  double owner_dwell_s = 1.0;
};

class ViewPlanner {
 public:
  explicit ViewPlanner(ViewPlannerOptions options);

  // The plan for a frame at `now` from the newest sample (nullopt: none ever arrived). Frame times
  // must not decrease (an earlier `now` is treated as no time passing). Not thread-safe: call
  // from the render loop. The single-viewer call: the sample is viewer 0.
  ViewPlan update(Time now, const std::optional<HeadSample>& newest);
  // The plan from every tracked viewer's newest sample (ids unique; a viewer missing from the list
  // has left). Each side is owned by one of the viewers on it (owner_policy with hysteresis); an
  // owner who walks through the film takes the other side only when that side has no owner (else
  // its owner keeps it, and the walker cannot challenge that owner until it leaves); an owner
  // whose sample is older than lost_after_s is held, and gone after viewer.tracking_timeout_s.
  ViewPlan update(Time now, std::span<const ViewerSample> viewers);
  // Forgets all history (next update starts without easing).
  void reset();

  // The steady-state plan for one eye (or none) without any history or easing: what `fogscreen
  // render` uses for a single frame. Thread-safe (pure).
  static ViewPlan plan_static(const ViewPlannerOptions& options, const std::optional<Vec3>& eye_m, Time time = {});
  // The same for several eyes (viewer i is eyes_m[i]); thread-safe (pure).
  static ViewPlan plan_static(const ViewPlannerOptions& options, std::span<const Vec3> eyes_m, Time time = {});

 private:
  struct SideState {
    EyeSource source = EyeSource::kSpectator;
    Vec3 eye_m = Vec3::Zero();  // last output
    double intensity = 1.0;
    Vec3 from_eye_m = Vec3::Zero();  // transition start
    double from_intensity = 1.0;
    double progress = 1.0;  // 0..1, 1 = transition done
    int follows = -1;       // the viewer whose eye the target is (owner, or the mirrored one)
  };

  ViewPlannerOptions options_;
  bool started_ = false;
  Time last_time_{};
  SideOwners owners_;            // who is present (sides with hysteresis) and who owns a side
  std::map<int, double> ipd_m_;  // per viewer present: its IPD
  std::array<SideState, 2> state_;
};

}  // namespace fog::viewer
