// Several viewers from one source: each raw sample is given to a persistent viewer (by the id a
// replay carries, by the source's target — marker id, sensor, port, path —, else by position
// continuity), and every viewer has its own HeadFilter (1-euro, jump rejection, prediction).
// Ids survive short dropouts: a lost viewer is found again near where it was for forget_after_s.
// Deterministic given the samples; not thread-safe (HeadTracker wraps it with a lock).
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "fog/tracking/head_filter.hpp"

namespace fog::tracking {

struct MultiHeadOptions {
  HeadFilterOptions filter;  // every viewer's filter (tracker_to_screen included)
  int max_viewers = 1;       // most viewers tracked at once; a head beyond them goes to the nearest
                             // viewer, whose filter rejects it as a jump (or re-seeds once confirmed:
                             // with 1, exactly the single-viewer behaviour of HeadFilter)
  // Viewer i (id i) is the head whose source target is fixed_targets[i] (two VRPN sensors, two
  // marker ids); samples with another target are refused. Empty: ids in order of appearance.
  std::vector<int> fixed_targets;
  int confirm_samples = 1;      // a head told apart only by position becomes a viewer (gets an id)
                                // after this many samples in a row (camera-face: false detections)
  double forget_after_s = 2.0;  // a lost viewer keeps its id this long; a head appearing within
                                // the jump gate of its last position gets the id back
  // Weight of the source frame's z in the position match (distances are taken in the source's own
  // frame). A face's depth comes from its box width, which doubles when a head turns: the camera
  // face source uses 0.25, so two faces are told apart mostly by where they are in the image.
  double depth_weight = 1.0;
};

struct MultiHeadStats {
  uint64_t refused_target = 0;  // samples whose target is not in fixed_targets
  uint64_t new_viewers = 0;     // ids handed out
  uint64_t regained = 0;        // lost viewers found again by position (id kept)
};

// A viewer as the render loop sees it at one display time.
struct TrackedViewer {
  int id = 0;
  int target = -1;    // source target (-1: none)
  Time first_seen{};  // stamp of the viewer's first accepted sample (for "longest-standing")
  HeadSample sample;  // predicted sample in S at the asked time (viewer_id, target set)
};

class MultiHeadFilter {
 public:
  explicit MultiHeadFilter(MultiHeadOptions options = {});

  // Feeds one raw sample (in `frame`); several samples of one camera frame share a stamp and go
  // to different viewers. Returns the filtered sample in S with viewer_id set, or nullopt when it
  // was refused (unknown target, not yet confirmed, outlier, non-increasing stamp).
  std::optional<HeadSample> update(const HeadSample& raw, SampleFrame frame = SampleFrame::kTracker);
  // Every viewer tracked at `t` (HeadFilter::tracking), predicted to `t`, ordered by id.
  std::vector<TrackedViewer> predict(Time t) const;
  // The longest-standing viewer tracked at `t` (earliest first_seen, then lowest id): the one a
  // single-viewer consumer follows. nullopt while nobody is tracked.
  std::optional<int> primary(Time t) const;
  // That viewer's predicted sample (HeadFilter::predict), or nullopt.
  std::optional<HeadSample> predict_primary(Time t) const;
  // The filter of viewer `id` (nullptr when unknown or forgotten).
  const HeadFilter* filter(int id) const;
  // Sum over viewers (forgotten ones included) of the per-viewer filter counters.
  HeadFilterStats filter_stats() const;
  const MultiHeadStats& stats() const { return stats_; }
  const MultiHeadOptions& options() const { return options_; }
  void reset();

 private:
  struct Track {
    int id = -1;  // -1 while not confirmed
    int target = -1;
    HeadFilter filter;
    Time first_seen{};
    std::optional<HeadSample> last_raw;  // newest accepted raw sample, in S
    Vec3 last_source_m = Vec3::Zero();   // the same sample's position in the source's frame
    int pending = 0;                     // samples seen while unconfirmed
  };
  Track* find_by_target(int target);
  Track* find_by_position(const HeadSample& s, const Vec3& source_m);
  double match_distance(const Track& t, const Vec3& source_m) const;
  Track& add(int id, int target, const HeadSample& s);
  void prune(Time t);
  int active_count(Time t) const;

  MultiHeadOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
  HeadFilterStats retired_;  // counters of forgotten tracks
  MultiHeadStats stats_;
};

}  // namespace fog::tracking
