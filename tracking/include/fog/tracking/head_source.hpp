// The one interface every head tracker sits behind (camera, opentrack, VRPN, simulated path,
// replay). A source runs its own thread and hands each accepted sample to a callback; it counts
// what it rejects (malformed packets, absurd values) and never blocks the consumer.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/tracking/head_sample.hpp"

namespace fog::tracking {

struct SourceStats {
  uint64_t received = 0;                               // samples delivered to the callback
  uint64_t rejected = 0;                               // inputs dropped (sum of rejected_by_reason)
  std::map<std::string, uint64_t> rejected_by_reason;  // "size", "not-finite", "out-of-range", ...
  std::map<std::string, uint64_t> dropped_by_reason;   // connections given up: "idle-timeout", "closed", ...
  double rate_hz = 0;                                  // delivered samples per second over the last ~2 s
  bool connected = false;                              // device open / peer connected / socket bound
};

// "size 3, not-finite 1" (most frequent first; empty for no counts), for `fogscreen track` and the HUD.
std::string describe_reason_counts(const std::map<std::string, uint64_t>& counts);

using SampleCallback = std::function<void(const HeadSample&)>;

class HeadSource {
 public:
  HeadSource() = default;
  HeadSource(const HeadSource&) = delete;
  HeadSource& operator=(const HeadSource&) = delete;
  virtual ~HeadSource() = default;

  // Opens the device / binds the socket and starts the source thread, which calls `on_sample`
  // for every accepted sample (from that thread; the callback must be quick and must not call
  // stop()). Fails (with the device, address or file named) when the source cannot be opened;
  // a source that is already running fails too. Call from one thread only.
  virtual Status start(SampleCallback on_sample) = 0;
  // Stops the thread; no callback runs after stop() returns. Idempotent; the destructor calls it.
  virtual void stop() = 0;
  // Thread-safe snapshot of the counters.
  virtual SourceStats stats() const = 0;
  // One line for logs and `fogscreen track`: "opentrack UDP 127.0.0.1:4242".
  virtual std::string describe() const = 0;
  // The frame of the delivered positions.
  virtual SampleFrame frame() const { return SampleFrame::kTracker; }
};

// Runs several sources as one (one viewer each: opentrack ports, eye paths). A sample without a
// target gets the index of its source as target. Callbacks from the children's threads are
// serialised (one at a time). start() fails, and stops those already started, when any child
// fails; stats() sums the children's (connected: all are); frame() is the first child's, and all
// children must deliver in that frame. `sources` must not be empty.
std::unique_ptr<HeadSource> make_merged_source(std::vector<std::unique_ptr<HeadSource>> sources);
// Child `index` of a merged source (nullptr for another source or an index out of range).
const HeadSource* merged_source_child(const HeadSource& merged, size_t index);

}  // namespace fog::tracking
