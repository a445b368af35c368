// `fogscreen stereo-match LEFT RIGHT --max-disparity N --out DISP.png`: the graph-cut matcher of
// the stereo flow on a rectified pair (or, with --occlusions, the Kolmogorov-Zabih matcher that
// reports occluded pixels; or StereoSGBM); optionally scored against a ground-truth disparity image.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include "command.hpp"
#include "fog/reconstruction/stereo.hpp"

namespace {

struct StereoMatchArgs {
  std::string left, right, out, truth;
  double truth_scale = 16.0;
  int border_px = 0;
  bool sgbm = false;
  bool occlusions = false;
  fog::reconstruction::stereo::MatcherOptions options;
  fog::reconstruction::stereo::OcclusionMatcherOptions occlusion;
  // Shared flags given explicitly on the command line (they then apply to --occlusions too; its
  // own defaults hold otherwise).
  bool seed_given = false, truncation_given = false, edge_threshold_given = false;
};

int run_stereo_match(const StereoMatchArgs& a) {
  namespace st = fog::reconstruction::stereo;
  auto left = st::read_image(a.left);
  if (!left) return std::fprintf(stderr, "stereo-match: %s\n", left.error().message.c_str()), 1;
  auto right = st::read_image(a.right);
  if (!right) return std::fprintf(stderr, "stereo-match: %s\n", right.error().message.c_str()), 1;
  if (a.sgbm && a.occlusions)
    return std::fprintf(stderr, "stereo-match: --sgbm and --occlusions exclude each other\n"), 1;
  st::OcclusionMatcherOptions kz = a.occlusion;
  kz.max_disparity = a.options.max_disparity;
  if (a.seed_given) kz.seed = a.options.expansion.seed;
  if (a.truncation_given) kz.truncation = a.options.truncation;
  if (a.edge_threshold_given) kz.edge_threshold = a.options.edge_threshold;
  const auto t0 = std::chrono::steady_clock::now();
  fog::Result<st::DisparityMap> map = fog::Error("no matcher ran");
  size_t occluded = 0;
  double occlusion_cost = 0, lambda = 0;
  if (a.sgbm) {
    map = st::match_sgbm(*left, *right, a.options.max_disparity);
  } else if (a.occlusions) {
    auto solved = st::solve_rectified_occlusions(*left, *right, kz);
    if (solved) {
      occluded = solved->occluded;
      occlusion_cost = solved->occlusion_cost;
      lambda = solved->smoothness;
      map = kz.fill_occlusions ? st::fill_occlusions(solved->map) : std::move(solved->map);
    } else {
      map = solved.error();
    }
  } else {
    map = st::match_rectified(*left, *right, a.options);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!map) return std::fprintf(stderr, "stereo-match: %s\n", map.error().message.c_str()), 1;
  if (a.occlusions) {
    std::printf(
        "occlusions (K %.2f, lambda %.2f): energy %.0f (all-occluded start %.0f), %d cycles%s, %zu occluded%s, %.2f "
        "s\n",
        occlusion_cost, lambda, map->energy, map->initial_energy, map->cycles,
        map->converged ? " (converged)" : " (max cycles reached)", occluded,
        kz.fill_occlusions ? " (filled)" : " (written as 0 = unknown)", seconds);
  } else if (!a.sgbm) {
    std::printf("energy %.0f (winner-take-all start %.0f), %d cycles%s, %.2f s\n", map->energy, map->initial_energy,
                map->cycles, map->converged ? " (converged)" : " (max cycles reached)", seconds);
  } else {
    std::printf("StereoSGBM %.2f s\n", seconds);
  }
  if (fog::Status s = st::write_disparity_png(a.out, *map); !s) {
    return std::fprintf(stderr, "stereo-match: %s\n", s.error().message.c_str()), 1;
  }
  if (!a.truth.empty()) {
    auto truth = st::read_disparity(a.truth, a.truth_scale);
    if (!truth) return std::fprintf(stderr, "stereo-match: %s\n", truth.error().message.c_str()), 1;
    if (truth->width != map->width || truth->height != map->height) {
      return std::fprintf(stderr, "stereo-match: %s: size differs from the left image\n", a.truth.c_str()), 1;
    }
    const st::DisparityScore s = st::score_disparity(*map, *truth, 1.0, a.border_px);
    std::printf(
        "bad pixels (|error| > 1): %.2f %% non-occluded, %.2f %% all with ground truth; "
        "mean |error| %.3f px; %zu without estimate\n",
        s.bad_percent_nonocc, s.bad_percent_all, s.mean_abs_error, s.unknown);
  }
  return 0;
}

}  // namespace

