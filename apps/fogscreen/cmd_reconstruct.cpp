// `fogscreen reconstruct DATASET --flow laser|stereo --out model.ply [--mesh]`: runs a
// reconstruction flow on an acquisition data set (docs/reconstruction.md) and writes the model as
// PLY, with a progress bar on stderr. --params passes the flow's parameters as a JSON object;
// --evaluate scores the model against the data set's ground-truth geometry (simulated runs).
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "fog/core/config.hpp"
#include "fog/core/progress.hpp"
#include "fog/reconstruction/acquisition.hpp"
#include "fog/reconstruction/flows.hpp"
#include "fog/reconstruction/stereo_flow.hpp"
#include "fog/scenes/loaders.hpp"

namespace {

namespace rc = fog::reconstruction;

struct ReconstructArgs {
  std::string dataset;
  std::string flow = "laser";
  std::string out;
  std::string params = "{}";
  bool mesh = false;
  bool ascii = false;
  bool evaluate = false;
  std::string compare;  // reference model (PLY) to measure the distances to
  int threads = 0;
};

int run_reconstruct(const ReconstructArgs& a) {
  auto flow = rc::find_flow(a.flow);
  if (!flow) return std::fprintf(stderr, "fogscreen reconstruct: %s\n", flow.error().message.c_str()), 1;
  rc::FlowOptions options;
  options.mesh = a.mesh;
  options.threads = a.threads;
  auto params = fog::parse_json(a.params, "--params");
  if (!params) return std::fprintf(stderr, "fogscreen reconstruct: %s\n", params.error().message.c_str()), 1;
  options.params = std::move(*params);
  const auto start = std::chrono::steady_clock::now();
  auto progress = std::make_shared<fog::Progress>("reconstruct");
  auto model =
      (*flow)(a.dataset, options, [progress](double f, const std::string& stage) { progress->update(f, stage); });
  progress->finish();
  if (!model) return std::fprintf(stderr, "fogscreen reconstruct: %s\n", model.error().message.c_str()), 1;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto format = a.ascii ? fog::scenes::PlyFormat::kAscii : fog::scenes::PlyFormat::kBinaryLittleEndian;
  if (auto st = fog::scenes::write_ply(a.out, *model, format); !st) {
    return std::fprintf(stderr, "fogscreen reconstruct: %s\n", st.error().message.c_str()), 1;
  }
  std::printf("%s: %zu points, %zu triangles (flow %s, %.1f s)\n", a.out.c_str(), model->point_count(),
              model->triangle_count(), a.flow.c_str(), seconds);
  if (a.evaluate) {
    auto ds = rc::load_acquisition(a.dataset);
    if (!ds) return std::fprintf(stderr, "fogscreen reconstruct: %s\n", ds.error().message.c_str()), 1;
    if (!ds->ground_truth.geometry) {
      return std::fprintf(stderr, "fogscreen reconstruct: %s: no ground-truth geometry to evaluate against\n",
                          a.dataset.c_str()),
             1;
    }
    const auto d = rc::stereo::distances_to_scene(*model, *ds->ground_truth.geometry);
    std::printf(
        "point-to-surface distance: mean %.4f m, median %.4f m, 95th %.4f m, %.1f %% within 5 cm (%zu points)\n",
        d.mean_m, d.median_m, d.p95_m, 100 * d.within_5cm, d.count);
  }
  if (!a.compare.empty()) {
    auto reference = fog::scenes::load_model(a.compare);
    if (!reference) return std::fprintf(stderr, "fogscreen reconstruct: %s\n", reference.error().message.c_str()), 1;
    const auto d = rc::stereo::distances_to_points(*model, *reference);
    std::printf(
        "distance to %s: mean %.4f m, median %.4f m, 95th %.4f m, %.1f %% within 5 cm (%zu points, capped at 2 m)\n",
        a.compare.c_str(), d.mean_m, d.median_m, d.p95_m, 100 * d.within_5cm, d.count);
  }
  return 0;
}

}  // namespace

FOG_COMMAND(
    reconstruct, "reconstruct", "Run a reconstruction flow on an acquisition data set -> PLY model", [](CLI::App& sub) {
      auto a = std::make_shared<ReconstructArgs>();
      sub.add_option("dataset", a->dataset, "acquisition data set folder")->required()->check(CLI::ExistingDirectory);
      sub.add_option("--flow", a->flow, "reconstruction flow (laser, stereo)")->capture_default_str();
      sub.add_option("--out", a->out, "PLY file to write")->required()->check(fog::app::writable_file());
      sub.add_flag("--mesh", a->mesh,
                   "also build a mesh (laser: along the sweeps; stereo: over each panorama's depth grid)");
      sub.add_option("--params", a->params, "flow parameters as a JSON object (docs/reconstruction.md)")
          ->capture_default_str();
      sub.add_option("--threads", a->threads, "worker threads (0 = all cores)")->capture_default_str();
      sub.add_flag("--ascii", a->ascii, "write ASCII PLY instead of binary");
      sub.add_flag("--evaluate", a->evaluate,
                   "print point-to-surface distances against the ground-truth geometry (simulated runs)");
      sub.add_option("--compare", a->compare,
                     "print each point's distance to the nearest point of this model (e.g. the laser model)")
          ->check(CLI::ExistingFile);
      return [a] { return run_reconstruct(*a); };
    });
