#include "fog/touch/touch_runtime.hpp"

#include <fmt/format.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "fog/core/log.hpp"
#include "fog/touch/debug_view.hpp"
#include "fog/touch/recording.hpp"
#include "fog/touch/tuio.hpp"
#include "fog/touch/uinput.hpp"

namespace fog::touch {
namespace {

// Scans waiting for the worker; beyond this the oldest are dropped (and counted) rather than
// letting latency grow. Recording happens on arrival, so no recorded scan is lost to this.
constexpr size_t kMaxQueuedScans = 64;

}  // namespace

struct TouchRuntime::Impl {
  TouchConfig config;
  std::unique_ptr<ScanSource> source;
  std::unique_ptr<TouchPipeline> pipeline;
  std::unique_ptr<TuioSender> tuio;
  std::unique_ptr<UinputDevice> uinput;
  std::unique_ptr<ScanRecorder> recorder;
  std::vector<std::string> output_errors;
  TouchEventQueue events;
  FrameCallback on_frame;

  mutable std::mutex mutex;
  std::condition_variable cv;
  std::condition_variable space;  // lossless mode: the source waits here for room
  std::deque<Scan> queue;
  bool stopping = false;
  std::thread worker;
  std::atomic<bool> relearn{false};
  TouchRuntimeStats stats;
  double total_process_s = 0;
  std::optional<Time> last_snapshot;
  bool recording_failed = false;
  TouchRuntimeOptions options;

  void on_scan(const Scan& scan) {
    std::unique_lock lock(mutex);
    if (recorder && !recording_failed) {
      // On the source's thread: a slow worker must never cost recorded data.
      Status s = recorder->write(scan);
      if (!s) {
        recording_failed = true;
        log().error("touch: {}", s.error().message);
      }
    }
    if (options.lossless) space.wait(lock, [&] { return stopping || queue.size() < kMaxQueuedScans; });
    if (queue.size() >= kMaxQueuedScans) {
      queue.pop_front();
      ++stats.scans_dropped;
    }
    queue.push_back(scan);
    cv.notify_one();
  }

  void run() {
    while (true) {
      Scan scan;
      {
        std::unique_lock lock(mutex);
        cv.wait(lock, [&] { return stopping || !queue.empty(); });
        if (stopping && queue.empty()) return;
        scan = std::move(queue.front());
        queue.pop_front();
      }
      space.notify_one();
      process(scan);
    }
  }

