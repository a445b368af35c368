#include "source_base.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <cmath>

namespace fog::tracking::detail {
namespace {
constexpr double kRateWindowS = 2.0;  // rate_hz averages over this window
}

void StatsCounter::delivered(Time stamp) {
  std::lock_guard lock(mutex_);
  ++stats_.received;
  recent_.push_back(stamp);
  while (!recent_.empty() && to_seconds(stamp - recent_.front()) > kRateWindowS) recent_.pop_front();
}

void StatsCounter::reject(const std::string& reason) {
  std::lock_guard lock(mutex_);
  ++stats_.rejected;
  ++stats_.rejected_by_reason[reason];
}

SourceStats StatsCounter::snapshot() const {
  std::lock_guard lock(mutex_);
  SourceStats s = stats_;
  s.connected = connected_.load();
  if (recent_.size() >= 2) {
    double span = to_seconds(recent_.back() - recent_.front());
    if (span > 0) s.rate_hz = double(recent_.size() - 1) / span;
  }
  return s;
}

SourceBase::SourceBase() { wake_fd_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK); }

SourceBase::~SourceBase() {
  // Derived classes call stop() in their destructors (run() uses their members); this is a
  // last guard for sources that never started.
  SourceBase::stop();
  if (wake_fd_ >= 0) ::close(wake_fd_);
}

Status SourceBase::launch(SampleCallback on_sample) {
  if (thread_.joinable()) return Error(describe() + ": already started");
  if (wake_fd_ < 0) return Error(describe() + ": cannot create an eventfd");
  uint64_t drain;
  while (::read(wake_fd_, &drain, sizeof drain) > 0) {
  }
  stop_ = false;
  callback_ = std::move(on_sample);
  thread_ = std::thread([this] { run(); });
  return Status::Ok();
}

void SourceBase::stop() {
  if (!thread_.joinable()) return;
  stop_ = true;
  uint64_t one = 1;
  [[maybe_unused]] auto n = ::write(wake_fd_, &one, sizeof one);
  thread_.join();
  counter_.set_connected(false);
}

bool SourceBase::sleep_for(double seconds) {
  if (stop_requested()) return false;
  pollfd p{wake_fd_, POLLIN, 0};
  int ms = int(std::ceil(std::max(0.0, seconds) * 1000));
  ::poll(&p, 1, ms);
  return !stop_requested();
}

void SourceBase::deliver(const HeadSample& s) {
  counter_.delivered(s.stamp);
  if (callback_) callback_(s);
}

}  // namespace fog::tracking::detail
