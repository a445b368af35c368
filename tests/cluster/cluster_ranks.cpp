// The cluster test program: one scenario per run, started by tests/cluster/run_ranks.sh under
// `mpirun --oversubscribe -np N` (and once without mpirun for the single-process reference).
//   lockstep FRAMES [HZ]       every rank sees the same frame state every frame (touches come
//                              and go); a scene load asked for every 150 frames switches on every
//                              rank on the same frame, after the slowest rank has loaded it;
//                              HZ: the device rank paces the frames (the 60 s soak)
//   kill FRAME RANK            rank RANK raise(SIGKILL)s at FRAME; the others must exit 75
//   hang FRAME RANK SECONDS    rank RANK sleeps at FRAME; the others must exit 75
//   late RANK SECONDS          rank RANK starts SECONDS late; rank 0 logs that it waits
//   render DIR FRAMES          every rank renders its outputs of the three-film site from the
//                              broadcast eye path into DIR/<output>-<frame>.rgba
//   reference DIR FRAMES       (no mpirun) one process renders every output and compares bytes
// Exit status: 0 pass, 1 check failed, 75 (kExitRankLost) a rank was lost.
#include <mpi.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "fog/cluster/cluster_sync.hpp"
#include "fog/cluster/frame_state.hpp"
#include "fog/core/log.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/viewer/films.hpp"
#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"
#include "three_film_site.hpp"

