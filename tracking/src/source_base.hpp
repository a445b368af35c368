// Shared plumbing of the sources: counters (thread-safe), delivery to the callback, a stop flag
// with an eventfd that wakes a thread blocked in poll(), and the source thread itself.
#pragma once

#include <atomic>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "fog/tracking/head_source.hpp"

namespace fog::tracking::detail {

// Counts deliveries and rejections. Each rejection reason is logged (warn) the first time it
// occurs, with `detail` when given, then at most once per kRejectLogIntervalS with its count, so a
// flood of garbage costs a line every few seconds, not one per packet.
class StatsCounter {
 public:
  static constexpr double kRejectLogIntervalS = 10.0;
  void set_label(std::string label);  // names the source in log lines
  void delivered(Time stamp);
  void reject(const std::string& reason, const std::string& detail = {});
  // A connection given up (silent peer, peer closed, broken stream); logged the same way.
  void dropped(const std::string& reason, const std::string& detail = {});
  void set_connected(bool connected) { connected_ = connected; }
  SourceStats snapshot() const;

 private:
  struct ReasonLog {
    Time last_logged{};
    uint64_t logged_count = 0;  // count at the last log line
  };
  mutable std::mutex mutex_;
  std::string label_ = "tracking source";
  SourceStats stats_;
  std::map<std::string, ReasonLog> reason_logs_;  // keyed "reject/<reason>", "drop/<reason>"
  void log_rate_limited(const std::string& key, const char* what, const std::string& reason, uint64_t count,
                        const std::string& detail);
  std::deque<Time> recent_;  // stamps of the last kRateWindow
  std::atomic<bool> connected_{false};
};

// Runs `body` on its own thread until stop(); body polls stop_requested() / waits on wake_fd().
class SourceBase : public HeadSource {
 public:
  SourceBase();
  ~SourceBase() override;
  void stop() override;
  SourceStats stats() const override { return counter_.snapshot(); }

 protected:
  // Starts the thread running run(); fails if already running.
  Status launch(SampleCallback on_sample);
  virtual void run() = 0;
  bool stop_requested() const { return stop_.load(); }
  int wake_fd() const { return wake_fd_; }
  // Waits up to `seconds` or until stop(); returns false when stopping.
  bool sleep_for(double seconds);
  void deliver(const HeadSample& s);
  StatsCounter counter_;

 private:
  SampleCallback callback_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  int wake_fd_ = -1;
};

}  // namespace fog::tracking::detail
