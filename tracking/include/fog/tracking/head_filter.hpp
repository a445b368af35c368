// Turns raw source samples into the samples the renderer uses: tracker frame -> S, outlier
// rejection of jumps, 1-euro smoothing per axis, constant-velocity prediction by the pipeline's
// latency, and tracking-loss detection. Not thread-safe: one filter per source, fed from one
// thread (HeadTracker wraps it with a lock).
#pragma once

#include <cstdint>
#include <optional>

#include "fog/core/geometry.hpp"
#include "fog/core/one_euro.hpp"
#include "fog/tracking/head_sample.hpp"

namespace fog::tracking {

struct HeadFilterOptions {
  // 1-euro defaults tuned on the synthetic 60 Hz trajectories of tests/tracking (2 mm noise per
  // axis): at rest jitter drops 4.5x (3.5 -> 0.8 mm rms), walking at 1 m/s lags 1 cm (removed by
  // prediction_s), a 0.25 Hz sway keeps its shape within 6 mm rms. A higher beta trades rest
  // jitter for less lag (beta 40: 1.1 mm at rest, 4 mm lag).
  OneEuroParams one_euro{.min_cutoff_hz = 0.5, .beta = 10.0, .d_cutoff_hz = 1.0};
  double max_jump_m = 0.30;                   // a sample further than this from the last accepted one
                                              // (plus max_speed_mps * dt) is an outlier
  double max_speed_mps = 3.0;                 // fastest plausible head speed (a brisk walk through the film)
  int jump_confirm_samples = 3;               // that many consecutive outliers agreeing with each other
                                              // (within max_jump_m) are a real jump (a new viewer): re-seed
  double prediction_s = 0.0;                  // extrapolate by this latency (camera + render + projector)
  double max_extrapolation_s = 0.2;           // never extrapolate further past the newest sample
  double timeout_s = 0.5;                     // no accepted sample for this long: tracking is lost
  Mat4 tracker_to_screen = Mat4::Identity();  // applied to kTracker samples before filtering
};

struct HeadFilterStats {
  uint64_t accepted = 0;
  uint64_t rejected_jumps = 0;  // outliers dropped
  uint64_t reseeds = 0;         // confirmed jumps that restarted the filter
};

// A raw sample moved into S: position by `tracker_to_screen`, orientation by its rotation (any
// uniform scale divided out); kScreen samples are returned as they are. Side is not touched.
HeadSample to_screen(const HeadSample& raw, SampleFrame frame, const Mat4& tracker_to_screen);

class HeadFilter {
 public:
  explicit HeadFilter(HeadFilterOptions options = {});

  // Feeds one raw sample (in `frame`). Returns the filtered sample in S, or nullopt when the
  // sample was rejected as an outlier. Samples with non-increasing stamps are ignored (nullopt).
  std::optional<HeadSample> update(const HeadSample& raw, SampleFrame frame = SampleFrame::kTracker);
  // The predicted sample for display time `t`: the newest filtered position moved by the filtered
  // velocity over (t - newest stamp + prediction_s), capped at max_extrapolation_s. nullopt
  // before the first sample and once tracking is lost at `t`.
  std::optional<HeadSample> predict(Time t) const;
  // True when an accepted sample is younger than timeout_s at `t`.
  bool tracking(Time t) const;
  // Newest filtered sample (not predicted), regardless of timeout.
  std::optional<HeadSample> last() const { return last_; }
  Vec3 velocity_mps() const;
  const HeadFilterStats& stats() const { return stats_; }
  const HeadFilterOptions& options() const { return options_; }
  void reset();

 private:
  void seed(const HeadSample& s);
  HeadFilterOptions options_;
  OneEuroFilter axis_[3];
  std::optional<HeadSample> last_;       // filtered, in S
  std::optional<HeadSample> last_raw_;   // last accepted raw sample, in S
  std::optional<HeadSample> candidate_;  // first of a run of consecutive outliers
  // Velocity of the filtered position, low-passed at d_cutoff_hz. (OneEuroFilter::derivative()
  // is taken against the lagging filtered value, so it overestimates speed: fine for adapting
  // the cutoff, wrong for extrapolating.)
  Vec3 velocity_ = Vec3::Zero();
  int outlier_run_ = 0;
  HeadFilterStats stats_;
};

}  // namespace fog::tracking
