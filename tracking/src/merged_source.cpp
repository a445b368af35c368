#include <mutex>

#include "fog/tracking/head_source.hpp"

namespace fog::tracking {
namespace {

class MergedSource final : public HeadSource {
 public:
  explicit MergedSource(std::vector<std::unique_ptr<HeadSource>> sources) : sources_(std::move(sources)) {}
  ~MergedSource() override { stop(); }

  Status start(SampleCallback on_sample) override {
    callback_ = std::move(on_sample);
    for (size_t i = 0; i < sources_.size(); ++i) {
      const int index = int(i);
      Status st = sources_[i]->start([this, index](const HeadSample& raw) {
        HeadSample s = raw;
        if (s.target < 0) s.target = index;
        std::lock_guard lock(mutex_);
        if (callback_) callback_(s);
      });
      if (!st) {
        for (size_t j = 0; j < i; ++j) sources_[j]->stop();
        return st;
      }
    }
    return Status::Ok();
  }
  void stop() override {
    for (auto& s : sources_) s->stop();
  }
  SourceStats stats() const override {
    SourceStats sum;
    sum.connected = true;
    for (const auto& s : sources_) {
      const SourceStats c = s->stats();
      sum.received += c.received;
      sum.rejected += c.rejected;
      for (const auto& [k, n] : c.rejected_by_reason) sum.rejected_by_reason[k] += n;
      for (const auto& [k, n] : c.dropped_by_reason) sum.dropped_by_reason[k] += n;
      sum.rate_hz += c.rate_hz;
      sum.connected = sum.connected && c.connected;
    }
    return sum;
  }
  std::string describe() const override {
    std::string out;
    for (const auto& s : sources_) out += (out.empty() ? "" : " + ") + s->describe();
    return out;
  }
  SampleFrame frame() const override { return sources_.front()->frame(); }
  const HeadSource* child(size_t i) const { return i < sources_.size() ? sources_[i].get() : nullptr; }

 private:
  std::vector<std::unique_ptr<HeadSource>> sources_;
  std::mutex mutex_;
  SampleCallback callback_;
};

}  // namespace

const HeadSource* merged_source_child(const HeadSource& merged, size_t index) {
  const auto* m = dynamic_cast<const MergedSource*>(&merged);
  return m ? m->child(index) : nullptr;
}

std::unique_ptr<HeadSource> make_merged_source(std::vector<std::unique_ptr<HeadSource>> sources) {
  return std::make_unique<MergedSource>(std::move(sources));
}

}  // namespace fog::tracking
