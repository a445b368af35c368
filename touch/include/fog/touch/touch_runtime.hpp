// The touch daemon's core: a scan source feeds the pipeline on a worker thread, and each frame goes
// to the outputs (TUIO, uinput, the in-process event queue, a scan recording, debug snapshots).
// Outputs fail independently: one that cannot open is reported and the others keep running.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/touch/pipeline.hpp"
#include "fog/touch/scan.hpp"
#include "fog/touch/touch_config.hpp"
#include "fog/touch/touch_events.hpp"

namespace fog::touch {

struct TouchRuntimeStats {
  uint64_t scans = 0;          // processed
  uint64_t scans_dropped = 0;  // the worker fell behind by more than its queue
  uint64_t events = 0;
  uint64_t snapshots = 0;
  double mean_process_s = 0;  // pipeline + outputs per scan
  double max_process_s = 0;
  bool tuio = false, uinput = false, recording = false;  // outputs that are running
  uint64_t tuio_packets = 0;
  ScanStats source;
};

struct TouchRuntimeOptions {
  // Replays: the source waits for the worker instead of scans being dropped when it falls behind,
  // so every recorded scan reaches the pipeline (bit-identical events).
  bool lossless = false;
};

class TouchRuntime {
 public:
  // Called on the worker thread after each frame's outputs; must not block for long.
  using FrameCallback = std::function<void(const Scan&, const TouchFrame&)>;

  // `config.pipeline.film_size_m` must hold the film size. The map comes from the calibration file
  // or the placement (an error if neither loads). Outputs that fail to open are logged, listed in
  // output_errors() and skipped; an unwritable recording is an error (data would be lost).
  static Result<std::unique_ptr<TouchRuntime>> create(TouchConfig config, std::unique_ptr<ScanSource> source,
                                                      TouchRuntimeOptions options = {});
  ~TouchRuntime();
  TouchRuntime(const TouchRuntime&) = delete;
  TouchRuntime& operator=(const TouchRuntime&) = delete;

  // Not thread-safe with each other; call from one controlling thread.
  Status start();
  void stop();
  void set_frame_callback(FrameCallback callback);  // before start()

  // Thread-safe.
  TouchEventQueue& events();
  void relearn();
  TouchRuntimeStats stats() const;
  const std::vector<std::string>& output_errors() const;
  int tuio_port() const;  // the port TUIO sends to / listens on; 0 without TUIO

 private:
  struct Impl;
  explicit TouchRuntime(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Every touch output and where it goes, for the start line of `fogscreen touch` and `run`:
// "TUIO udp 127.0.0.1:3333, uinput multitouch \"fogscreen touch\" (/dev/uinput), recording
// scans.rec"; an output asked for but not open says so ("uinput not open (see above)"); "none"
// without outputs. Call after TouchRuntime::create (the TUIO port is the one actually used).
std::string describe_outputs(const TouchConfig& config, const TouchRuntime& runtime);

}  // namespace fog::touch