namespace fog::cluster {
namespace {

// A deterministic frame state of frame k as the device rank would build it: a viewer walking a
// loop through the room, touches now and then, a model turning.
FrameState make_state(uint64_t k) {
  FrameState s;
  s.frame = k;
  s.time_s = double(k) / 60.0;
  const double a = 0.05 * double(k);
  s.viewers.push_back({1, Vec3(1.5 * std::cos(a), 0.1 * std::sin(3 * a), 2.2 * std::sin(a)), 0.063});
  if (k % 7 < 3) s.viewers.push_back({2, Vec3(-1.0, 0.0, -1.5 + 0.01 * double(k % 50)), 0});
  for (uint32_t o = 0; o < 6; ++o) s.views.push_back({o, Vec3(0.1 * o, 0.0, o % 2 ? -2.0 : 2.0), 1.0, 0});
  ModelPose pose;
  pose.affine[3] = 0.001 * double(k);
  s.models.push_back(pose);
  if (k % 11 < 4)
    s.touches.push_back(
        {int32_t(k / 11), uint32_t(k % 3), k % 2 ? Side::kBack : Side::kFront, Vec2(0.1 * double(k % 5), -0.2), 1});
  return s;
}

std::atomic<bool> g_stopping{false};  // a stop signal came (set by on_stop_signal)

// The test's own check that every rank holds the same value, on MPI_COMM_WORLD beside the sync's
// communicator. Non-blocking and given up on a stop signal: the other ranks may be in the sync's
// roll call by then, and a blocking collective here would keep this rank from joining it.
int check_all_equal(MPI_Comm comm, uint64_t value, const char* what, uint64_t frame) {
  uint64_t in[2] = {value, ~value}, out[2] = {0, 0};
  MPI_Request q = MPI_REQUEST_NULL;
  MPI_Iallreduce(in, out, 2, MPI_UINT64_T, MPI_MIN, comm, &q);
  for (int done = 0; !done;) {
    MPI_Test(&q, &done, MPI_STATUS_IGNORE);
    if (!done && g_stopping.load()) return 0;  // the next sync call ends the run
    if (!done) std::this_thread::sleep_for(std::chrono::microseconds(50));
  }
  const uint64_t lo = out[0], hi = ~out[1];
  if (lo != hi) {
    std::fprintf(stderr, "FAIL: frame %llu: %s differs between ranks (%llu .. %llu)\n", (unsigned long long)frame, what,
                 (unsigned long long)lo, (unsigned long long)hi);
    return 1;
  }
  return 0;
}

uint64_t hash_bytes(const std::vector<uint8_t>& b) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a
  for (uint8_t c : b) h = (h ^ c) * 1099511628211ull;
  return h;
}

// What the app does on a failed sync call: exit 75 (0 when stopped with every rank alive).
int lost(ClusterSync& sync, const Status& s) {
  const int code = sync.failure() == SyncFailure::kStopped ? 0 : kExitRankLost;
  std::fprintf(stderr, "rank %d: exiting with %d: %s\n", sync.rank(), code, s.error().message.c_str());
  std::fflush(stderr);
  // A stop with every rank alive returns (main's ClusterSync finalises MPI: mpirun takes a rank
  // that exits without MPI_Finalize for a failed one); a lost rank: no MPI_Finalize, a peer is gone.
  if (code == 0) return 0;
  std::_Exit(code);
}

extern "C" void on_stop_signal(int) {
  g_stopping.store(true);
  ClusterSync::notify_stop_signal();
}

// A scene load is asked for every kLoadEvery frames from frame kFirstLoad on (generation g at
// kFirstLoad + (g - 1) * kLoadEvery); rank r "loads" for 3 + 4 r frames, so the last rank is the
// slowest and every switch must happen 3 + 4 (size - 1) frames after its request, on every rank.
constexpr uint64_t kFirstLoad = 20;
constexpr uint64_t kLoadEvery = 150;

uint32_t asked_generation(uint64_t k) { return k < kFirstLoad ? 0 : uint32_t(1 + (k - kFirstLoad) / kLoadEvery); }

int lockstep(ClusterSync& sync, uint64_t frames, double hz) {
  const int rank = sync.rank();
  uint32_t loaded = 0;   // the newest generation this rank has finished loading
  uint32_t loading = 0;  // the generation being loaded; 0: none
  uint64_t load_started = 0;
  uint32_t shown = 0;  // the generation on screen
  std::vector<uint64_t> switches;
  int failures = 0;
  const auto start = std::chrono::steady_clock::now();
  for (uint64_t k = 0; k < frames; ++k) {
    if (hz > 0 && rank == 0) std::this_thread::sleep_until(start + std::chrono::duration<double>(double(k) / hz));
    FrameState state;
    if (rank == 0) {
      state = make_state(k);
      state.scene_index = int32_t(shown % 2);
      if (const uint32_t g = asked_generation(k); g > 0) {
        state.load_scene_index = int32_t(g % 2);
        state.load_generation = g;
      }
    }
    if (auto s = sync.broadcast(state); !s) return lost(sync, s);
    // Every rank holds the device rank's state of this frame, byte for byte.
    FrameState expected = make_state(k);
    expected.scene_index = int32_t(shown % 2);
    if (const uint32_t g = asked_generation(k); g > 0) {
      expected.load_scene_index = int32_t(g % 2);
      expected.load_generation = g;
    }
    if (!(state == expected)) {
      std::fprintf(stderr, "FAIL: rank %d: frame %llu: the state differs from the device rank's frame %llu\n", rank,
                   (unsigned long long)k, (unsigned long long)state.frame);
      return 1;
    }
    failures += check_all_equal(MPI_COMM_WORLD, hash_bytes(*encode_frame_state(state)), "state", k);
    if (state.load_generation > loaded && state.load_generation != loading) {
      loading = state.load_generation;
      load_started = k;
    }
    if (loading && k >= load_started + 3 + 4 * uint64_t(rank)) {
      loaded = loading;
      loading = 0;
    }
    auto all = sync.all_loaded(loaded);
    if (!all) return lost(sync, all.error());
    if (*all > shown) {
      if (loaded < *all) {
        std::fprintf(stderr, "FAIL: rank %d switched at frame %llu before loading\n", rank, (unsigned long long)k);
        return 1;
      }
      shown = *all;
      switches.push_back(k);
    }
    if (auto s = sync.barrier_before_swap(); !s) return lost(sync, s);
  }
  std::vector<uint64_t> want;
  for (uint32_t g = 1; g <= asked_generation(frames - 1); ++g) {
    const uint64_t at = kFirstLoad + (g - 1) * kLoadEvery + 3 + 4 * uint64_t(sync.size() - 1);
    if (at < frames) want.push_back(at);
  }
  uint64_t h = 0;
  for (uint64_t f : switches) h = h * 1000003u + f;
  failures += check_all_equal(MPI_COMM_WORLD, h, "scene switch frames", frames);
  if (switches != want) {
    std::fprintf(stderr, "FAIL: rank %d: %zu scene switches, not on the frames the slowest rank's loads give\n", rank,
                 switches.size());
    ++failures;
  }
  if (rank == 0 && failures == 0) {
    std::printf(
        "lockstep: %d ranks, %llu frames in lockstep (%.1f s), %zu scene switches, each on the same frame "
        "on every rank (first on frame %llu)\n",
        sync.size(), (unsigned long long)frames,
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), switches.size(),
        (unsigned long long)(switches.empty() ? 0 : switches[0]));
  }
  return failures ? 1 : 0;
}

