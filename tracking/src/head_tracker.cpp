#include "fog/tracking/head_tracker.hpp"

namespace fog::tracking {

HeadTracker::HeadTracker(std::unique_ptr<HeadSource> source, HeadFilterOptions options)
    : source_(std::move(source)), filter_(options) {}

HeadTracker::~HeadTracker() { stop(); }

Status HeadTracker::start(SampleCallback on_filtered) {
  SampleFrame frame = source_->frame();
  return source_->start([this, frame, cb = std::move(on_filtered)](const HeadSample& raw) {
    std::optional<HeadSample> out;
    {
      std::lock_guard lock(mutex_);
      out = filter_.update(raw, frame);
    }
    if (out && cb) cb(*out);
  });
}

void HeadTracker::stop() { source_->stop(); }

std::optional<HeadSample> HeadTracker::at(Time t) const {
  std::lock_guard lock(mutex_);
  return filter_.predict(t);
}

bool HeadTracker::tracking(Time t) const {
  std::lock_guard lock(mutex_);
  return filter_.tracking(t);
}

HeadFilterStats HeadTracker::filter_stats() const {
  std::lock_guard lock(mutex_);
  return filter_.stats();
}

}  // namespace fog::tracking
