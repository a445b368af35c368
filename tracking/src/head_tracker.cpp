#include "fog/tracking/head_tracker.hpp"

namespace fog::tracking {

HeadTracker::HeadTracker(std::unique_ptr<HeadSource> source, HeadFilterOptions options)
    : HeadTracker(std::move(source), MultiHeadOptions{.filter = options}) {}

HeadTracker::HeadTracker(std::unique_ptr<HeadSource> source, MultiHeadOptions options)
    : source_(std::move(source)), filter_(std::move(options)) {}

HeadTracker::~HeadTracker() { stop(); }

Status HeadTracker::start(SampleCallback on_filtered, Deliver deliver) {
  SampleFrame frame = source_->frame();
  return source_->start([this, frame, deliver, cb = std::move(on_filtered)](const HeadSample& raw) {
    std::optional<HeadSample> out;
    {
      std::lock_guard lock(mutex_);
      out = filter_.update(raw, frame);
      if (out && deliver == Deliver::kPrimary && filter_.primary(out->stamp) != out->viewer_id) out.reset();
    }
    if (out && cb) cb(*out);
  });
}

void HeadTracker::stop() { source_->stop(); }

std::optional<HeadSample> HeadTracker::at(Time t) const {
  std::lock_guard lock(mutex_);
  return filter_.predict_primary(t);
}

std::vector<TrackedViewer> HeadTracker::viewers(Time t) const {
  std::lock_guard lock(mutex_);
  return filter_.predict(t);
}

bool HeadTracker::tracking(Time t) const {
  std::lock_guard lock(mutex_);
  return filter_.primary(t).has_value();
}

HeadFilterStats HeadTracker::filter_stats() const {
  std::lock_guard lock(mutex_);
  return filter_.filter_stats();
}

MultiHeadStats HeadTracker::viewer_stats() const {
  std::lock_guard lock(mutex_);
  return filter_.stats();
}

}  // namespace fog::tracking
