// Test helper: collects the samples a HeadSource delivers on its thread, and waits for them.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "fog/core/time.hpp"
#include "fog/tracking/head_source.hpp"

namespace fog::test {

class Collector {
 public:
  tracking::SampleCallback callback() {
    return [this](const tracking::HeadSample& s) {
      std::lock_guard lock(m_);
      samples_.push_back(s);
      cv_.notify_all();
    };
  }
  // Every sample so far, once there are at least `n` or after `timeout_s` (generous: the CI
  // machine is a loaded 2-core box).
  std::vector<tracking::HeadSample> wait_for(size_t n, double timeout_s = 20) {
    std::unique_lock lock(m_);
    cv_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return samples_.size() >= n; });
    return samples_;
  }
  size_t size() {
    std::lock_guard lock(m_);
    return samples_.size();
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::vector<tracking::HeadSample> samples_;
};

// Network tests wait this long at most for a peer or a count: generous, the CI machine is a loaded
// 2-core box (no timing is asserted).
constexpr double kWaitS = 20;

// Polls `pred` every 5 ms until it holds or kWaitS passed.
template <class Pred>
bool eventually(Pred pred) {
  auto deadline = now() + from_seconds(kWaitS);
  while (now() < deadline) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

}  // namespace fog::test
