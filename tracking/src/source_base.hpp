// Shared plumbing of the sources: counters (thread-safe), delivery to the callback, a stop flag
// with an eventfd that wakes a thread blocked in poll(), and the source thread itself.
#pragma once

#include <atomic>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "fog/tracking/head_source.hpp"

namespace fog::tracking::detail {

class StatsCounter {
 public:
  void delivered(Time stamp);
  void reject(const std::string& reason);
  void set_connected(bool connected) { connected_ = connected; }
  SourceStats snapshot() const;

 private:
  mutable std::mutex mutex_;
  SourceStats stats_;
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
