// Two-sided view planning: per frame, from the newest head sample, decides which view (front/back)
// follows the tracked eye, what the other side shows (viewer.other_side), and eases eye positions
// when the viewer crosses the film, when tracking is lost, times out, or comes back — so no view
// ever jumps. Deterministic: the plan depends only on the samples and the frame times given.
#pragma once

#include <array>
#include <optional>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"
#include "fog/scenes/installation.hpp"

namespace fog::viewer {

// One head-tracker sample: the eye midpoint in S and when it arrived (steady clock).
struct HeadSample {
  Time stamp{};
  Vec3 eye_m = Vec3::Zero();
};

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
};

struct ViewPlan {
  Time time{};
  std::array<PlannedView, 2> views;  // indexed by static_cast<size_t>(Side)
  std::optional<Side> tracked_side;  // the side the tracked (or held) viewer is on
  const PlannedView& view(Side side) const { return views[static_cast<size_t>(side)]; }
  PlannedView& view(Side side) { return views[static_cast<size_t>(side)]; }
};

struct ViewPlannerOptions {
  scenes::ViewerConfig viewer;      // defaults, other_side, crossing_zone_m, ease_time_s, timeout
  double lost_after_s = 0.25;       // a sample older than this counts as lost (tracker stalled)
  double side_hysteresis_m = 0.02;  // the tracked side switches once the eye is this far past z = 0
};

class ViewPlanner {
 public:
  explicit ViewPlanner(ViewPlannerOptions options);

  // The plan for a frame at `now` from the newest sample (nullopt: none ever arrived). Frame times
  // must not decrease (an earlier `now` is treated as no time passing). Not thread-safe: call
  // from the render loop.
  ViewPlan update(Time now, const std::optional<HeadSample>& newest);
  // Forgets all history (next update starts without easing).
  void reset();

  // The steady-state plan for one eye (or none) without any history or easing: what `fogscreen
  // render` uses for a single frame. Thread-safe (pure).
  static ViewPlan plan_static(const ViewPlannerOptions& options, const std::optional<Vec3>& eye_m, Time time = {});

 private:
  struct SideState {
    EyeSource source = EyeSource::kSpectator;
    Vec3 eye_m = Vec3::Zero();  // last output
    double intensity = 1.0;
    Vec3 from_eye_m = Vec3::Zero();  // transition start
    double from_intensity = 1.0;
    double progress = 1.0;  // 0..1, 1 = transition done
  };

  ViewPlannerOptions options_;
  bool started_ = false;
  Time last_time_{};
  std::optional<Side> side_;  // side of the tracked viewer, with hysteresis
  std::optional<Vec3> last_eye_m_;
  std::array<SideState, 2> state_;
};

}  // namespace fog::viewer
