#include "source_base.hpp"

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "fog/core/log.hpp"

namespace fog::tracking {

std::string describe_reason_counts(const std::map<std::string, uint64_t>& counts) {
  std::vector<std::pair<std::string, uint64_t>> sorted(counts.begin(), counts.end());
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.second > b.second; });
  std::string out;
  for (const auto& [reason, n] : sorted) {
    if (!out.empty()) out += ", ";
    out += reason + " " + std::to_string(n);
  }
  return out;
}

}  // namespace fog::tracking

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

void StatsCounter::set_label(std::string label) {
  std::lock_guard lock(mutex_);
  label_ = std::move(label);
}

void StatsCounter::reject(const std::string& reason, const std::string& detail) {
  std::lock_guard lock(mutex_);
  ++stats_.rejected;
  const uint64_t count = ++stats_.rejected_by_reason[reason];
  log_rate_limited("reject/" + reason, "input rejected", reason, count, detail);
}

void StatsCounter::dropped(const std::string& reason, const std::string& detail) {
  std::lock_guard lock(mutex_);
  const uint64_t count = ++stats_.dropped_by_reason[reason];
  log_rate_limited("drop/" + reason, "connection dropped", reason, count, detail);
}

void StatsCounter::log_rate_limited(const std::string& key, const char* what, const std::string& reason, uint64_t count,
                                    const std::string& detail) {
  const Time t = now();
  auto [it, first] = reason_logs_.try_emplace(key);
  ReasonLog& r = it->second;
  if (first) {
    log().warn("{}: {} ({}){}{}; more are counted and reported at most every {:.0f} s", label_, what, reason,
               detail.empty() ? "" : ": ", detail, kRejectLogIntervalS);
  } else if (to_seconds(t - r.last_logged) >= kRejectLogIntervalS) {
    log().warn("{}: {} ({}) {} times in all, {} since the last report{}{}", label_, what, reason, count,
               count - r.logged_count, detail.empty() ? "" : "; last: ", detail);
  } else {
    return;
  }
  r.last_logged = t;
  r.logged_count = count;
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
  counter_.set_label(describe());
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
