// LMS200 driver figures:
//   BM_ParseAndDecode/<beams>   - StreamParser + decode_values on a stream of 0xB0 telegrams; the
//                                 counter `x_scanner_rate` is decoded telegrams per second divided
//                                 by the scanner's own rate (75 Hz at 1 deg, 37.5 Hz at 0.5 deg).
//   BM_PtyLatency/<res_cdeg>    - the real driver session reading the emulator through a pty at
//                                 500 kbaud: time from the emulator writing a telegram's last byte
//                                 to the driver's scan callback, p50/p99 in microseconds, plus the
//                                 scan rate and scans lost over the run.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <mutex>
#include <thread>

#include "fog/touch/lms200_emulator.hpp"
#include "fog/touch/lms200_protocol.hpp"
#include "fog/touch/lms200_source.hpp"

namespace fog::touch {
namespace {

std::vector<uint8_t> telegram_stream(int beams, int count) {
  lms200::MeasuredValues v;
  v.values.resize(static_cast<size_t>(beams));
  for (int i = 0; i < beams; ++i) v.values[static_cast<size_t>(i)] = static_cast<uint16_t>(1000 + (i * 37) % 3000);
  v.units = lms200::Units::kMm;
  std::vector<uint8_t> stream;
  for (int i = 0; i < count; ++i) {
    auto t = lms200::encode_reply(0xB0, lms200::encode_values(v), 0x10);
    stream.insert(stream.end(), t.begin(), t.end());
  }
  return stream;
}

void BM_ParseAndDecode(benchmark::State& state) {
  const int beams = static_cast<int>(state.range(0));
  const double scanner_hz = beams == 181 ? 75.0 : 37.5;
  const int kTelegrams = 200;
  const auto stream = telegram_stream(beams, kTelegrams);
  uint64_t decoded = 0;
  for (auto _ : state) {
    lms200::StreamParser parser(true);
    lms200::StreamParser::Handlers h;
    h.on_telegram = [&](const lms200::Telegram& tg, Time) {
      auto values = lms200::decode_values(tg.data, false);
      benchmark::DoNotOptimize(values);
      ++decoded;
    };
    // In the pieces a serial read returns at 500 kbaud (~64 bytes).
    for (size_t i = 0; i < stream.size(); i += 64)
      parser.feed(stream.data() + i, std::min<size_t>(64, stream.size() - i), Time{}, h);
  }
  state.counters["telegrams_per_s"] = benchmark::Counter(static_cast<double>(decoded), benchmark::Counter::kIsRate);
  state.counters["x_scanner_rate"] =
      benchmark::Counter(static_cast<double>(decoded) / scanner_hz, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseAndDecode)->Arg(181)->Arg(361);

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(p * static_cast<double>(v.size() - 1))];
}

void BM_PtyLatency(benchmark::State& state) {
  const double res_deg = static_cast<double>(state.range(0)) / 100.0;
  constexpr double kSeconds = 8;
  std::vector<double> latencies_us;
  ScanStats last{};
  for (auto _ : state) {
    std::mutex m;
    std::vector<Time> written;
    EmulatorWorld world;
    world.walls = {{{-2.0, -0.2}, {-2.0, 2.4}, {2.0, 2.4}, {2.0, -0.2}}};
    world.resolution_deg = res_deg;
    EmulatorOptions eo;
    eo.on_scan_written = [&](uint64_t, Time t) {
      std::lock_guard lock(m);
      written.push_back(t);
    };
    auto emu = Lms200Emulator::create(world, eo);
    if (!emu || !(*emu)->start()) {
      state.SkipWithError("emulator");
      return;
    }
    Lms200Options o;
    o.port = (*emu)->pty_path();
    o.baud = 500000;
    o.resolution_deg = res_deg;
    auto source = make_lms200_source(o);
    bool streaming = false;
    auto s = source->start([&](const Scan&) {
      const Time cb = now();
      std::lock_guard lock(m);
      if (!streaming || written.empty()) return;
      // The telegram just handed out is the last one completely written before the callback
      // (scans are 13 ms apart, far more than the latency).
      auto it = std::upper_bound(written.begin(), written.end(), cb);
      if (it == written.begin()) return;
      latencies_us.push_back(to_seconds(cb - *std::prev(it)) * 1e6);
    });
    if (!s) {
      state.SkipWithError("source");
      return;
    }
    // Let the session connect and configure, then measure.
    for (int i = 0; i < 100 && source->stats().state != "streaming"; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    {
      std::lock_guard lock(m);
      streaming = true;
    }
    const ScanStats before = source->stats();
    std::this_thread::sleep_for(std::chrono::duration<double>(kSeconds));
    last = source->stats();
    last.scans -= before.scans;
    last.scans_lost -= before.scans_lost;
    source->stop();
    (*emu)->stop();
  }
  state.counters["latency_p50_us"] = percentile(latencies_us, 0.5);
  state.counters["latency_p99_us"] = percentile(latencies_us, 0.99);
  state.counters["scan_rate_hz"] = static_cast<double>(last.scans) / kSeconds;
  state.counters["scans_lost"] = static_cast<double>(last.scans_lost);
}
BENCHMARK(BM_PtyLatency)->Arg(100)->Arg(50)->Iterations(1)->Unit(benchmark::kSecond);

}  // namespace
}  // namespace fog::touch
BENCHMARK_MAIN();
