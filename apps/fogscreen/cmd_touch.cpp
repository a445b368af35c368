// fogscreen touch --installation FILE [--film NAME] [--port P] [--tuio HOST:PORT] [--tcp] [--uinput] [--mouse]
//   [--record FILE] [--replay FILE] [--events-out FILE] [--snapshots DIR] [--duration S] [--print]
// The touch daemon: scanner (or a replayed recording) -> pipeline -> TUIO / uinput, until stopped.
// SIGUSR1 re-learns the background.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <thread>

#include "command.hpp"
#include "fog/core/log.hpp"
#include "fog/core/strings.hpp"
#include "fog/runtime/site.hpp"
#include "fog/touch/recording.hpp"
#include "fog/touch/touch_config.hpp"
#include "fog/touch/touch_runtime.hpp"

namespace {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_relearn{false};
void on_stop(int) { g_stop = true; }
void on_relearn(int) { g_relearn = true; }

constexpr std::chrono::milliseconds kPollInterval{20};
constexpr double kStatusIntervalS = 10.0;
constexpr int kExitNoScanner = 3;  // docs/touch.md: the scanner never delivered a scan

struct Args {
  std::string installation;
  std::string film;
  std::string port;
  std::string tuio;
  bool tcp = false;
  bool uinput = false;
  bool mouse = false;
  std::string record;
  std::string replay;
  std::string events_out;
  std::string snapshots;
  double duration_s = 0;
  bool print = false;
};

int run(const Args& a) {
  using namespace fog;
  using namespace fog::touch;
  // The same reader as `run`: sections validated, paths resolved against the file's folder.
  auto site = runtime::load_site(a.installation);
  if (!site) {
    std::fprintf(stderr, "fogscreen touch: %s\n", site.error().message.c_str());
    return 1;
  }
  if (!site->touch) {
    std::fprintf(stderr, "fogscreen touch: %s: touch: the installation has no touch section\n", a.installation.c_str());
    return 1;
  }
  TouchConfig config = *site->touch;
  if (!a.film.empty()) {
    // Several films, one scanner each: that film's section (films[].touch).
    const auto* film = site->installation.film(a.film);
    const auto& films = site->installation.films;
    const auto ft = std::find_if(site->film_touch.begin(), site->film_touch.end(), [&](const runtime::FilmTouch& t) {
      return film && t.film == static_cast<size_t>(film - films.data());
    });
    if (!film || ft == site->film_touch.end()) {
      std::string names;
      for (const auto& t : site->film_touch) names += (names.empty() ? "" : ", ") + films[t.film].name;
      std::fprintf(stderr, "fogscreen touch: --film %s: %s (the films with a scanner are: %s)\n", a.film.c_str(),
                   film ? "that film has no touch section" : "no such film", names.c_str());
      return 2;
    }
    config = ft->config;
  }
  if (!a.port.empty()) config.scanner.port = a.port;
  if (!a.tuio.empty()) {
    auto where = parse_host_port(a.tuio);
    if (!where) {
      std::fprintf(stderr, "fogscreen touch: --tuio: %s\n", where.error().message.c_str());
      return 1;
    }
    config.tuio.enabled = true;
    config.tuio.host = where->host;
    config.tuio.port = where->port;
  }
  if (a.tcp) config.tuio.tcp = true;
  if (a.uinput || a.mouse) config.uinput.enabled = true;
  if (a.mouse) config.uinput.mouse = true;
  if (!a.record.empty()) config.record_file = a.record;
  if (!a.snapshots.empty()) config.debug_view.snapshot_dir = a.snapshots;

  std::unique_ptr<ScanSource> source;
  if (!a.replay.empty()) {
    auto rec = read_scan_recording(a.replay);
    if (!rec) {
      std::fprintf(stderr, "fogscreen touch: %s\n", rec.error().message.c_str());
      return 1;
    }
    if (!rec->warning.empty()) log().warn("touch: {}: {}", a.replay, rec->warning);
    // Replays are paced only when someone may be watching the outputs live.
    source = make_replay_source(std::move(*rec), {.realtime = a.events_out.empty(), .loop = false});
  } else {
    if (Status s = validate_lms200_options(config.scanner); !s) {
      std::fprintf(stderr, "fogscreen touch: %s\n", s.error().message.c_str());
      return 1;
    }
    source = make_lms200_source(config.scanner);
  }
  const bool replaying = !a.replay.empty();
  // Live event stamps are wall-clock; a replay's are its scan stamps, so replays are bit-identical.
  if (!replaying) config.pipeline.clock = [] { return now(); };
  auto runtime = TouchRuntime::create(config, std::move(source), {.lossless = replaying});
  if (!runtime) {
    std::fprintf(stderr, "fogscreen touch: %s\n", runtime.error().message.c_str());
    return 1;
  }
  auto& rt = **runtime;
  // TUIO asked for but not opened is a failed start, not a daemon that runs and sends nothing. A
  // missing uinput stays a warning (CI containers have no /dev/uinput; TUIO and events go on).
  if (config.tuio.enabled && !rt.stats().tuio) {
    std::fprintf(stderr, "fogscreen touch: TUIO could not be opened (see above); exit code 1\n");
    return 1;
  }
  std::ofstream events_out;
  if (!a.events_out.empty()) {
    events_out.open(a.events_out, std::ios::binary);
    if (!events_out) {
      std::fprintf(stderr, "fogscreen touch: cannot write %s\n", a.events_out.c_str());
      return 1;
    }
  }
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  std::signal(SIGUSR1, on_relearn);
  if (Status s = rt.start(); !s) {
    std::fprintf(stderr, "fogscreen touch: %s\n", s.error().message.c_str());
    return 1;
  }
  log().info("touch: outputs: {}", touch::describe_outputs(config, rt));
  const Time t0 = now();
  Time last_status = t0;
  auto drain = [&] {
    auto events = rt.events().drain();
    if (events_out.is_open()) {
      std::string bytes = serialize_events(events);
      events_out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    if (a.print) {
      for (const auto& e : events) {
        std::printf("%s id=%u x=%.3f y=%.3f u=%.3f v=%.3f size=%.3f\n", to_string(e.type), e.id, e.position_m.x(),
                    e.position_m.y(), e.position_norm.x(), e.position_norm.y(), e.size_m);
      }
      std::fflush(stdout);
    }
  };
  while (!g_stop.load() && (a.duration_s <= 0 || to_seconds(now() - t0) < a.duration_s)) {
    std::this_thread::sleep_for(kPollInterval);
    if (g_relearn.exchange(false)) {
      log().info("touch: re-learning the background");
      rt.relearn();
    }
    drain();
    if (replaying && rt.stats().source.state == "finished") break;
    if (to_seconds(now() - last_status) >= kStatusIntervalS) {
      last_status = now();
      auto st = rt.stats();
      log().info("touch: {} scans ({} dropped), {:.2f} ms per scan, source {} ({:.1f} Hz), {} TUIO packets", st.scans,
                 st.scans_dropped, st.mean_process_s * 1e3, st.source.state, st.source.scan_rate_hz, st.tuio_packets);
    }
  }
  const std::string last_state = rt.stats().source.state;  // stop() makes it "stopped"
  rt.stop();
  drain();
  auto st = rt.stats();
  log().info("touch: stopped after {} scans, {} events", st.scans, st.events);
  if (!replaying && st.source.scans == 0) {
    log().error("touch: no scan was ever received from the scanner ({}); exit code {}", last_state, kExitNoScanner);
    return kExitNoScanner;
  }
  return 0;
}

}  // namespace

FOG_COMMAND(touch, "touch", "Touch daemon: LMS200 scans -> touches -> TUIO / uinput", [](CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("--installation", a->installation, "installation file (its `touch` section)")->required();
  sub.add_option("--film", a->film, "several films: run this film's scanner (its films[].touch section)");
  sub.add_option("--port", a->port, "scanner port, overrides touch.scanner.port (an emulator pty works)");
  sub.add_option("--tuio", a->tuio, "send TUIO to HOST:PORT (default from touch.tuio, 127.0.0.1:3333)")
      ->check(fog::app::host_port());
  sub.add_flag("--tcp", a->tcp, "TUIO over TCP (listen on HOST:PORT) instead of UDP");
  sub.add_flag("--uinput", a->uinput, "also create a uinput multitouch device");
  sub.add_flag("--mouse", a->mouse, "uinput as a single-pointer mouse instead");
  sub.add_option("--record", a->record, "record the raw scans to this file")->check(fog::app::writable_file());
  sub.add_option("--replay", a->replay, "read scans from a recording instead of the scanner");
  sub.add_option("--events-out", a->events_out, "write the events (canonical bytes) here; replays run unpaced")
      ->check(fog::app::writable_file());
  sub.add_option("--snapshots", a->snapshots, "write debug-view PNG snapshots to this folder")
      ->check(fog::app::writable_dir());
  sub.add_option("--duration", a->duration_s, "seconds to run (0 = until Ctrl-C)")
      ->check(fog::app::finite_range(0, 1e9));
  sub.add_flag("--print", a->print, "print every event on stdout");
  return [a] { return run(*a); };
});