  void process(const Scan& scan) {
    Time t0 = now();
    if (relearn.exchange(false)) pipeline->relearn();
    const TouchFrame& frame = pipeline->process(scan);
    if (tuio) tuio->send(frame.touches);
    if (uinput) {
      Status s = uinput->update(frame.touches);
      if (!s) log().warn("touch: {}", s.error().message);
    }
    if (!frame.events.empty()) events.push(frame.events);
    const auto& dv = config.debug_view;
    bool snapshot = !dv.snapshot_dir.empty() &&
                    (!last_snapshot || to_seconds(scan.stamp - *last_snapshot) >= dv.snapshot_interval_s);
    if (snapshot) {
      last_snapshot = scan.stamp;
      auto image = render_debug_view(scan, frame, *pipeline, dv.size_px);
      Status s = write_debug_png(image, dv.snapshot_dir / "touch_debug.png");
      if (!s) log().warn("touch: debug view: {}", s.error().message);
    }
    if (on_frame) on_frame(scan, frame);
    double dt = to_seconds(now() - t0);
    std::lock_guard lock(mutex);
    ++stats.scans;
    stats.events += frame.events.size();
    if (snapshot) ++stats.snapshots;
    total_process_s += dt;
    stats.mean_process_s = total_process_s / static_cast<double>(stats.scans);
    stats.max_process_s = std::max(stats.max_process_s, dt);
    if (tuio) stats.tuio_packets = tuio->stats().packets;
  }
};

TouchRuntime::TouchRuntime(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TouchRuntime::~TouchRuntime() { stop(); }

Result<std::unique_ptr<TouchRuntime>> TouchRuntime::create(TouchConfig config, std::unique_ptr<ScanSource> source,
                                                           TouchRuntimeOptions options) {
  auto impl = std::make_unique<Impl>();
  impl->options = options;
  auto map = touch_map_from_config(config);
  if (!map) return map.error();
  impl->pipeline = std::make_unique<TouchPipeline>(config.pipeline, *map);
  if (config.tuio.enabled) {
    auto t = TuioSender::create(config.tuio);
    if (t) {
      impl->tuio = std::move(*t);
    } else {
      log().error("touch: {}", t.error().message);
      impl->output_errors.push_back(t.error().message);
    }
  }
  if (config.uinput.enabled) {
    auto u = UinputDevice::create(config.uinput, config.pipeline.film_size_m);
    if (u) {
      impl->uinput = std::move(*u);
      log().info("touch: uinput {} device {}", config.uinput.mouse ? "mouse" : "multitouch", impl->uinput->devnode());
    } else {
      log().error("touch: {}", u.error().message);
      impl->output_errors.push_back(u.error().message);
    }
  }
  if (!config.record_file.empty()) {
    auto r = ScanRecorder::create(config.record_file, source->describe());
    if (!r) return r.error();
    impl->recorder = std::move(*r);
  }
  impl->config = std::move(config);
  impl->source = std::move(source);
  return std::unique_ptr<TouchRuntime>(new TouchRuntime(std::move(impl)));
}

Status TouchRuntime::start() {
  auto& d = *impl_;
  if (d.worker.joinable()) return Error("touch runtime: already started");
  d.stopping = false;
  d.worker = std::thread([&d] { d.run(); });
  Status s = d.source->start([&d](const Scan& scan) { d.on_scan(scan); });
  if (!s) {
    stop();
    return s;
  }
  // Where the touches go (TUIO host:port, uinput node, recording) is the caller's start line
  // (describe_outputs), logged once it knows the bound port.
  log().info("touch: reading {}", d.source->describe());
  return {};
}

void TouchRuntime::stop() {
  auto& d = *impl_;
  {
    // Lossless: a source blocked on a full queue must wake up to see the stop.
    std::lock_guard lock(d.mutex);
    d.stopping = true;
  }
  d.space.notify_all();
  if (d.source) d.source->stop();
  d.cv.notify_all();
  if (d.worker.joinable()) d.worker.join();
}

void TouchRuntime::set_frame_callback(FrameCallback callback) { impl_->on_frame = std::move(callback); }
TouchEventQueue& TouchRuntime::events() { return impl_->events; }
void TouchRuntime::relearn() { impl_->relearn = true; }
const std::vector<std::string>& TouchRuntime::output_errors() const { return impl_->output_errors; }
int TouchRuntime::tuio_port() const { return impl_->tuio ? impl_->tuio->port() : 0; }

TouchRuntimeStats TouchRuntime::stats() const {
  auto& d = *impl_;
  TouchRuntimeStats s;
  {
    std::lock_guard lock(d.mutex);
    s = d.stats;
    s.recording = d.recorder && !d.recording_failed;
  }
  s.tuio = d.tuio != nullptr;
  s.uinput = d.uinput != nullptr;
  s.source = d.source->stats();
  return s;
}

std::string describe_outputs(const TouchConfig& config, const TouchRuntime& runtime) {
  const auto st = runtime.stats();
  std::vector<std::string> parts;
  if (config.tuio.enabled) {
    const std::string proto = config.tuio.tcp ? "tcp (listening on)" : "udp";
    parts.push_back(st.tuio
                        ? fmt::format("TUIO {} {}:{}", proto, config.tuio.host, runtime.tuio_port())
                        : fmt::format("TUIO {} {}:{} not open (see above)", proto, config.tuio.host, config.tuio.port));
  }
  if (config.uinput.enabled) {
    const char* kind = config.uinput.mouse ? "mouse" : "multitouch";
    parts.push_back(st.uinput
                        ? fmt::format("uinput {} \"{}\" ({})", kind, config.uinput.name, config.uinput.device_path)
                        : fmt::format("uinput {} not open (see above)", kind));
  }
  if (!config.record_file.empty()) {
    parts.push_back(st.recording ? "recording " + config.record_file.string()
                                 : "recording " + config.record_file.string() + " not open (see above)");
  }
  if (!config.debug_view.snapshot_dir.empty()) {
    parts.push_back("debug snapshots to " + config.debug_view.snapshot_dir.string());
  }
  if (parts.empty()) return "none";
  std::string out;
  for (const auto& p : parts) out += (out.empty() ? "" : ", ") + p;
  return out;
}

}  // namespace fog::touch
