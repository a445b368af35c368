// Mapping and localization (source paper, section 5): scan-to-local-map odometry (a correlative
// search with a motion prior, its distinct peaks judged by free-space consistency, refined by NDT)
// builds a chain of key scans, loop closures match a key scan against earlier nearby ones, the
// pose graph is optimised over all poses at once, the key scans are globally aligned
// (scan_alignment.cpp), and a last pass localises every scan against the whole map.
#include <algorithm>
#include <chrono>
#include <memory>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>
#include <ctime>

#include "fog/reconstruction/localization.hpp"
#include "fog/reconstruction/pose_graph.hpp"

namespace fog::reconstruction {
namespace {

constexpr int kLoopNeighbourhood = 2;        // a loop candidate's map: its node +- this many
constexpr double kMinTrackingOverlap = 0.3;  // below this a match is not trusted; keep the prior
constexpr int kGraphIterations = 10;
const SearchWindow kLoopWindow{2.0, 0.4, 0.35, 0.0873};
constexpr double kLoopOutlierSigma = 10.0;  // a closure this many sigma off after optimising is false

Pose2 between(const Pose2& a, const Pose2& b) { return a.inverse().compose(b); }

// CPU time of the calling thread: the stage timings say what one core spends, whatever the load.
double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

std::vector<Vec2> transformed(const std::vector<Vec2>& pts, const Pose2& pose) {
  std::vector<Vec2> out;
  out.reserve(pts.size());
  for (const auto& p : pts) out.push_back(pose.apply(p));
  return out;
}

}  // namespace

Result<LocalizationResult> localize_scans(const std::vector<PlanarScan>& scans, const LocalizationOptions& o,
                                          const ProgressFn& progress) {
  if (scans.empty()) return Error("localize: no scans");
  const NdtOptions& ndt = o.ndt;
  PoseGraph graph;
  std::vector<size_t> key_scan;               // scan index of each node
  std::vector<int> anchor(scans.size());      // node each scan's pose is kept relative to
  std::vector<Pose2> relative(scans.size());  // pose of the scan in its anchor node's frame
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  info(0, 0) = info(1, 1) = 1.0 / (o.edge_sigma_m * o.edge_sigma_m);
  info(2, 2) = 1.0 / (o.edge_sigma_rad * o.edge_sigma_rad);
  LocalizationResult result;

  // Two frames, as in Hess et al. 2016: the tracker's own (local) frame, in which every node keeps
  // the pose the scan-to-map matching gave it (never moved by the optimisation, so tracking does
  // not depend on the graph), and the map (global) frame of the optimised graph.
  std::vector<Pose2> local_nodes;
  auto world_of = [&](size_t i) { return graph.nodes[static_cast<size_t>(anchor[i])].compose(relative[i]); };
  auto local_of = [&](size_t i) { return local_nodes[static_cast<size_t>(anchor[i])].compose(relative[i]); };
  auto local_map = [&](int first_node, int last_node, const std::vector<Pose2>& at_nodes) {
    std::vector<Vec2> pts;
    for (int k = std::max(0, first_node); k <= last_node && k < static_cast<int>(at_nodes.size()); ++k) {
      auto t = transformed(scans[key_scan[static_cast<size_t>(k)]].points, at_nodes[static_cast<size_t>(k)]);
      pts.insert(pts.end(), t.begin(), t.end());
    }
    return pts;
  };

  // A key scan's wall segments (neighbouring returns joined) in its own frame.
  auto key_segments = [&](const std::vector<Vec2>& pts) {
    std::vector<std::pair<Vec2, Vec2>> segs;
    for (size_t j = 1; j < pts.size(); ++j) {
      const double gap = (pts[j] - pts[j - 1]).norm();
      const double range = std::min(pts[j].norm(), pts[j - 1].norm());
      if (gap <= o.link_max_m && gap <= o.link_gap_ratio * range) segs.emplace_back(pts[j - 1], pts[j]);
    }
    return segs;
  };
  graph.nodes.push_back(Pose2{});
  local_nodes.push_back(Pose2{});
  key_scan.push_back(0);
  anchor[0] = 0;
  std::unique_ptr<NdtPyramid> tracker;
  std::unique_ptr<CorrelativeGrid> correlative;
  // Each node's key scan drawn once into the likelihood field's lattice (tracker frame, where its
  // pose never changes): the local map's field is assembled from the last nodes' patches.
  std::vector<std::unique_ptr<CorrelativePatch>> node_patch;
  auto add_patch = [&](int k) {
    const Pose2& at = local_nodes[static_cast<size_t>(k)];
    std::vector<std::pair<Vec2, Vec2>> segs = key_segments(scans[key_scan[static_cast<size_t>(k)]].points);
    for (auto& [a, b] : segs) a = at.apply(a), b = at.apply(b);
    node_patch.push_back(std::make_unique<CorrelativePatch>(local_map(k, k, local_nodes), o.correlative, segs));
  };
  add_patch(0);
  bool tracker_stale = true;
  std::vector<Vec2> free_map;             // the local map's points, thinned, for the free-space check
  std::vector<FreeSpaceCheck> node_free;  // each node's key scan as seen free space
  node_free.emplace_back(scans[0].points, o.free_space);
  std::vector<int> free_nodes;  // the local map's nodes
  // Scan points (every second one) at `pose` inside the free space the local map's key scans saw.
  auto reverse_free_space = [&](const std::vector<Vec2>& scan, const Pose2& pose) {
    std::vector<Vec2> placed;
    placed.reserve(scan.size() / 2 + 1);
    for (size_t j = 0; j < scan.size(); j += 2) placed.push_back(pose.apply(scan[j]));
    FreeSpaceScore total;
    for (int k : free_nodes) {
      const FreeSpaceScore s = node_free[static_cast<size_t>(k)].score(placed, local_nodes[static_cast<size_t>(k)]);
      total.checked += s.checked;
      total.violations += s.violations;
    }
    total.fraction = total.checked ? static_cast<double>(total.violations) / static_cast<double>(total.checked) : 0.0;
    return total;
  };
  Pose2 velocity;  // motion between the last two scans: the prior for the next one
  const size_t total = scans.size();

  // Loop closures and the graph optimisation run as one job per new node, on a worker thread when
  // background_closures (else inline, at launch), and are taken up when the next node is added: a
  // point fixed by the data, so that both give the same poses. A job works on copies of what the
  // tracker goes on changing (the map-frame estimates, the tracker-frame poses, the key-scan list);
  // the finished submaps, the unconfirmed closures and the count of edges since the last
  // optimisation belong to the jobs alone (one at a time).
  struct ClosureJob {
    int node = 0;
    size_t scan = 0;
    bool dense = false;
    bool optimize = false;                         // optimise the graph first (the previous job asked for it)
    PoseGraph graph;                               // at launch: the nodes, and the edges when optimizing
    std::vector<Pose2> local;                      // tracker-frame poses of the nodes
    std::vector<const CorrelativePatch*> patches;  // of the nodes (immutable, never freed during the run)
    std::vector<size_t> keys;                      // scan of each node
    std::vector<std::pair<int, int>> finish;       // submaps (first, last node) to finish first
    // Results, taken up at the next node.
    std::vector<PoseEdge> edges;
    bool optimized = false;
    bool removed = false;  // outliers dropped from graph.edges (the launch's edges, in order)
    size_t launch_edges = 0;
    bool request_optimize = false;
    int iterations = 0;
    double cpu_s = 0, optimize_cpu_s = 0;
  };
  auto map_points = [&](const std::vector<size_t>& keys, int first_node, int last_node, const std::vector<Pose2>& at) {
    std::vector<Vec2> pts;
    const int end = std::min(last_node + 1, static_cast<int>(std::min(at.size(), keys.size())));
    for (int k = std::max(0, first_node); k < end; ++k) {
      auto t = transformed(scans[keys[static_cast<size_t>(k)]].points, at[static_cast<size_t>(k)]);
      pts.insert(pts.end(), t.begin(), t.end());
    }
    return pts;
  };

  // Finished submaps: the key scans of consecutive nodes in the frame of the first one (rigid from
  // then on), as a correlative field for the branch-and-bound search of loop closures, NDT grids
  // for the sub-cell refinement, and a thinned copy for the free-space check.
  struct Submap {
    int first = 0, last = 0;                 // nodes [first, last]; `first` is the submap's frame
    std::unique_ptr<CorrelativeGrid> field;  // in the tracker's frame, where `frame` is the first node's pose
    Pose2 frame;
    std::unique_ptr<NdtPyramid> ndt;
    std::vector<Vec2> thinned;
    std::vector<Vec2> centres;                                // its nodes' positions in its frame
    std::vector<Pose2> poses;                                 // its nodes' poses in its frame
    std::vector<std::shared_ptr<const FreeSpaceCheck>> free;  // its key scans' seen free space
  };
  std::vector<Submap> submaps;  // owned by the jobs
  auto finish_submap = [&](const ClosureJob& job, int first, int last) {
    Submap sm;
    sm.first = first;
    sm.last = last;
    const Pose2 to_local = job.local[static_cast<size_t>(first)].inverse();
    std::vector<Vec2> pts = transformed(map_points(job.keys, first, last, job.local), to_local);
    // The field in the tracker's frame, assembled from the key scans' patches (drawn once each;
    // drawing the submap's points and segments again cost aces 7-80 ms per submap).
    sm.frame = job.local[static_cast<size_t>(first)];
    std::vector<const CorrelativePatch*> parts;
    for (int k = first; k <= last; ++k) parts.push_back(job.patches[static_cast<size_t>(k)]);
    sm.field = std::make_unique<CorrelativeGrid>(parts, o.correlative);
    sm.ndt = std::make_unique<NdtPyramid>(pts, ndt);
    const size_t keep = std::max<size_t>(1, o.free_space_points);
    const double stride = std::max(1.0, static_cast<double>(pts.size()) / static_cast<double>(keep));
    for (double j = 0; j < static_cast<double>(pts.size()); j += stride)
      sm.thinned.push_back(pts[static_cast<size_t>(j)]);
    for (int k = first; k <= last; ++k) {
      const Pose2 p = to_local.compose(job.local[static_cast<size_t>(k)]);
      sm.centres.emplace_back(p.x, p.y);
      sm.poses.push_back(p);
      sm.free.push_back(
          std::make_shared<const FreeSpaceCheck>(scans[job.keys[static_cast<size_t>(k)]].points, o.free_space));
    }
    submaps.push_back(std::move(sm));
  };
  // Large submap corrections waiting for a consistent second one.
  struct Unconfirmed {
    int node = 0;
    Pose2 implied;  // the node's map pose the closure implies
    PoseEdge edge;
    bool added = false;
  };
  std::vector<Unconfirmed> unconfirmed;  // owned by the jobs
  size_t loop_edges_pending = 0;         // owned by the jobs
  // Loop closures of the job's node: the finished submaps with a node within loop_radius_m
  // of its estimate, and whose last node is at least loop_min_separation nodes back, nearest first
  // (at most loop_candidates); the branch-and-bound maximum of the window around the estimate must
  // score at least loop_min_score, have no second distinct peak within loop_ambiguity_drop (on
  // dense data, when it corrects by more than loop_check_correction_m), see through at most
  // submap_max_free_space of the submap and correct by at most submap_max_correction_m (or up to
  // submap_confirmed_correction_m when another node's closure confirms it).
  auto close_submap_loops = [&](ClosureJob& job) {
    const int node = job.node;
    const std::vector<Pose2>& nodes = job.graph.nodes;
    const Pose2 pose = nodes[static_cast<size_t>(node)];
    const auto& pts = scans[job.scan].points;
    std::vector<std::pair<double, size_t>> candidates;
    for (size_t s = 0; s < submaps.size(); ++s) {
      if (submaps[s].last + o.loop_min_separation > node) continue;
      const Pose2 local = nodes[static_cast<size_t>(submaps[s].first)].inverse().compose(pose);
      double d = std::numeric_limits<double>::infinity();
      for (const auto& c : submaps[s].centres) d = std::min(d, std::hypot(c.x() - local.x, c.y() - local.y));
      if (d <= o.loop_radius_m) candidates.push_back({d, s});
    }
    std::sort(candidates.begin(), candidates.end());
    if (static_cast<int>(candidates.size()) > o.submap_candidates)
      candidates.resize(static_cast<size_t>(o.submap_candidates));
    std::unique_ptr<FreeSpaceCheck> check;
    for (const auto& [dist, s] : candidates) {
      const Submap& sm = submaps[s];
      const Pose2 frame = nodes[static_cast<size_t>(sm.first)];
      const Pose2 guess = frame.inverse().compose(pose);
      std::vector<CorrelativeMatch> peaks =
          sm.field->search_peaks(pts, sm.frame.compose(guess), o.submap_window, nullptr, 2, o.peak_separation_m,
                                 o.peak_separation_rad, o.loop_ambiguity_drop);
      if (peaks.empty() || peaks.front().score < o.submap_min_score) continue;
      CorrelativeMatch& best = peaks.front();
      best.pose = sm.frame.inverse().compose(best.pose);  // in the submap's frame
      const double correction = std::hypot(best.pose.x - guess.x, best.pose.y - guess.y);
      if (correction > o.submap_confirmed_correction_m) continue;
      if (peaks.size() > 1) continue;
      if (!check) check = std::make_unique<FreeSpaceCheck>(pts, o.free_space);
      const double seen_through = check->score(sm.thinned, best.pose).fraction;
      if (seen_through > o.submap_max_free_space) continue;
      // And the reverse: the scan's points inside the free space the submap's key scans saw.
      std::vector<Vec2> placed;
      for (size_t j = 0; j < pts.size(); j += 2) placed.push_back(best.pose.apply(pts[j]));
      FreeSpaceScore reverse;
      for (size_t k = 0; k < sm.free.size(); ++k) {
        const FreeSpaceScore f = sm.free[k]->score(placed, sm.poses[k]);
        reverse.checked += f.checked;
        reverse.violations += f.violations;
      }
      const double reverse_fraction =
          reverse.checked ? static_cast<double>(reverse.violations) / static_cast<double>(reverse.checked) : 0.0;
      if (reverse_fraction > o.submap_max_free_space) continue;
      Pose2 found = best.pose;
      const size_t finest = sm.ndt->levels().empty() ? 0 : sm.ndt->levels().size() - 1;
      const NdtMatch m = sm.ndt->match(pts, best.pose, finest);
      if (m.overlap >= kMinTrackingOverlap &&
          std::hypot(m.pose.x - best.pose.x, m.pose.y - best.pose.y) <= o.ndt_max_shift_m &&
          std::abs(wrap_angle(m.pose.theta - best.pose.theta)) <= o.ndt_max_shift_rad)
        found = m.pose;
      const PoseEdge edge{sm.first, node, found, info, true};
      if (correction <= o.submap_max_correction_m) {
        job.edges.push_back(edge);
        continue;
      }
      // A large correction needs a second one from another recent node that agrees with it (its
      // implied map pose moved by the tracked motion in between): a corridor alias rarely repeats
      // the same shift from two places.
      const Pose2 implied = frame.compose(found);
      bool confirmed = false;
      for (auto& u : unconfirmed) {
        if (u.node == node || node - u.node > o.submap_confirm_nodes) continue;
        const Pose2 predicted =
            u.implied.compose(between(job.local[static_cast<size_t>(u.node)], job.local[static_cast<size_t>(node)]));
        if (std::hypot(predicted.x - implied.x, predicted.y - implied.y) > o.submap_confirm_m ||
            std::abs(wrap_angle(predicted.theta - implied.theta)) > o.submap_confirm_rad)
          continue;
        confirmed = true;
        if (!u.added) {
          job.edges.push_back(u.edge);
          u.added = true;
        }
      }
      std::erase_if(unconfirmed, [&](const Unconfirmed& u) { return node - u.node > o.submap_confirm_nodes; });
      unconfirmed.push_back({node, implied, edge, confirmed});
      if (confirmed) job.edges.push_back(edge);
    }
  };
  // Loop closure against earlier nodes close by (by the current estimate), nearest first.
  auto close_node_loops = [&](ClosureJob& job) {
    const int node = job.node;
    const std::vector<Pose2>& nodes = job.graph.nodes;
    const Pose2 estimate = nodes[static_cast<size_t>(node)];
    const auto& pts = scans[job.scan].points;
    std::vector<std::pair<double, int>> candidates;
    for (int k = 0; k + o.loop_min_separation <= node; ++k) {
      const auto& p = nodes[static_cast<size_t>(k)];
      double d = std::hypot(p.x - estimate.x, p.y - estimate.y);
      if (d <= o.loop_radius_m) candidates.push_back({d, k});
    }
    std::sort(candidates.begin(), candidates.end());
    if (static_cast<int>(candidates.size()) > o.loop_candidates)
      candidates.resize(static_cast<size_t>(o.loop_candidates));
    for (const auto& [dist, k] : candidates) {
      const auto ref_pts = map_points(job.keys, k - kLoopNeighbourhood, k + kLoopNeighbourhood, nodes);
      NdtPyramid ref(ref_pts, ndt);
      NdtMatch fine = ref.search(pts, estimate, kLoopWindow);
      double correction = std::hypot(fine.pose.x - estimate.x, fine.pose.y - estimate.y);
      if (!(fine.score_per_point >= o.loop_min_score && fine.overlap >= o.loop_min_overlap &&
            correction <= o.loop_max_correction_m))
        continue;
      // A large correction of dense tracking must be unambiguous: NDT's best score along a
      // corridor is often a pose slid a metre or two along it, and with the Huber kernel such a
      // closure still bends the whole chain (each edge stretched by up to a sigma) until the
      // outlier test no longer sees it. The correlative maximum of the same map and window must
      // have no close second peak and agree with the NDT pose.
      bool agree = true;
      if (job.dense && o.loop_agree_m > 0 && correction > o.loop_check_correction_m) {
        std::vector<std::pair<Vec2, Vec2>> segs;
        const int end = std::min(k + kLoopNeighbourhood + 1, static_cast<int>(nodes.size()));
        for (int r = std::max(0, k - kLoopNeighbourhood); r < end; ++r) {
          const Pose2& at = nodes[static_cast<size_t>(r)];
          for (const auto& [a, b] : key_segments(scans[job.keys[static_cast<size_t>(r)]].points))
            segs.emplace_back(at.apply(a), at.apply(b));
        }
        const CorrelativeGrid field(ref_pts, o.correlative, segs);
        const std::vector<CorrelativeMatch> peaks =
            field.search_peaks(pts, estimate, CorrelativeWindow{kLoopWindow.half_width_m, kLoopWindow.half_angle_rad},
                               nullptr, 2, o.peak_separation_m, o.peak_separation_rad, o.loop_ambiguity_drop);
        const CorrelativeMatch cm = peaks.empty() ? CorrelativeMatch{} : peaks.front();
        agree = peaks.size() == 1 && std::hypot(cm.pose.x - fine.pose.x, cm.pose.y - fine.pose.y) <= o.loop_agree_m &&
                std::abs(wrap_angle(cm.pose.theta - fine.pose.theta)) <= o.loop_agree_rad;
      }
      if (agree) job.edges.push_back({k, node, between(nodes[static_cast<size_t>(k)], fine.pose), info, true});
    }
  };
  // One job: the optimisation the previous closures asked for (on the copy: the new node's
  // estimate moves with it, before its closures are searched), the submap just finished, then
  // the new node's closures.
  auto run_job = [&](ClosureJob& job) {
    const double c0 = thread_cpu_s();
    if (job.optimize) {
      job.iterations = job.graph.optimize(kGraphIterations);
      job.optimized = true;
      // Closures the rest of the graph contradicts are dropped at once, not only at the end: a
      // false one otherwise bends the estimates later closures are looked up at.
      if (o.remove_outliers_every_optimisation && job.graph.remove_outliers(kLoopOutlierSigma) > 0) {
        job.removed = true;
        job.iterations += job.graph.optimize(kGraphIterations);
      }
    }
    const double c1 = thread_cpu_s();
    job.optimize_cpu_s = c1 - c0;
    for (const auto& [first, last] : job.finish) finish_submap(job, first, last);
    const bool submap_loops = !job.dense || o.submap_dense;
    if (!(submap_loops && o.node_loops_only_without_submaps)) close_node_loops(job);
    if (submap_loops) close_submap_loops(job);
    loop_edges_pending += job.edges.size();
    if (loop_edges_pending >= static_cast<size_t>(std::max(1, o.optimize_every))) {
      job.request_optimize = true;
      loop_edges_pending = 0;
    }
    job.cpu_s = thread_cpu_s() - c1;
  };
  std::unique_ptr<ClosureJob> job;
  std::thread worker;
  bool optimize_requested = false;
  int submap_first = 0;                           // first node of the submap being filled
  std::vector<std::pair<int, int>> full_submaps;  // filled since the last launch, to be finished
  const bool closures = o.loop_candidates > 0 || o.submap_candidates > 0;
  // The last job's results: its optimised nodes (those added since move rigidly with the last of
  // them; the tracker's frame is not touched) and its closure edges.
  auto take_up = [&] {
    if (worker.joinable()) {
      const auto w0 = std::chrono::steady_clock::now();
      worker.join();
      result.timing.closure_wait_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    }
    if (!job) return;
    if (job->optimized) {
      const size_t n0 = job->graph.nodes.size();
      const Pose2 correction = job->graph.nodes[n0 - 1].compose(graph.nodes[n0 - 1].inverse());
      for (size_t k = 0; k < graph.nodes.size(); ++k)
        graph.nodes[k] = k < n0 ? job->graph.nodes[k] : correction.compose(graph.nodes[k]);
    }
    if (job->removed) {
      // The launch's edges less the outliers, then those added since.
      const size_t dropped = job->launch_edges - job->graph.edges.size();
      std::vector<PoseEdge> kept = std::move(job->graph.edges);
      kept.insert(kept.end(), graph.edges.begin() + static_cast<std::ptrdiff_t>(job->launch_edges), graph.edges.end());
      graph.edges = std::move(kept);
      result.loop_closures -= dropped;
    }
    graph.edges.insert(graph.edges.end(), job->edges.begin(), job->edges.end());
    result.loop_closures += job->edges.size();
    result.graph_iterations += static_cast<size_t>(job->iterations);
    result.timing.closures_s += job->cpu_s;
    result.timing.optimization_s += job->optimize_cpu_s;
    optimize_requested = job->request_optimize;
    job.reset();
  };
  auto launch = [&](int node, size_t scan, bool dense) {
    job = std::make_unique<ClosureJob>();
    job->node = node;
    job->scan = scan;
    job->dense = dense;
    job->optimize = optimize_requested;
    optimize_requested = false;
    job->graph.nodes = graph.nodes;
    if (job->optimize) job->graph.edges = graph.edges;
    job->launch_edges = graph.edges.size();
    job->local = local_nodes;
    for (const auto& p : node_patch) job->patches.push_back(p.get());
    job->keys = key_scan;
    job->finish = std::move(full_submaps);
    full_submaps.clear();
    if (o.background_closures) {
      worker = std::thread([&run_job, j = job.get()] { run_job(*j); });
    } else {
      run_job(*job);
    }
  };
  for (size_t i = 1; i < total; ++i) {
    const int last_node = static_cast<int>(graph.nodes.size()) - 1;
    double t0 = thread_cpu_s();
    if (tracker_stale) {
      auto pts = local_map(last_node - o.local_map_keyframes + 1, last_node, local_nodes);
      tracker = std::make_unique<NdtPyramid>(pts, ndt);
      std::vector<const CorrelativePatch*> parts;
      for (int k = std::max(0, last_node - o.local_map_keyframes + 1); k <= last_node; ++k)
        parts.push_back(node_patch[static_cast<size_t>(k)].get());
      if (correlative) {
        correlative->assign(parts, o.correlative);
      } else {
        correlative = std::make_unique<CorrelativeGrid>(parts, o.correlative);
      }
      // The local map thinned evenly for the free-space check.
      free_map.clear();
      const size_t keep = std::max<size_t>(1, o.free_space_points);
      const double stride = std::max(1.0, static_cast<double>(pts.size()) / static_cast<double>(keep));
      for (double j = 0; j < static_cast<double>(pts.size()); j += stride)
        free_map.push_back(pts[static_cast<size_t>(j)]);
      free_nodes.clear();
      for (int k = std::max(0, last_node - o.local_map_keyframes + 1); k <= last_node; ++k) free_nodes.push_back(k);
      tracker_stale = false;
    }
    double t1 = thread_cpu_s();
    result.timing.local_map_s += t1 - t0;
    Pose2 previous = local_of(i - 1);
    Pose2 guess = previous.compose(velocity);
    Pose2 pose = guess;
    if (!scans[i].points.empty()) {
      const auto& pts = scans[i].points;
      // The correlative maximum around the constant-velocity prediction (small window first
      // while the motion is slow), then NDT on the finest grid for sub-cell accuracy.
      const bool slow =
          std::hypot(velocity.x, velocity.y) < o.slow_motion_m && std::abs(velocity.theta) < o.slow_motion_rad;
      CorrelativeMatch c;
      bool found = false;
      if (slow) {
        c = correlative->search(pts, guess, o.slow_window, &previous);
        found = c.score >= o.slow_min_score;
      }
      if (!found) {
        // The wide window's distinct peaks, each judged by its objective less the (weighted)
        // fractions of the local map inside the scan's seen free space and of the scan inside the
        // key scans' seen free space: heading and corridor aliases fit the walls the scan sees but
        // see through the map's other walls, or put the scan's walls where the map saw nothing.
        const std::vector<CorrelativeMatch> peaks =
            o.track_peaks > 1 && o.free_space_weight > 0
                ? correlative->search_peaks(pts, guess, o.track_window, &previous, o.track_peaks, o.peak_separation_m,
                                            o.peak_separation_rad, o.peak_max_drop)
                : std::vector<CorrelativeMatch>{correlative->search(pts, guess, o.track_window, &previous)};
        double best = -std::numeric_limits<double>::infinity();
        if (peaks.size() > 1 || slow) {
          const FreeSpaceCheck check(pts, o.free_space);
          auto judged = [&](const CorrelativeMatch& m) {
            return m.objective - o.free_space_weight * (check.score(free_map, m.pose).fraction +
                                                        reverse_free_space(pts, m.pose).fraction);
          };
          if (slow) best = judged(c);
          for (const auto& m : peaks) {
            const double v = judged(m);
            if (v > best) {
              best = v;
              c = m;
            }
          }
        } else if (!peaks.empty()) {
          c = peaks.front();
        }
      }
      pose = c.pose;
      const size_t finest = tracker->levels().empty() ? 0 : tracker->levels().size() - 1;
      NdtMatch m = tracker->match(pts, c.pose, finest);
      if (m.overlap >= kMinTrackingOverlap &&
          std::hypot(m.pose.x - c.pose.x, m.pose.y - c.pose.y) <= o.ndt_max_shift_m &&
          std::abs(wrap_angle(m.pose.theta - c.pose.theta)) <= o.ndt_max_shift_rad) {
        pose = m.pose;
      }
    }
    t0 = thread_cpu_s();
    result.timing.matching_s += t0 - t1;
    velocity = between(previous, pose);
    anchor[i] = last_node;
    relative[i] = between(local_nodes[static_cast<size_t>(last_node)], pose);

    const Pose2& rel = relative[i];
    bool key = std::hypot(rel.x, rel.y) >= o.keyframe_distance_m || std::abs(rel.theta) >= o.keyframe_angle_rad;
    if (key && !scans[i].points.empty()) {
      const int node = static_cast<int>(graph.nodes.size());
      local_nodes.push_back(pose);
      // The map-frame estimate: the last node's optimised pose moved by the tracked motion.
      graph.nodes.push_back(graph.nodes[static_cast<size_t>(last_node)].compose(rel));
      key_scan.push_back(i);
      node_free.emplace_back(scans[i].points, o.free_space);
      add_patch(node);
      graph.edges.push_back({last_node, node, rel, info, false});
      anchor[i] = node;
      relative[i] = Pose2{};
      tracker_stale = true;

      t1 = thread_cpu_s();
      result.timing.local_map_s += t1 - t0;
      // Dense data (several scans per key step) tracks with little drift (see loop_check_min_scans).
      const bool dense = i - key_scan[static_cast<size_t>(last_node)] >= o.loop_check_min_scans;
      // Submaps: every submap_keyframes consecutive nodes; finished ones become search grids.
      if (node + 1 - submap_first >= std::max(1, o.submap_keyframes)) {
        if (o.submap_candidates > 0) full_submaps.emplace_back(submap_first, node);
        submap_first = node + 1;
      }
      if (closures && node % std::max(1, o.closure_every) == 0) {
        take_up();
        launch(node, i, dense);
      }
    }
    if (progress && i % 50 == 0) progress(0.7 * static_cast<double>(i) / total, "mapping");
  }
  take_up();
  double t_end = thread_cpu_s();
  result.graph_iterations += static_cast<size_t>(graph.optimize(kGraphIterations));
  // Closures the rest of the graph contradicts were false matches: drop them, optimise again.
  if (size_t removed = graph.remove_outliers(kLoopOutlierSigma); removed > 0) {
    result.loop_closures -= removed;
    result.graph_iterations += static_cast<size_t>(graph.optimize(kGraphIterations));
  }
  result.keyframes = graph.nodes.size();
  result.timing.optimization_s += thread_cpu_s() - t_end;
  t_end = thread_cpu_s();
  // Dense data (several scans per key scan, see loop_check_min_scans) tracks with millimetres of
  // drift, less than the pairwise registrations' own error: the alignment is for the thinned logs.
  const bool dense_run = total >= o.loop_check_min_scans * graph.nodes.size();
  const bool aligned = o.scan_alignment.rounds > 0 && graph.nodes.size() > 1 && (o.scan_alignment_dense || !dense_run);
  if (aligned) {
    std::vector<const std::vector<Vec2>*> key_points;
    for (size_t k : key_scan) key_points.push_back(&scans[k].points);
    std::vector<PoseEdge> chain;
    for (const auto& e : graph.edges)
      if (!e.robust) chain.push_back(e);
    graph.nodes = align_scans(key_points, graph.nodes, chain, o.scan_alignment);
  }
  result.timing.alignment_s = thread_cpu_s() - t_end;
  t_end = thread_cpu_s();

  std::vector<Pose2> mapped(total);
  for (size_t i = 0; i < total; ++i) mapped[i] = world_of(i);
  std::vector<Pose2> final_poses = mapped;
  if (o.refine_against_map && graph.nodes.size() > 1) {
    NdtOptions map_options = ndt;
    map_options.cell_sizes_m = {2 * o.map_cell_size_m, o.map_cell_size_m};
    NdtPyramid map(local_map(0, static_cast<int>(graph.nodes.size()) - 1, graph.nodes), map_options);
    for (size_t i = 0; i < total; ++i) {
      // Prior: the previous scan's localised pose moved by the mapped relative motion.
      Pose2 prior = i == 0 ? mapped[0] : final_poses[i - 1].compose(between(mapped[i - 1], mapped[i]));
      // Without refine_aligned_key_scans a globally aligned key scan keeps its pose (it is part of
      // the map); the shift limit keeps a match from sliding along a corridor of the whole map.
      if (aligned && !o.refine_aligned_key_scans && key_scan[static_cast<size_t>(anchor[i])] == i) {
        final_poses[i] = mapped[i];
      } else if (!scans[i].points.empty()) {
        NdtMatch m = map.match(scans[i].points, prior);
        const bool near =
            o.final_max_shift_m <= 0 || (std::hypot(m.pose.x - prior.x, m.pose.y - prior.y) <= o.final_max_shift_m &&
                                         std::abs(wrap_angle(m.pose.theta - prior.theta)) <= o.final_max_shift_rad);
        final_poses[i] = m.overlap >= kMinTrackingOverlap && near ? m.pose : prior;
      } else {
        final_poses[i] = prior;
      }
      if (progress && i % 50 == 0) progress(0.7 + 0.3 * static_cast<double>(i) / total, "localizing");
    }
  }
  result.timing.final_pass_s = thread_cpu_s() - t_end;
  result.poses.reserve(total);
  for (size_t i = 0; i < total; ++i) result.poses.push_back({scans[i].stamp_s, final_poses[i]});
  if (progress) progress(1.0, "localized");
  return result;
}

Result<std::vector<TimedPose2>> localize_dataset(const AcquisitionDataset& ds, const LocalizationOptions& o,
                                                 const ProgressFn& progress) {
  const LaserSensor* l1 = ds.localization_laser();
  if (!l1) return Error(ds.dir.string() + ": no laser with role \"localization\" (L1)");
  if (l1->scans.empty()) return Error(ds.dir.string() + ": " + l1->name + " has no scans");
  std::vector<PlanarScan> scans;
  scans.reserve(l1->scans.size());
  // Also below the laser's own max range: at or beyond it a reading means "no return".
  const double max_range = std::min(o.max_range_m, std::nextafter(l1->max_range_m, 0.0));
  for (const auto& s : l1->scans) {
    scans.push_back(
        make_planar_scan(s.stamp_s, s.range_m, l1->start_angle_rad, l1->angle_step_rad, o.min_range_m, max_range));
  }
  auto loc = localize_scans(scans, o, progress);
  if (!loc) return loc.error();
  // L1 is mounted flat; its pose on the cart in the floor plane converts scanner to cart poses, and
  // the first cart pose defines the map frame.
  const auto& m = l1->mount;
  Pose2 mount2{m.translation().x(), m.translation().y(), std::atan2(m.linear()(1, 0), m.linear()(0, 0))};
  Pose2 to_cart = mount2.inverse();
  Pose2 first = loc->poses.front().pose.compose(to_cart);
  Pose2 origin = first.inverse();
  std::vector<TimedPose2> out;
  out.reserve(loc->poses.size());
  for (const auto& p : loc->poses) out.push_back({p.stamp_s, origin.compose(p.pose.compose(to_cart))});
  return out;
}

PlanarScan make_planar_scan(double stamp_s, const std::vector<float>& range_m, double start_angle_rad,
                            double angle_step_rad, double min_range_m, double max_range_m) {
  PlanarScan p;
  p.stamp_s = stamp_s;
  p.points.reserve(range_m.size());
  for (size_t b = 0; b < range_m.size(); ++b) {
    const double r = range_m[b];
    if (!(r >= min_range_m && r <= max_range_m) || !(r > 0)) continue;  // also drops NaN
    const double a = start_angle_rad + static_cast<double>(b) * angle_step_rad;
    p.points.emplace_back(r * std::cos(a), r * std::sin(a));
  }
  return p;
}

std::vector<PlanarScan> planar_scans(const std::vector<CarmenScan>& log, const LocalizationOptions& o) {
  std::vector<PlanarScan> out;
  out.reserve(log.size());
  for (const auto& s : log) {
    out.push_back(
        make_planar_scan(s.stamp_s, s.range_m, s.start_angle_rad, s.angle_step_rad, o.min_range_m, o.max_range_m));
  }
  return out;
}

Pose2 align_trajectory(const std::vector<Pose2>& est, const std::vector<Pose2>& ref) {
  const size_t n = std::min(est.size(), ref.size());
  if (n < 2) return {};
  Eigen::Vector2d ce = Eigen::Vector2d::Zero(), cr = Eigen::Vector2d::Zero();
  for (size_t i = 0; i < n; ++i) {
    ce += Eigen::Vector2d(est[i].x, est[i].y);
    cr += Eigen::Vector2d(ref[i].x, ref[i].y);
  }
  ce /= static_cast<double>(n);
  cr /= static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (size_t i = 0; i < n; ++i) {
    Eigen::Vector2d a = Eigen::Vector2d(est[i].x, est[i].y) - ce, b = Eigen::Vector2d(ref[i].x, ref[i].y) - cr;
    sxx += a.dot(b);
    sxy += a.x() * b.y() - a.y() * b.x();
  }
  const double angle = std::atan2(sxy, sxx);
  // x -> R (x - ce) + cr = R x + (cr - R ce).
  Eigen::Matrix2d r;
  r << std::cos(angle), -std::sin(angle), std::sin(angle), std::cos(angle);
  const Eigen::Vector2d t = cr - r * ce;
  return {t.x(), t.y(), angle};
}

TrajectoryErrors compare_trajectories(const std::vector<Pose2>& est, const std::vector<Pose2>& ref,
                                      const std::vector<double>& stamps, const EvaluationOptions& eo) {
  TrajectoryErrors out;
  size_t n = std::min(est.size(), ref.size());
  out.count = n;
  if (n < 2) return out;
  const Pose2 align = align_trajectory(est, ref);
  double sq = 0;
  for (size_t i = 0; i < n; ++i) {
    const Vec2 a = align.apply(Vec2(est[i].x, est[i].y));
    sq += (a - Vec2(ref[i].x, ref[i].y)).squaredNorm();
  }
  out.ate_rms_m = std::sqrt(sq / static_cast<double>(n));

  std::vector<double> travelled(n, 0.0);
  for (size_t i = 1; i < n; ++i)
    travelled[i] = travelled[i - 1] + std::hypot(ref[i].x - ref[i - 1].x, ref[i].y - ref[i - 1].y);
  auto rpe = [&](double segment, double& trans_rms, double& rot_rms) {
    double st = 0, sr = 0;
    size_t count = 0, j = 0;
    for (size_t i = 0; i < n; ++i) {
      j = std::max(j, i);
      while (j < n && travelled[j] - travelled[i] < segment) ++j;
      if (j >= n) break;
      Pose2 e = between(between(ref[i], ref[j]), between(est[i], est[j]));
      st += e.x * e.x + e.y * e.y;
      sr += e.theta * e.theta;
      ++count;
    }
    trans_rms = count ? std::sqrt(st / count) : 0;
    rot_rms = count ? std::sqrt(sr / count) : 0;
  };
  rpe(1.0, out.rpe_1m_rms_m, out.rpe_1m_rms_rad);
  rpe(5.0, out.rpe_5m_rms_m, out.rpe_5m_rms_rad);

  // Kuemmerle-style pairs: i and the first j whose key (travel or time) is at least `spacing` on;
  // a pair more than `max_gap` apart in the key is skipped.
  auto relative = [&](const std::vector<double>& key, double spacing, double max_gap) {
    TrajectoryErrors::Relative r;
    double st = 0, st2 = 0, sr = 0, sr2 = 0;
    size_t j = 0;
    for (size_t i = 0; i < n; ++i) {
      j = std::max(j, i + 1);
      while (j < n && key[j] - key[i] < spacing) ++j;
      if (j >= n) break;
      if (key[j] - key[i] > max_gap) continue;
      const Pose2 e = between(between(ref[i], ref[j]), between(est[i], est[j]));
      const double t = std::hypot(e.x, e.y), a = std::abs(wrap_angle(e.theta));
      st += t;
      st2 += t * t;
      sr += a;
      sr2 += a * a;
      ++r.pairs;
    }
    if (r.pairs == 0) return r;
    const double m = static_cast<double>(r.pairs);
    r.trans_mean_m = st / m;
    r.rot_mean_rad = sr / m;
    r.trans_std_m = std::sqrt(std::max(0.0, st2 / m - r.trans_mean_m * r.trans_mean_m));
    r.rot_std_rad = std::sqrt(std::max(0.0, sr2 / m - r.rot_mean_rad * r.rot_mean_rad));
    return r;
  };
  out.by_distance = relative(travelled, eo.distance_m, std::numeric_limits<double>::infinity());
  if (stamps.size() >= n) {
    size_t increasing = 0;
    for (size_t i = 1; i < n; ++i) increasing += stamps[i] > stamps[i - 1];
    if (2 * increasing >= n - 1) {
      // A stamp that goes back starts a new run, pushed far ahead so that no pair spans it.
      constexpr double kRunGap = 1e9;
      std::vector<double> key(n);
      double offset = 0;
      key[0] = stamps[0];
      for (size_t i = 1; i < n; ++i) {
        if (stamps[i] < stamps[i - 1]) offset += stamps[i - 1] - stamps[i] + kRunGap;
        key[i] = stamps[i] + offset;
      }
      out.by_time = relative(key, eo.time_s, 0.5 * kRunGap);
    }
  }
  return out;
}

}  // namespace fog::reconstruction
