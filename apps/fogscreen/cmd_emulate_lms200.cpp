// fogscreen emulate-lms200 --world FILE: an LMS200 in a pseudo-terminal (prints its path), measuring
// the world file's walls and fingers, until the world's duration_s or SIGINT.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <thread>

#include "command.hpp"
#include "fog/touch/lms200_emulator.hpp"

namespace {

std::atomic<bool> g_interrupted{false};
void on_signal(int) { g_interrupted = true; }

// How often the loop checks for SIGINT and the duration.
constexpr std::chrono::milliseconds kPollInterval{50};

}  // namespace

FOG_COMMAND(emulate_lms200, "emulate-lms200", "Emulate a SICK LMS200 on a pseudo-terminal (prints its path)",
            [](CLI::App& sub) {
              struct Args {
                std::string world;
                std::string link;
                std::string replay;
                double power_on_delay_s = 0.2;
                double duration_s = -1;
              };
              auto args = std::make_shared<Args>();
              sub.add_option("--world", args->world, "world file (JSON, docs/emulator-world.md)")->required();
              sub.add_option("--link", args->link,
                             "also make a symbolic link at this path to the pty (follows unplugs)");
              sub.add_option("--replay", args->replay, "CARMEN log whose FLASER ranges replace the world's walls");
              sub.add_option("--power-on-delay", args->power_on_delay_s, "seconds until the power-on telegram")
                  ->capture_default_str()
                  ->check(fog::app::finite_range(0, 3600));
              sub.add_option("--duration", args->duration_s,
                             "seconds to run (overrides the world's duration_s; 0 = until Ctrl-C)")
                  ->check(fog::app::finite_range(0, 1e9));
              return [args]() {
                auto world = fog::touch::load_emulator_world(args->world);
                if (!world) {
                  std::fprintf(stderr, "fogscreen emulate-lms200: %s\n", world.error().message.c_str());
                  return 1;
                }
                if (!args->replay.empty()) world->replay_log = args->replay;
                if (args->duration_s >= 0) world->duration_s = args->duration_s;
                const double duration_s = world->duration_s;
                fog::touch::EmulatorOptions options;
                options.link_path = args->link;
                options.power_on_delay_s = args->power_on_delay_s;
                auto emulator = fog::touch::Lms200Emulator::create(std::move(*world), options);
                if (!emulator) {
                  std::fprintf(stderr, "fogscreen emulate-lms200: %s\n", emulator.error().message.c_str());
                  return 1;
                }
                auto& emu = **emulator;
                if (auto s = emu.start(); !s) {
                  std::fprintf(stderr, "fogscreen emulate-lms200: %s\n", s.error().message.c_str());
                  return 1;
                }
                std::signal(SIGINT, on_signal);
                std::signal(SIGTERM, on_signal);
                std::printf("%s\n", emu.pty_path().c_str());
                std::fflush(stdout);
                const fog::Time t0 = fog::now();
                while (!g_interrupted.load() && (duration_s <= 0 || fog::to_seconds(fog::now() - t0) < duration_s)) {
                  std::this_thread::sleep_for(kPollInterval);
                }
                emu.stop();
                const auto s = emu.stats();
                std::fprintf(
                    stderr,
                    "emulate-lms200: %llu scans measured, %llu sent, %llu skipped (line busy), %llu requests, "
                    "%llu NAKs, last rate %d baud\n",
                    static_cast<unsigned long long>(s.scans_measured), static_cast<unsigned long long>(s.scans_sent),
                    static_cast<unsigned long long>(s.scans_skipped), static_cast<unsigned long long>(s.requests),
                    static_cast<unsigned long long>(s.naks), s.baud);
                return 0;
              };
            });
