// Touch events as the viewer and the outputs consume them: down/move/up of tracked contacts in the
// screen frame S (metres) and in normalised screen coordinates, plus bodies walking through the
// scan plane, reported apart so they never act as touches. The queue hands events from the touch
// thread to the render loop without making either wait.
#pragma once

#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"

namespace fog::touch {

enum class TouchEventType : uint8_t {
  kDown,  // a contact was seen in enough consecutive scans (debounced)
  kMove,  // once per scan for every live contact after its down
  kUp,    // missed for enough scans, or hidden behind another contact longer than the hold time
  kBody,  // a body crossing the scan plane (once per scan while present); never a touch
};
const char* to_string(TouchEventType type);

struct TouchEvent {
  TouchEventType type = TouchEventType::kDown;
  uint32_t id = 0;                    // stable per contact from down to up, from 1; 0 for bodies
  Vec2 position_m = Vec2::Zero();     // in S (film plane x, y), 1-euro smoothed
  Vec2 position_norm = Vec2::Zero();  // 0..1 across the film, origin top-left seen from the front
  Vec2 velocity_mps = Vec2::Zero();   // in S
  double size_m = 0;                  // contact width along the scan
  Time scan_stamp{};                  // arrival of the scan the event comes from
  uint64_t scan_sequence = 0;
  Time event_stamp{};  // when the pipeline made it (the scan stamp on replay)
  // No side: which face of the film a touch came from is the runtime's decision (the view plan's
  // tracked side, else the scan plane's side), not the scanner's.
};

// Canonical bytes of an event list (every field, fixed width, little-endian): replays compare it.
std::string serialize_events(const std::vector<TouchEvent>& events);

// Bounded multi-producer multi-consumer queue. Thread-safe; push never blocks on a consumer.
class TouchEventQueue {
 public:
  explicit TouchEventQueue(size_t capacity = 4096) : capacity_(capacity) {}
  // Appends; when full the oldest events are dropped and counted (a stalled consumer must not
  // grow memory without bound).
  void push(const std::vector<TouchEvent>& events);
  // Everything queued so far, oldest first.
  std::vector<TouchEvent> drain();
  uint64_t dropped() const;

 private:
  mutable std::mutex mutex_;
  std::deque<TouchEvent> events_;
  size_t capacity_;
  uint64_t dropped_ = 0;
};

}  // namespace fog::touch