// kill / hang: runs frames until the fault; the faulty rank dies or sleeps, the others detect it.
int fault(ClusterSync& sync, uint64_t at, int faulty, double sleep_s) {
  for (uint64_t k = 0; k < at + 1000; ++k) {
    if (k == at && sync.rank() == faulty) {
      std::fprintf(stderr, "rank %d: %s at frame %llu\n", faulty, sleep_s > 0 ? "hanging" : "killing myself",
                   (unsigned long long)k);
      std::fflush(stderr);
      if (sleep_s > 0) {
        std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
        return 0;
      }
      raise(SIGKILL);
    }
    FrameState state;
    if (sync.rank() == 0) state = make_state(k);
    if (auto s = sync.broadcast(state); !s) return lost(sync, s);
    if (auto s = sync.barrier_before_swap(); !s) return lost(sync, s);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  std::fprintf(stderr, "FAIL: rank %d: nobody noticed the fault\n", sync.rank());
  return 1;
}

// The three-film site's outputs of one frame, rendered from the state's eye path.
struct SiteRenderer {
  scenes::Installation inst;
  std::vector<viewer::FilmGeometry> films;
  viewer::SceneContent content;
  std::unique_ptr<viewer::Renderer> renderer;

  Status open() {
    auto r = scenes::parse_installation(viewer::testing::kThreeFilmSite, "/test/three_films.json");
    if (!r) return r.error();
    inst = *r;
    films = viewer::film_geometry(inst);
    std::vector<Isometry3> poses;
    for (const auto& f : films) poses.push_back(f.T_R_from_S);
    content.models.push_back(
        viewer::testing::place(viewer::testing::marker_cloud(viewer::testing::site_markers(poses)), 3));
    std::string why;
    viewer::GlContext* context = viewer::testing::offscreen(&why);
    if (!context) return Error("no OSMesa context: " + why);
    auto created = viewer::Renderer::create(*context);
    if (!created) return created.error();
    renderer = std::move(*created);
    return renderer->set_scene(content);
  }
  // The device rank's plan for frame k: every output's eye from the walking viewer (its mirror
  // image on the other side), in the output's film frame.
  std::vector<OutputView> plan(uint64_t k) const {
    const Vec3 eye_r = make_state(k).viewers[0].eye_m;
    std::vector<OutputView> views;
    for (uint32_t o = 0; o < inst.outputs.size(); ++o) {
      const auto& out = inst.outputs[o];
      auto e = viewer::eye_in_film(films[out.film_index], eye_r);
      Vec3 eye = e.side == out.view ? e.eye_m : Vec3(e.eye_m.x(), e.eye_m.y(), -e.eye_m.z());
      views.push_back({o, eye, 1.0, 0});
    }
    return views;
  }
  Result<viewer::Image> render(const FrameState& state, size_t output) {
    const auto& out = inst.outputs[output];
    std::vector<viewer::SceneModel> models = content.models;
    for (size_t m = 0; m < models.size() && m < state.models.size(); ++m) {
      const auto& a = state.models[m].affine;
      Eigen::Affine3d t = Eigen::Affine3d::Identity();
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) t.matrix()(r, c) = a[size_t(r * 4 + c)];
      }
      models[m].model_to_screen = t;
    }
    if (auto s = viewer::place_scene_for_film(*renderer, models, films[out.film_index]); !s) return s.error();
    viewer::PlannedView planned;
    for (const auto& v : state.views) {
      if (v.output == output) {
        planned.eye_m = v.eye_m;
        planned.intensity = v.intensity;
      }
    }
    auto view = renderer->render_view(viewer::make_film_view_spec(inst, out, planned));
    if (!view) return view.error();
    return renderer->render_output_image(*view, out);
  }
  FrameState state(uint64_t k) const {
    FrameState s = make_state(k);
    s.views = plan(k);
    return s;
  }
};

std::filesystem::path frame_file(const std::filesystem::path& dir, const std::string& output, uint64_t k) {
  return dir / (output + "-" + std::to_string(k) + ".rgba");
}

int render(ClusterSync& sync, const std::filesystem::path& dir, uint64_t frames) {
  SiteRenderer site;
  if (auto s = site.open(); !s) {
    std::fprintf(stderr, "rank %d: %s\n", sync.rank(), s.error().message.c_str());
    return 1;
  }
  auto mine = scenes::outputs_of_rank(site.inst, sync.rank(), sync.size());
  if (!mine) {
    std::fprintf(stderr, "rank %d: %s\n", sync.rank(), mine.error().message.c_str());
    return 1;
  }
  for (uint64_t k = 0; k < frames; ++k) {
    FrameState state;
    if (sync.rank() == 0) state = site.state(k);
    if (auto s = sync.broadcast(state); !s) return lost(sync, s);
    for (size_t o : *mine) {
      auto image = site.render(state, o);
      if (!image) {
        std::fprintf(stderr, "rank %d: %s\n", sync.rank(), image.error().message.c_str());
        return 1;
      }
      std::ofstream f(frame_file(dir, site.inst.outputs[o].name, state.frame), std::ios::binary);
      f.write(reinterpret_cast<const char*>(image->rgba.data()), std::streamsize(image->rgba.size()));
    }
    if (auto s = sync.barrier_before_swap(); !s) return lost(sync, s);
  }
  return 0;
}

