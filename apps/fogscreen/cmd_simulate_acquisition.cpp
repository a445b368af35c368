// fogscreen simulate-acquisition --out DIR: a simulated acquisition run (the cart through the
// synthetic building, L1/L2/L3 and panoramas) with ground truth, in the format of
// docs/acquisition.md. The default run (24 panoramas of 1000 x 1000) takes well under a minute.
#include <chrono>
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "fog/core/progress.hpp"
#include "fog/reconstruction/simulation.hpp"

FOG_COMMAND(simulate_acquisition, "simulate-acquisition",
            "Simulate an acquisition run (lasers, panoramas, ground truth) through a synthetic building",
            [](CLI::App& sub) {
              auto out = std::make_shared<std::string>();
              auto o = std::make_shared<fog::reconstruction::SimulationOptions>();
              sub.add_option("--out", *out, "data set folder to write")->required()->check(fog::app::writable_dir());
              sub.add_option("--panoramas", o->panorama_count, "number of panoramas")->capture_default_str();
              sub.add_option("--size", o->panorama_size_px, "panorama width = height (pixels)")->capture_default_str();
              sub.add_option("--speed", o->speed_mps, "cart speed (m/s)")
                  ->capture_default_str()
                  ->check(fog::app::finite_range(0.01, 10));
              sub.add_option("--rate", o->laser_rate_hz, "laser sweep rate (Hz)")
                  ->capture_default_str()
                  ->check(fog::app::finite_range(0.1, 1000));
              sub.add_option("--noise", o->range_noise_m, "laser range noise, 1 sigma (m)")
                  ->capture_default_str()
                  ->check(fog::app::finite_range(0, 1));
              sub.add_option("--fraction", o->path_fraction, "simulate only this fraction of the path (0..1]")
                  ->capture_default_str()
                  ->check(fog::app::finite_range(1e-6, 1));
              sub.add_option("--seed", o->seed, "noise seed")->capture_default_str();
              sub.add_option("--threads", o->threads, "rendering threads (0 = all cores)")->capture_default_str();
              return [out, o]() {
                auto start = std::chrono::steady_clock::now();
                fog::Progress progress("simulate-acquisition");
                auto ds = fog::reconstruction::simulate_acquisition(
                    *out, *o, [&progress](double f, const std::string& stage) { progress.update(f, stage); });
                progress.finish();
                if (!ds) {
                  std::fprintf(stderr, "fogscreen simulate-acquisition: %s\n", ds.error().message.c_str());
                  return 1;
                }
                double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
                std::printf("%s: %zu L1 scans, %zu L2/L3 scans, %zu panoramas, %.1f s of cart motion (%.1f s)\n",
                            out->c_str(), ds->lasers[0].scans.size(),
                            ds->lasers[1].scans.size() + ds->lasers[2].scans.size(),
                            ds->camera ? ds->camera->frames.size() : size_t{0},
                            ds->ground_truth.trajectory.back().stamp_s, seconds);
                return 0;
              };
            });
