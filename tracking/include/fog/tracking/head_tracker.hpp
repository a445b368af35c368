// The head-tracking pipeline the runtime uses: a source, the per-viewer filters and the hand-over
// to the render loop. The source thread filters each sample and publishes it; the render loop asks
// for the predicted eyes at its display time without ever waiting on the source.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/head_source.hpp"
#include "fog/tracking/multi_head_filter.hpp"

namespace fog::tracking {

class HeadTracker {
 public:
  // Which filtered samples start()'s callback sees.
  enum class Deliver {
    kPrimary,  // only the primary viewer's (MultiHeadFilter::primary): a single-viewer consumer
    kEvery,    // every viewer's, each with its viewer_id
  };

  // One viewer (options.max_viewers = 1): the single-viewer pipeline.
  HeadTracker(std::unique_ptr<HeadSource> source, HeadFilterOptions options);
  HeadTracker(std::unique_ptr<HeadSource> source, MultiHeadOptions options);
  ~HeadTracker();
  HeadTracker(const HeadTracker&) = delete;
  HeadTracker& operator=(const HeadTracker&) = delete;

  // Starts the source; `on_filtered` (optional) is called on the source thread with filtered
  // samples in S (for recording or printing), as `deliver` says. Fails as HeadSource::start does.
  Status start(SampleCallback on_filtered = {}, Deliver deliver = Deliver::kPrimary);
  void stop();
  // Predicted eye in S at display time `t` of the primary viewer (the longest-standing one
  // tracked), or nullopt while nothing is tracked (never blocks for longer than a copy).
  // Thread-safe.
  std::optional<HeadSample> at(Time t) const;
  // Every viewer tracked at `t`, predicted to `t`, ordered by id. Thread-safe.
  std::vector<TrackedViewer> viewers(Time t) const;
  bool tracking(Time t) const;
  SourceStats source_stats() const { return source_->stats(); }
  HeadFilterStats filter_stats() const;
  MultiHeadStats viewer_stats() const;
  const HeadSource& source() const { return *source_; }

 private:
  std::unique_ptr<HeadSource> source_;
  mutable std::mutex mutex_;
  MultiHeadFilter filter_;
};

}  // namespace fog::tracking
