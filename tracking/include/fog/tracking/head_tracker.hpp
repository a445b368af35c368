// The head-tracking pipeline the runtime uses: a source, its filter and the hand-over to the
// render loop. The source thread filters each sample and publishes it; the render loop asks for
// the predicted eye at its display time without ever waiting on the source.
#pragma once

#include <memory>
#include <mutex>
#include <optional>

#include "fog/tracking/head_filter.hpp"
#include "fog/tracking/head_source.hpp"

namespace fog::tracking {

class HeadTracker {
 public:
  HeadTracker(std::unique_ptr<HeadSource> source, HeadFilterOptions options);
  ~HeadTracker();
  HeadTracker(const HeadTracker&) = delete;
  HeadTracker& operator=(const HeadTracker&) = delete;

  // Starts the source; `on_filtered` (optional) is called on the source thread with each filtered
  // sample in S (for recording or printing). Fails as HeadSource::start does.
  Status start(SampleCallback on_filtered = {});
  void stop();
  // Predicted eye in S at display time `t`, or nullopt while nothing is tracked (never blocks for
  // longer than a copy). Thread-safe.
  std::optional<HeadSample> at(Time t) const;
  bool tracking(Time t) const;
  SourceStats source_stats() const { return source_->stats(); }
  HeadFilterStats filter_stats() const;
  const HeadSource& source() const { return *source_; }

 private:
  std::unique_ptr<HeadSource> source_;
  mutable std::mutex mutex_;
  HeadFilter filter_;
};

}  // namespace fog::tracking