FOG_COMMAND(
    stereo_match, "stereo-match", "Graph-cut stereo on a rectified pair -> 16-bit disparity PNG", [](CLI::App& sub) {
      auto a = std::make_shared<StereoMatchArgs>();
      sub.add_option("left", a->left, "left image (PNG/PGM/JPEG)")->required()->check(CLI::ExistingFile);
      sub.add_option("right", a->right, "right image")->required()->check(CLI::ExistingFile);
      sub.add_option("--out", a->out, "disparity PNG, 16-bit, disparity x 256, 0 = unknown")
          ->required()
          ->check(fog::app::writable_file());
      sub.add_option("--max-disparity", a->options.max_disparity, "number of disparity labels (0..N-1)")
          ->capture_default_str()
          ->check(CLI::Range(2, 1024));
      sub.add_option("--window-radius", a->options.window_radius, "SSD window radius (px)")->capture_default_str();
      sub.add_option("--smoothness", a->options.smoothness, "smoothness weight K (cost of a disparity jump)")
          ->capture_default_str()
          ->check(fog::app::finite_range(0, 1e9));
      auto* truncation = sub.add_option("--truncation", a->options.truncation, "data cost cap")
                             ->capture_default_str()
                             ->check(fog::app::finite_range(0, 1e9));
      auto* seed = sub.add_option("--seed", a->options.expansion.seed, "label order seed")->capture_default_str();
      sub.add_option("--smoothness-truncation", a->options.expansion.linear_truncation,
                     "labels over which the smoothness cost rises to K (0 = Potts)")
          ->capture_default_str();
      auto* edge_threshold =
          sub.add_option("--edge-threshold", a->options.edge_threshold, "intensity step counted as an edge")
              ->capture_default_str()
              ->check(fog::app::finite_range(0, 1e9));
      sub.add_option("--same-surface-factor", a->options.same_surface_factor, "K x factor away from edges")
          ->capture_default_str()
          ->check(fog::app::finite_range(0, 1e9));
      sub.add_flag("!--no-subpixel", a->options.subpixel,
                   "integer disparities (score against integer ground truth like the tests)");
      sub.add_flag("--sgbm", a->sgbm, "run OpenCV StereoSGBM instead, for comparison");
      sub.add_flag("--occlusions", a->occlusions,
                   "Kolmogorov-Zabih matcher with occlusions and uniqueness (occluded pixels written as unknown; "
                   "--seed, --truncation and --edge-threshold apply when given, else its own defaults 1, 400, 16)");
      sub.add_option("--occlusion-cost", a->occlusion.occlusion_cost,
                     "--occlusions: K per occluded pixel (0 = automatic from the data costs)")
          ->capture_default_str()
          ->check(fog::app::finite_range(0, 1e9));
      sub.add_option("--occlusion-lambda", a->occlusion.smoothness,
                     "--occlusions: smoothness lambda (0 = automatic, K / 5)")
          ->capture_default_str()
          ->check(fog::app::finite_range(0, 1e9));
      sub.add_option("--occlusion-same-surface-factor", a->occlusion.same_surface_factor,
                     "--occlusions: lambda x factor where neither image has an edge")
          ->capture_default_str()
          ->check(fog::app::finite_range(0, 1e9));
      sub.add_flag("--fill-occlusions", a->occlusion.fill_occlusions,
                   "--occlusions: occluded pixels take the smaller neighbouring disparity of their row");
      sub.add_option("--truth", a->truth, "ground-truth disparity image to score against");
      sub.add_option("--truth-scale", a->truth_scale, "ground-truth value per pixel of disparity")
          ->capture_default_str()
          ->check(fog::app::finite_range(1e-6, 1e6));
      sub.add_option("--border", a->border_px, "pixels ignored along each edge when scoring")->capture_default_str();
      return [a, truncation, seed, edge_threshold] {
        a->truncation_given = truncation->count() > 0;
        a->seed_given = seed->count() > 0;
        a->edge_threshold_given = edge_threshold->count() > 0;
        return run_stereo_match(*a);
      };
    });
