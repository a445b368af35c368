// fogscreen scan --port PATH|usb:VID:PID[:SERIAL]: connects to an LMS200, configures it, and prints
// the scan rate and statistics once a second (--dump: every scan as text). Runs until Ctrl-C.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <mutex>
#include <thread>

#include "command.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/usb_adapter.hpp"

namespace {

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted = true; }

constexpr std::chrono::seconds kStatsInterval{1};
constexpr std::chrono::milliseconds kPollInterval{50};
constexpr int kExitNoScanner = 3;  // docs/lms200.md: the scanner never delivered a scan

}  // namespace

FOG_COMMAND(scan, "scan", "Stream an LMS200 laser scanner and print its scan rate and statistics", [](CLI::App& sub) {
  struct Args {
    fog::touch::Lms200Options options;
    bool dump = false;
    bool list_usb = false;
    double seconds = 0;
  };
  auto args = std::make_shared<Args>();
  auto& o = args->options;
  sub.add_option("--port", o.port, "serial device, or usb:VID:PID[:SERIAL] of the RS-422 adapter")
      ->capture_default_str();
  sub.add_option("--baud", o.baud, "streaming rate: 9600, 19200, 38400, 500000")->capture_default_str();
  sub.add_option("--fov", o.fov_deg, "field of view in degrees: 100 or 180")
      ->capture_default_str()
      ->check(fog::app::finite());
  sub.add_option("--resolution", o.resolution_deg, "degrees: 1 (75 Hz), 0.5 (37.5 Hz), 0.25 (100 deg only)")
      ->capture_default_str()
      ->check(fog::app::finite());
  sub.add_option("--units", o.units, "mm or cm")->capture_default_str();
  sub.add_flag("--dump", args->dump, "print every scan as text (range in metres, '-' where flagged)");
  sub.add_flag("--list-usb", args->list_usb, "list the USB serial adapters and their ttys, then exit");
  sub.add_option("--seconds", args->seconds, "stop after this long (0 = until Ctrl-C)")
      ->check(fog::app::finite_range(0, 1e9));
  return [args]() {
    if (args->list_usb) {
      const auto ttys = fog::touch::list_usb_ttys();
      for (const auto& t : ttys) {
        std::printf("%s  %s\n", t.device.c_str(), fog::touch::to_string(t.adapter).c_str());
      }
      if (ttys.empty()) {
        std::fprintf(stderr,
                     "fogscreen scan: no USB serial adapter found (no tty in /sys/class/tty is a USB device)\n");
        return fog::app::kExitFailed;
      }
      return 0;
    }
    auto source = fog::touch::make_lms200_source(args->options);
    std::mutex print_mutex;
    const bool dump = args->dump;
    auto s = source->start([&print_mutex, dump](const fog::touch::Scan& scan) {
      if (!dump) return;
      std::string line = "scan " + std::to_string(scan.sequence) +
                         " t=" + std::to_string(fog::seconds_since_epoch(scan.stamp)) +
                         " n=" + std::to_string(scan.size()) + ":";
      char buf[16];
      for (size_t i = 0; i < scan.size(); ++i) {
        if (scan.flags[i] != fog::touch::kBeamOk) {
          line += " -";
        } else {
          std::snprintf(buf, sizeof buf, " %.3f", scan.range_m[i]);
          line += buf;
        }
      }
      std::lock_guard lock(print_mutex);
      std::printf("%s\n", line.c_str());
    });
    if (!s) {
      std::fprintf(stderr, "fogscreen scan: %s\n", s.error().message.c_str());
      return 1;
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    std::fprintf(stderr, "%s\n", source->describe().c_str());
    const fog::Time t0 = fog::now();
    fog::Time next = t0 + kStatsInterval;
    while (!g_interrupted.load() && (args->seconds <= 0 || fog::to_seconds(fog::now() - t0) < args->seconds)) {
      std::this_thread::sleep_for(kPollInterval);
      if (fog::now() < next) continue;
      next += kStatsInterval;
      const auto st = source->stats();
      std::lock_guard lock(print_mutex);
      std::printf(
          "%.1f Hz  scans %llu  lost %llu  telegrams %llu  crc_errors %llu  resyncs %llu  timeouts %llu  reconnects "
          "%llu  "
          "%s\n",
          st.scan_rate_hz, static_cast<unsigned long long>(st.scans), static_cast<unsigned long long>(st.scans_lost),
          static_cast<unsigned long long>(st.telegrams), static_cast<unsigned long long>(st.crc_errors),
          static_cast<unsigned long long>(st.resyncs), static_cast<unsigned long long>(st.timeouts),
          static_cast<unsigned long long>(st.reconnects), st.state.c_str());
      std::fflush(stdout);
    }
    const auto st = source->stats();  // before stop(), which sets the state to "stopped"
    source->stop();
    if (st.scans == 0) {
      std::fprintf(stderr, "fogscreen scan: no scan was ever received (%s); exit code %d\n", st.state.c_str(),
                   kExitNoScanner);
      return kExitNoScanner;
    }
    return 0;
  };
});
