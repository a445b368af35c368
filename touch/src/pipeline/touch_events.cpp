#include "fog/touch/touch_events.hpp"

#include <cstring>

namespace fog::touch {

const char* to_string(TouchEventType type) {
  switch (type) {
    case TouchEventType::kDown:
      return "down";
    case TouchEventType::kMove:
      return "move";
    case TouchEventType::kUp:
      return "up";
    case TouchEventType::kBody:
      return "body";
  }
  return "?";
}

namespace {

template <class T>
void put(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

int64_t to_ns(Time t) { return std::chrono::duration_cast<std::chrono::nanoseconds>(t.time_since_epoch()).count(); }

}  // namespace

std::string serialize_events(const std::vector<TouchEvent>& events) {
  std::string out;
  out.reserve(events.size() * 96);
  for (const auto& e : events) {
    put<uint8_t>(out, static_cast<uint8_t>(e.type));
    put<uint32_t>(out, e.id);
    put(out, e.position_m.x());
    put(out, e.position_m.y());
    put(out, e.position_norm.x());
    put(out, e.position_norm.y());
    put(out, e.velocity_mps.x());
    put(out, e.velocity_mps.y());
    put(out, e.size_m);
    put<int64_t>(out, to_ns(e.scan_stamp));
    put<uint64_t>(out, e.scan_sequence);
    put<int64_t>(out, to_ns(e.event_stamp));
  }
  return out;
}

void TouchEventQueue::push(const std::vector<TouchEvent>& events) {
  std::lock_guard lock(mutex_);
  for (const auto& e : events) {
    if (events_.size() >= capacity_) {
      events_.pop_front();
      ++dropped_;
    }
    events_.push_back(e);
  }
}

std::vector<TouchEvent> TouchEventQueue::drain() {
  std::lock_guard lock(mutex_);
  std::vector<TouchEvent> out(events_.begin(), events_.end());
  events_.clear();
  return out;
}

uint64_t TouchEventQueue::dropped() const {
  std::lock_guard lock(mutex_);
  return dropped_;
}

}  // namespace fog::touch
