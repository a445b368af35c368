// Touch latency end to end: from the LMS200 emulator writing a telegram's last byte to the pty to
// the TUIO bundle of that scan arriving on a loopback UDP socket, stamped by the kernel on receipt
// (SO_TIMESTAMPNS), through the real driver, the touch pipeline and the TUIO sender of
// fog::touch::TouchRuntime — the bundled installation's placement and the demo's booth, without a
// finger and with one held on the film after the 2 s background learning. Counters: p50/p99 in
// microseconds and the bundles matched. The kernel stamps are CLOCK_REALTIME; they are taken to
// the steady clock by an offset read once at start (both clocks tick alike over seconds).
#include <benchmark/benchmark.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>

#include "fog/runtime/demo_script.hpp"
#include "fog/runtime/site.hpp"
#include "fog/touch/lms200_emulator.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/touch_runtime.hpp"

namespace fog::touch {
namespace {

constexpr int kTuioPort = 3391;
constexpr double kLearnS = 3.0, kMeasureS = 6.0;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
}

// steady - realtime, in seconds.
double clock_offset_s() {
  timespec r{}, s{};
  ::clock_gettime(CLOCK_REALTIME, &r);
  ::clock_gettime(CLOCK_MONOTONIC, &s);
  return (double(s.tv_sec) + 1e-9 * double(s.tv_nsec)) - (double(r.tv_sec) + 1e-9 * double(r.tv_nsec));
}

void BM_TelegramToTuio(benchmark::State& state) {
  const bool finger = state.range(0) != 0;
  auto site = runtime::load_site(runtime::default_installation());
  if (!site || !site->touch || !site->touch->placement) return state.SkipWithError("no bundled installation");
  const auto map = ScanToScreen::from_placement(*site->touch->placement);
  std::vector<runtime::Stroke> strokes;
  if (finger) strokes.push_back({{kLearnS, 0.1, 0.0}, {kLearnS + kMeasureS + 5, 0.1, 0.0}});
  EmulatorWorld world = runtime::demo_world(map, strokes);
  std::mutex m;
  std::vector<Time> written;
  EmulatorOptions eo;
  eo.on_scan_written = [&](uint64_t, Time t) {
    std::lock_guard lock(m);
    written.push_back(t);
  };
  auto emu = Lms200Emulator::create(world, eo);
  if (!emu || !(*emu)->start()) return state.SkipWithError("emulator");

  const int sock = ::socket(AF_INET, SOCK_DGRAM, 0);
  int on = 1;
  ::setsockopt(sock, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on));
  timeval tv{0, 100000};
  ::setsockopt(sock, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof(tv));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(kTuioPort);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(sock, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    ::close(sock);
    return state.SkipWithError("cannot bind the TUIO port");
  }
  TouchConfig config = *site->touch;
  config.scanner.port = (*emu)->pty_path();
  config.tuio.port = kTuioPort;
  config.uinput.enabled = false;
  config.record_file.clear();
  config.scanner.baud = 500000;
  auto rt = TouchRuntime::create(config, make_lms200_source(config.scanner));
  if (!rt) return state.SkipWithError(rt.error().message.c_str());
  const double offset_s = clock_offset_s();
  std::vector<double> latencies_us;
  std::atomic<bool> measuring{false}, stop{false};
  std::thread receiver([&] {
    std::vector<char> buf(2048), control(256);
    while (!stop) {
      iovec iov{buf.data(), buf.size()};
      msghdr msg{};
      msg.msg_iov = &iov;
      msg.msg_iovlen = 1;
      msg.msg_control = control.data();
      msg.msg_controllen = control.size();
      if (::recvmsg(sock, &msg, 0) <= 0) continue;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET || c->cmsg_type != SO_TIMESTAMPNS) continue;
        timespec ts{};
        std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
        const Time got = Time(from_seconds(double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec) + offset_s));
        if (!measuring) continue;
        std::lock_guard lock(m);
        // The scan this bundle comes from: the last telegram completely written before it
        // arrived (scans are 26 ms apart, far more than the latency). A scan sends several
        // bundles only when its touches do not fit one.
        auto it = std::upper_bound(written.begin(), written.end(), got);
        if (it == written.begin()) continue;
        latencies_us.push_back(to_seconds(got - *std::prev(it)) * 1e6);
      }
    }
  });
  for (auto _ : state) {
    if (Status s = (*rt)->start(); !s) {
      state.SkipWithError(s.error().message.c_str());
      break;
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(kLearnS + 1.0));
    measuring = true;
    std::this_thread::sleep_for(std::chrono::duration<double>(kMeasureS));
    measuring = false;
    (*rt)->stop();
  }
  stop = true;
  receiver.join();
  ::close(sock);
  (*emu)->stop();
  state.counters["latency_p50_us"] = percentile(latencies_us, 0.5);
  state.counters["latency_p99_us"] = percentile(latencies_us, 0.99);
  state.counters["bundles"] = double(latencies_us.size());
}
BENCHMARK(BM_TelegramToTuio)->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace fog::touch
BENCHMARK_MAIN();
