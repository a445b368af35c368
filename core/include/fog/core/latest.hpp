// Hand-over of the newest value from a device thread to consumers (the render loop) without making
// either wait on the other for more than a copy: the producer overwrites, consumers read the newest.
// Thread-safe.
#pragma once

#include <cstdint>
#include <mutex>
#include <optional>

namespace fog {

template <class T>
class Latest {
 public:
  void publish(T value) {
    std::lock_guard lock(mutex_);
    value_ = std::move(value);
    ++version_;
  }
  // The newest value, or nullopt when nothing was published yet.
  std::optional<T> get() const {
    std::lock_guard lock(mutex_);
    return value_;
  }
  // Counts publications; a consumer compares it to see whether anything new arrived.
  uint64_t version() const {
    std::lock_guard lock(mutex_);
    return version_;
  }

 private:
  mutable std::mutex mutex_;
  std::optional<T> value_;
  uint64_t version_ = 0;
};

}  // namespace fog
