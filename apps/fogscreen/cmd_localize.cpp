// `fogscreen localize LOG --out FILE`: 2D localization without odometry (correlative + NDT scan matching, a
// pose graph with loop closures, every scan against the final map) of a CARMEN log or of the L1
// scans of an acquisition data set; writes "timestamp x y theta" per scan. With --evaluate the
// result is scored against the poses the log carries (or the data set's ground truth).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "fog/core/progress.hpp"
#include "fog/reconstruction/carmen.hpp"
#include "fog/reconstruction/localization.hpp"

namespace {

namespace fs = std::filesystem;
namespace rc = fog::reconstruction;

struct LocalizeArgs {
  std::string input;
  std::string out;
  size_t first = 0;  // 0 = all scans
  bool evaluate = false;
  bool no_refine = false;
};

void print_errors(const char* what, const rc::TrajectoryErrors& e) {
  constexpr double kDeg = 57.29577951308232;
  std::printf("%s: %zu poses, ATE RMS %.3f m, RPE 1 m %.3f m / %.2f deg, RPE 5 m %.3f m / %.2f deg\n", what, e.count,
              e.ate_rms_m, e.rpe_1m_rms_m, e.rpe_1m_rms_rad * kDeg, e.rpe_5m_rms_m, e.rpe_5m_rms_rad * kDeg);
  // Kuemmerle et al. 2009 style: mean +- std of the relative-motion error over pose pairs.
  const auto relative = [&](const char* pairs, const rc::TrajectoryErrors::Relative& r) {
    if (r.pairs == 0) return std::printf("%s: relative, %s: no pairs\n", what, pairs), void();
    std::printf("%s: relative, %s: translation %.3f +- %.3f m, rotation %.2f +- %.2f deg (%zu pairs)\n", what, pairs,
                r.trans_mean_m, r.trans_std_m, r.rot_mean_rad * kDeg, r.rot_std_rad * kDeg, r.pairs);
  };
  relative("pairs 1 m apart", e.by_distance);
  relative("pairs 5 s apart", e.by_time);
}

int run_localize(const LocalizeArgs& a) {
  rc::LocalizationOptions options;
  options.refine_against_map = !a.no_refine;
  const auto start = std::chrono::steady_clock::now();
  fog::Progress progress("localize");
  const auto show_progress = [&progress](double f, const std::string& stage) { progress.update(f, stage); };
  std::vector<rc::TimedPose2> poses;
  std::vector<fog::Pose2> reference;
  size_t keyframes = 0, loops = 0;
  std::error_code ec;
  if (fs::is_directory(a.input, ec)) {
    auto ds = rc::load_acquisition(a.input);
    if (!ds) return std::fprintf(stderr, "fogscreen localize: %s\n", ds.error().message.c_str()), 1;
    if (a.first > 0) {
      for (auto& l : ds->lasers) {
        if (l.role == "localization" && l.scans.size() > a.first) l.scans.resize(a.first);
      }
    }
    auto result = rc::localize_dataset(*ds, options, show_progress);
    progress.finish();
    if (!result) return std::fprintf(stderr, "fogscreen localize: %s\n", result.error().message.c_str()), 1;
    poses = std::move(*result);
    if (a.evaluate) {
      if (ds->ground_truth.trajectory.empty()) {
        std::fprintf(stderr, "fogscreen localize: %s: no ground-truth trajectory to evaluate against\n",
                     a.input.c_str());
        return 1;
      }
      for (const auto& p : poses) {
        auto gt = rc::interpolate_pose(ds->ground_truth.trajectory, p.stamp_s, 0.1);
        reference.push_back(gt ? *gt : fog::Pose2{});
      }
    }
  } else {
    std::vector<std::string> skipped;
    auto log = rc::read_carmen_log(a.input, &skipped);
    for (const auto& s : skipped) std::fprintf(stderr, "fogscreen localize: skipped %s\n", s.c_str());
    if (!log) return std::fprintf(stderr, "fogscreen localize: %s\n", log.error().message.c_str()), 1;
    if (a.first > 0 && log->size() > a.first) log->resize(a.first);
    auto result = rc::localize_scans(rc::planar_scans(*log, options), options, show_progress);
    progress.finish();
    if (!result) return std::fprintf(stderr, "fogscreen localize: %s\n", result.error().message.c_str()), 1;
    poses = std::move(result->poses);
    keyframes = result->keyframes;
    loops = result->loop_closures;
    for (const auto& s : *log) reference.push_back(s.pose);
  }
  if (auto st = rc::write_trajectory(a.out, poses); !st) {
    return std::fprintf(stderr, "fogscreen localize: %s\n", st.error().message.c_str()), 1;
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "%s: %zu poses", a.out.c_str(), poses.size());
  if (keyframes) std::fprintf(stderr, ", %zu key scans, %zu loop closures", keyframes, loops);
  std::fprintf(stderr, " (%.1f s)\n", seconds);
  if (a.evaluate) {
    std::vector<fog::Pose2> estimate;
    std::vector<double> stamps;
    for (const auto& p : poses) {
      estimate.push_back(p.pose);
      stamps.push_back(p.stamp_s);
    }
    print_errors(a.input.c_str(), rc::compare_trajectories(estimate, reference, stamps));
  }
  return 0;
}

}  // namespace

FOG_COMMAND(localize, "localize", "Localize a CARMEN log or a data set's L1 scans without odometry -> trajectory",
            [](CLI::App& sub) {
              auto a = std::make_shared<LocalizeArgs>();
              sub.add_option("log", a->input, "CARMEN log (gzip or plain) or acquisition data set folder")
                  ->required()
                  ->check(CLI::ExistingPath);
              sub.add_option("--out", a->out, "trajectory file to write (timestamp x y theta per scan)")
                  ->required()
                  ->check(fog::app::writable_file());
              sub.add_option("--first", a->first, "use only the first N scans (0 = all)")->capture_default_str();
              sub.add_flag("--evaluate", a->evaluate,
                           "print ATE / RPE against the log's poses (CARMEN) or the ground truth (data set)");
              sub.add_flag("--no-refine", a->no_refine, "skip the final pass of every scan against the map");
              return [a] { return run_localize(*a); };
            });