int reference(const std::filesystem::path& dir, uint64_t frames) {
  SiteRenderer site;
  if (auto s = site.open(); !s) {
    std::fprintf(stderr, "reference: %s\n", s.error().message.c_str());
    return 1;
  }
  int compared = 0, failures = 0;
  for (uint64_t k = 0; k < frames; ++k) {
    const FrameState state = site.state(k);
    for (size_t o = 0; o < site.inst.outputs.size(); ++o) {
      auto image = site.render(state, o);
      if (!image) {
        std::fprintf(stderr, "reference: %s\n", image.error().message.c_str());
        return 1;
      }
      const auto path = frame_file(dir, site.inst.outputs[o].name, k);
      std::ifstream f(path, std::ios::binary);
      std::vector<uint8_t> got((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
      if (got != image->rgba) {
        std::fprintf(stderr, "FAIL: %s differs from the single-process rendering (%zu vs %zu bytes)\n", path.c_str(),
                     got.size(), image->rgba.size());
        ++failures;
      }
      ++compared;
    }
  }
  std::printf("reference: %d cluster images compared with the single-process rendering, %d differ\n", compared,
              failures);
  return failures ? 1 : 0;
}

}  // namespace
}  // namespace fog::cluster

int main(int argc, char** argv) {
  using namespace fog::cluster;
  if (argc < 2) {
    std::fprintf(stderr, "usage: cluster_ranks SCENARIO ARGS...\n");
    return 2;
  }
  const std::string scenario = argv[1];
  if (scenario == "reference" && argc == 4) return reference(argv[2], std::stoull(argv[3]));
  ClusterOptions options;
  // Short, so the fault tests take a second; CLUSTER_RANKS_DEFAULT_TIMEOUTS=1 keeps the defaults
  // (to see how long a real job takes to end).
  if (!std::getenv("CLUSTER_RANKS_DEFAULT_TIMEOUTS")) options.frame_timeout_s = 0.5;
  options.startup_timeout_s = 20;
  options.roll_call_s = 1.0;  // ranks sharing two busy cores answer late
  options.startup_log_every_s = 0.5;
  // As the runtime's signal handling will: a stop signal goes to the sync (mpirun aborting the
  // job after a rank died sends SIGTERM to the survivors).
  std::signal(SIGTERM, on_stop_signal);
  std::signal(SIGINT, on_stop_signal);
  std::signal(SIGUSR2, on_stop_signal);  // fogscreen-mpirun's stop (docs/cluster.md)
  auto sync = ClusterSync::init(&argc, &argv, options);
  if (!sync) {
    std::fprintf(stderr, "%s\n", sync.error().message.c_str());
    return 1;
  }
  if (scenario == "late" && argc == 4 && (*sync)->rank() == std::atoi(argv[2])) {
    // A rank whose own start-up (devices, the first scene) takes longer than the others'. (A
    // rank late into MPI_Init holds the others inside MPI_Init, which is collective in Open MPI.)
    std::this_thread::sleep_for(std::chrono::duration<double>(std::atof(argv[3])));
  }
  if (auto s = (*sync)->startup(); !s) return lost(**sync, s);
  int rc = 2;
  if (scenario == "lockstep" && (argc == 3 || argc == 4))
    rc = lockstep(**sync, std::stoull(argv[2]), argc == 4 ? std::atof(argv[3]) : 0.0);
  else if (scenario == "kill" && argc == 4)
    rc = fault(**sync, std::stoull(argv[2]), std::atoi(argv[3]), 0);
  else if (scenario == "hang" && argc == 5)
    rc = fault(**sync, std::stoull(argv[2]), std::atoi(argv[3]), std::atof(argv[4]));
  else if (scenario == "late" && argc == 4)
    rc = lockstep(**sync, 60, 0.0);
  else if (scenario == "render" && argc == 4)
    rc = render(**sync, argv[2], std::stoull(argv[3]));
  else
    std::fprintf(stderr, "unknown scenario or arguments: %s\n", scenario.c_str());
  return rc;
}
