// 2D localization without odometry (source paper, section 5): correlative scan matching (Olson) with a
// motion prior refined by the Normal
// Distributions Transform (Biber and Strasser), a pose graph of pairwise registrations optimised
// over all poses at once with loop closures, the key scans globally aligned (Lu and Milios), then
// every scan localised against the finished map.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/reconstruction/acquisition.hpp"
#include "fog/reconstruction/carmen.hpp"
#include "fog/reconstruction/flows.hpp"
#include "fog/reconstruction/pose_graph.hpp"

namespace fog::reconstruction {

// A scan reduced to its valid returns, in the scanner's own frame.
struct PlanarScan {
  double stamp_s = 0;
  std::vector<Vec2> points;  // metres
};

struct NdtOptions {
  std::vector<double> cell_sizes_m{2.0, 1.0, 0.5};  // coarse to fine: the coarse grids widen the basin
  int max_iterations = 25;                          // Newton steps per cell size
  double converged_step_m = 1e-4;                   // stop when the step is below this (and the angle step below
  double converged_step_rad = 1e-4;                 // this)
  int min_points_per_cell = 3;                      // cells with fewer points carry no distribution
  double min_eigen_ratio = 0.01;                    // covariance eigenvalues raised to this fraction of the largest
  double min_sigma_m = 0.02;                        // and to at least this squared: keeps thin walls well posed
  // and to at least (this x the cell size) squared: a wall is a few centimetres thin otherwise, on
  // the coarse grids too, and attracts only points already within a few centimetres of it.
  double min_sigma_cell_ratio = 0.0;
};

struct NdtMatch {
  Pose2 pose;                  // of the scan in the reference frame
  double score = 0;            // sum of Gaussians at the finest level
  double score_per_point = 0;  // score / (4 x points): 1 = every point at a cell mean
  double overlap = 0;          // fraction of points inside a populated cell at the finest level
  int iterations = 0;          // Newton steps, all levels
  bool converged = false;      // the finest level converged within max_iterations
};

// The reference side: four overlapping grids (shifted by half a cell in x, y and both) of normal
// distributions. Immutable after construction; match() is thread-safe.
class NdtGrid {
 public:
  NdtGrid(const std::vector<Vec2>& reference, double cell_size_m, const NdtOptions& options = {});
  ~NdtGrid();
  NdtGrid(NdtGrid&&) noexcept;
  NdtGrid& operator=(NdtGrid&&) noexcept;

  double cell_size_m() const;
  // Score (sum of Gaussians) of the scan placed at `pose`, with analytic gradient and Hessian of
  // the score with respect to (x, y, theta) when the pointers are given.
  double score(const std::vector<Vec2>& scan, const Pose2& pose, Eigen::Vector3d* gradient = nullptr,
               Eigen::Matrix3d* hessian = nullptr, size_t* inside = nullptr) const;
  // Newton's method from `initial` (Hessian made positive definite when it is not).
  NdtMatch match(const std::vector<Vec2>& scan, const Pose2& initial, const NdtOptions& options = {}) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A window of poses searched exhaustively around a guess (score only, on the coarsest grid).
struct SearchWindow {
  double half_width_m = 1.2;  // +- in x and y
  double step_m = 0.3;
  double half_angle_rad = 3.14159265358979;  // +- in theta (pi: all headings)
  double step_rad = 0.0872664626;            // 5 deg
};

// The grids of one reference at every cell size of the options, built once, matched many times.
// Immutable after construction; thread-safe.
class NdtPyramid {
 public:
  NdtPyramid(const std::vector<Vec2>& reference, const NdtOptions& options = {});
  // Newton coarse to fine from `initial` (from level `first_level` on).
  NdtMatch match(const std::vector<Vec2>& scan, const Pose2& initial, size_t first_level = 0) const;
  // Exhaustive search over `window` around `center` on the coarsest grid with a thinned scan,
  // then match() from the best few candidates; the best of those by final score. Widens the basin
  // where scans lie far apart (logs thinned to one scan per metre, loop closures after drift).
  NdtMatch search(const std::vector<Vec2>& scan, const Pose2& center, const SearchWindow& window) const;
  const std::vector<NdtGrid>& levels() const { return levels_; }

 private:
  NdtOptions options_;
  std::vector<NdtGrid> levels_;
};

// Correlative scan matching (Olson, ICRA 2009): the reference becomes a likelihood field (each
// cell: the largest exp(-d^2 / 2 sigma^2) over the reference points, d their distance to the cell
// centre); a pose scores the mean field value at the transformed scan points (0..1). search()
// finds the best pose of a window exhaustively (every angle step, every cell of translation) by
// multi-resolution branch and bound over max-pooled grids (blocks of 2, 4, .. coarse_cells cells a
// side, opened depth first): the result is the window's global maximum, not a local one, so it
// cannot slide down a corridor toward less travel as Newton on NDT does.
struct CorrelativeOptions {
  double resolution_m = 0.05;             // likelihood-field cell = translation step
  double sigma_m = 0.1;                   // blur of the field
  double angle_step_rad = 0.00872664626;  // 0.5 deg
  int coarse_cells = 32;                  // coarsest branch-and-bound block (cells a side, rounded up to a power of 2)
  size_t max_points = 180;                // the scan is thinned evenly to at most this many points
  double max_range_m = 30.0;              // scan points farther from the scanner are not scored
  // Motion prior: score - prior_weight x (|dt|^2 / prior_sigma_m^2 + dtheta^2 / prior_sigma_rad^2) / 2
  // for the offset (dt, dtheta) from the window's centre (the predicted pose).
  double prior_weight = 0.0;
  double prior_sigma_m = 1.0;
  double prior_sigma_rad = 1.0;
  // and - prior_weight x lateral^2 / (2 lateral_sigma_m^2), lateral = the sideways displacement
  // from search()'s `from` pose (a wheeled robot does not move sideways; 0 = off), measured across
  // the chord of the arc from `from` to the pose (heading: the mean of both), as a turning wheeled
  // robot moves; lateral_along_chord false: across `from`'s own heading (on the thinned logs that
  // penalised true steps taken while turning: aces scan 46 lost 0.6 m along a corridor).
  double lateral_sigma_m = 0.0;
  bool lateral_along_chord = true;
};

struct CorrelativeWindow {
  double half_width_m = 2.0;                   // +- in x and y around the centre
  double half_angle_rad = 1.5707963267948966;  // +- in theta (90 deg)
};

struct CorrelativeMatch {
  Pose2 pose;
  double score = 0;      // mean field value at the thinned scan points (without the prior)
  double objective = 0;  // score minus the prior penalty: what the search maximised
  size_t evaluated = 0;  // poses scored (coarse bounds and fine poses)
};

// One reference scan's share of a likelihood field (CorrelativeGrid's points and segments),
// drawn once on the fixed lattice of cells [k resolution_m, (k + 1) resolution_m), so that the
// patches of several scans line up: a sliding local map assembles its field from the patches of
// its key scans (the cell-wise maximum, as if drawn together) instead of drawing them again.
// Immutable after construction; thread-safe.
class CorrelativePatch {
 public:
  CorrelativePatch(const std::vector<Vec2>& reference, const CorrelativeOptions& options = {},
                   const std::vector<std::pair<Vec2, Vec2>>& segments = {});
  ~CorrelativePatch();
  CorrelativePatch(CorrelativePatch&&) noexcept;
  CorrelativePatch& operator=(CorrelativePatch&&) noexcept;
  size_t cells() const;  // non-zero cells kept

 private:
  friend class CorrelativeGrid;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Immutable after construction (except assign()); const methods are thread-safe.
class CorrelativeGrid {
 public:
  // `segments` (optional): wall pieces between neighbouring returns of the reference scans, drawn
  // into the field as lines. Points alone leave gaps along walls seen at a grazing angle, and a scan
  // then scores highest where its beams fall where the reference's beams fell: at the reference's
  // own pose (a bias toward no travel in corridors).
  CorrelativeGrid(const std::vector<Vec2>& reference, const CorrelativeOptions& options = {},
                  const std::vector<std::pair<Vec2, Vec2>>& segments = {});
  // The field of several patches (their cell-wise maximum; the same options as theirs), on their
  // lattice. Null entries are not allowed.
  CorrelativeGrid(const std::vector<const CorrelativePatch*>& patches, const CorrelativeOptions& options = {});
  // Rebuilds this grid from `patches` in place, reusing its memory (a tracker replaces its local
  // map's field per key scan; fresh allocations of the pooled levels cost page faults). Not
  // thread-safe against concurrent searches of this grid.
  void assign(const std::vector<const CorrelativePatch*>& patches, const CorrelativeOptions& options = {});
  ~CorrelativeGrid();
  CorrelativeGrid(CorrelativeGrid&&) noexcept;
  CorrelativeGrid& operator=(CorrelativeGrid&&) noexcept;
  // Mean field value of the (thinned) scan at `pose`.
  double score(const std::vector<Vec2>& scan, const Pose2& pose) const;
  // The window's best pose (to a resolution step and an angle step), branch and bound.
  // `from` (optional): the pose the motion starts at, for the lateral prior.
  CorrelativeMatch search(const std::vector<Vec2>& scan, const Pose2& center, const CorrelativeWindow& window,
                          const Pose2* from = nullptr) const;
  // The best `count` distinct peaks of the window, best objective first: search()'s branch and
  // bound with the count-th best peak (or the best minus `max_drop`) as the bound to beat. A pose
  // within `separation_m` and `separation_rad` of a better peak belongs to it. search() is
  // search_peaks() with count 1.
  std::vector<CorrelativeMatch> search_peaks(const std::vector<Vec2>& scan, const Pose2& center,
                                             const CorrelativeWindow& window, const Pose2* from, size_t count,
                                             double separation_m, double separation_rad, double max_drop) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Free-space consistency (the scan's beams as seen-empty space): the returns of a scan binned by
// bearing; the free range of a bearing is the nearest return of its bin and of the bins passing
// close to the point (laterally) or neighbouring it. A reference
// point that the scan, placed at a pose, sees through (closer than the free range of its bearing
// by more than margin_m + margin_ratio x that range) contradicts the pose: heading and corridor
// aliases match the walls they see but put the reference's other walls into the scan's free space.
struct FreeSpaceOptions {
  double bin_rad = 0.0174532925;      // 1 deg bearing bins
  int neighbour_bins = 1;             // free range = nearest return of the bin +- this many bins
  double lateral_tolerance_m = 0.15;  // and of the bins passing within this of the point (up to +-30 deg)
  double margin_m = 0.3;              // a point must lie this far in front of the return
  double margin_ratio = 0.05;         // plus this fraction of the return's range
  double max_range_m = 30.0;          // farther returns see nothing (too sparse, too noisy)
};

struct FreeSpaceScore {
  size_t checked = 0;     // points on a bearing with a return
  size_t violations = 0;  // of those, points inside the seen free space
  double fraction = 0;    // violations / checked (0 when none checked)
};

// Immutable after construction; thread-safe.
class FreeSpaceCheck {
 public:
  // `scan`: points in the scanner's frame (the scanner at the origin).
  explicit FreeSpaceCheck(const std::vector<Vec2>& scan, const FreeSpaceOptions& options = {});
  // `points` (reference frame) against the scan placed at `pose` in that frame.
  FreeSpaceScore score(const std::vector<Vec2>& points, const Pose2& pose) const;

 private:
  int bin_of(double bearing) const;
  FreeSpaceOptions o_;
  double inv_bin_ = 1;
  int bins_ = 1;
  std::vector<double> ranges_;  // nearest return per bin; infinity = none
};

// Coarse to fine over options.cell_sizes_m: the pose of `scan` in the frame of `reference`.
NdtMatch ndt_match(const std::vector<Vec2>& reference, const std::vector<Vec2>& scan, const Pose2& initial,
                   const NdtOptions& options = {});

// Global multi-scan alignment (after Lu and Milios 1997): every scan is registered point-to-line
// against its nearest others (by position at the current estimate), each registration becomes a
// robust pose-graph edge whose information is its ICP Hessian, and the graph over all scans is
// optimised; rounds re-associate from the new estimate. A map made of consistent scans, not one
// scan at a time against a fixed map.
struct ScanAlignmentOptions {
  int rounds = 3;                                 // register and optimise this many times (0 = off)
  std::vector<double> max_correspondence_m{0.1};  // per round (the last one repeats)
  double pair_radius_m = 5.0;                     // scans at most this far apart are paired
  int min_index_gap = 3;                          // and at least this many apart in the sequence
  size_t max_pairs_per_scan = 16;                 // nearest first
  size_t max_points = 120;                        // source points per registration (thinned evenly)
  double max_range_m = 30.0;                      // returns farther away are not used
  int normal_neighbours = 3;                      // a normal from the returns +- this many in scan order
  double normal_radius_m = 0.5;                   // and within this of the point
  double max_planarity = 0.05;                    // smallest / largest eigenvalue: wall-like points only
  double min_normal_cos = 0.95;                   // correspondences whose normals differ more are dropped
  double kernel_m = 0.03;                         // Cauchy scale of the point-to-line residuals
  int icp_iterations = 12;                        // Gauss-Newton steps per registration
  size_t min_inliers = 30;                        // a registration needs this many correspondences
  double min_inlier_fraction = 0.3;               // and this fraction of its source points
  double max_shift_m = 0.3;                       // and may move the relative pose at most this far
  double max_shift_rad = 0.1;
  double point_sigma_m = 0.05;          // edge information = ICP Hessian / sigma^2 x scale
  double information_scale = 0.1;       // neighbouring residuals are correlated
  double prior_information_m = 1.0;     // added to every edge's information (1 / m^2)
  double prior_information_rad = 10.0;  // (1 / rad^2)
  double huber_k = 3.0;                 // robust kernel of the graph, in sigmas
  double outlier_sigma = 10.0;          // registrations this far off after optimising are dropped
  int graph_iterations = 10;
};

struct ScanAlignmentStats {
  size_t pairs = 0;    // registrations tried, all rounds
  size_t edges = 0;    // accepted
  size_t removed = 0;  // dropped as outliers
  int rounds = 0;
  int iterations = 0;  // graph iterations
  double cpu_s = 0;
};

// Refines `poses` (of `scans`: points in each scanner's frame; poses in one map frame) by global
// alignment; `chain` (edges between scan indices, e.g. the tracking chain, with their own
// information) is kept in the graph of every round: registrations of scans close in the sequence
// are noisier than the tracking that joined them (min_index_gap). Returns the refined poses (the
// first one held fixed). Single-threaded; the inputs are not modified.
std::vector<Pose2> align_scans(const std::vector<const std::vector<Vec2>*>& scans, std::vector<Pose2> poses,
                               const std::vector<PoseEdge>& chain, const ScanAlignmentOptions& options = {},
                               ScanAlignmentStats* stats = nullptr);

// One point-to-line registration as align_scans makes them: `source`'s points (its scanner frame)
// against `target`'s, from `initial` (source in the target's frame), one ICP run per entry of
// options.max_correspondence_m in turn. ok: enough correspondences (min_inliers,
// min_inlier_fraction) and within max_shift_m / max_shift_rad of `initial`.
struct ScanRegistration {
  Pose2 relative;  // source in the target's frame
  size_t inliers = 0;
  bool ok = false;
};
ScanRegistration register_scans(const std::vector<Vec2>& source, const std::vector<Vec2>& target, const Pose2& initial,
                                const ScanAlignmentOptions& options = {});

// How far a trajectory's relative poses are from the scans' own registration: for pose pairs
// (i, j), scan j registered against scan i (register_scans) from the trajectory's relative pose
// p_i^-1 p_j, and the difference (p_i^-1 p_j)^-1 g_ij of the registration g_ij from it. A
// trajectory that agrees with its scans scores the registration's own noise; a reference that does
// not bounds how low any scan-consistent estimate's relative error against it can go.
struct PoseConsistency {
  struct Pairs {
    double trans_mean_m = 0, trans_std_m = 0;  // |translation| of the difference
    double rot_mean_rad = 0, rot_std_rad = 0;  // |rotation|
    Pose2 bias;                                // mean signed difference (in scan i's frame)
    size_t pairs = 0;                          // pairs tried
    size_t registered = 0;                     // of them registered (ok); the figures are over these
  };
  Pairs consecutive;  // j = i + 1
  Pairs by_distance;  // j the first pose at least `distance_m` of the trajectory's travel after i
  // Revisits (what loop closures join): each i with the nearest j >= i + revisit_min_gap within
  // revisit_radius_m at the trajectory's poses (the trajectory chooses its pairs: counts differ).
  Pairs revisits;
  // The registration's own repeatability on the consecutive pairs: scan j against i and i against j,
  // both from the trajectory's relative pose; |g_ij g_ji| (identity for a symmetric registration).
  Pairs round_trip;
};
PoseConsistency pose_consistency(const std::vector<const std::vector<Vec2>*>& scans, const std::vector<Pose2>& poses,
                                 double distance_m = 1.0, const ScanAlignmentOptions& options = {},
                                 int revisit_min_gap = 20, double revisit_radius_m = 1.5);

struct LocalizationOptions {
  NdtOptions ndt;
  double min_range_m = 0.1;          // returns closer than this are the cart itself
  double max_range_m = 40.0;         // farther returns are too sparse to match (and 81.91 = none)
  double keyframe_distance_m = 0.4;  // a scan becomes a graph node after this much travel
  double keyframe_angle_rad = 0.35;  // or this much turning (20 deg)
  int local_map_keyframes = 8;       // scan-to-map odometry against the last N nodes (tracker's frame)
  // Tracking: a correlative search (global maximum of the window, with a constant-velocity motion
  // prior) around the constant-velocity prediction, then NDT from there on the finest grid; the NDT
  // pose is kept only when it stays within ndt_max_shift of the correlative one (NDT slides along
  // corridors, the correlative maximum does not).
  // The prior of the correlative search (weight 0.05; sigma 1 m, 1.2 rad, lateral 0.3 m): enough
  // to settle near-ties (corridors, symmetric rooms), too weak to override a clear match. (1.5 rad
  // let a 90 deg heading alias win on csail; 0.8 rad lost a true turn on intel.)
  CorrelativeOptions correlative{0.05, 0.1, 0.00872664626, 32, 180, 30.0, 0.05, 1.0, 1.2, 0.3};
  CorrelativeWindow track_window{2.0, 2.0943951023931953};  // +-2 m, +-120 deg
  // When the predicted motion is below this (dense logs), a small window first, the wide one only
  // when its best score is under slow_min_score.
  double slow_motion_m = 0.1;
  double slow_motion_rad = 0.05;
  CorrelativeWindow slow_window{0.3, 0.2};
  double slow_min_score = 0.5;
  // Free-space consistency: the wide search keeps up to track_peaks distinct peaks (apart by more
  // than peak_separation_m or peak_separation_rad, within peak_max_drop of the best objective);
  // each is judged by its objective minus free_space_weight x (the fraction of the local map's
  // points, thinned to free_space_points, inside the scan's seen free space + the fraction of the
  // scan's points, every second one, inside the free space the local map's key scans saw;
  // FreeSpaceCheck with free_space), and the best judged one wins (also over the small window's
  // pose when both were searched). track_peaks 1 or weight 0: the plain maximum, as before.
  size_t track_peaks = 4;
  double peak_separation_m = 0.5;
  double peak_separation_rad = 0.1745329252;  // 10 deg
  double peak_max_drop = 0.15;
  double free_space_weight = 1.0;
  size_t free_space_points = 600;
  FreeSpaceOptions free_space;
  // Neighbouring returns of a key scan closer than link_gap_ratio x range (and link_max_m) are
  // joined into wall segments in the correlative field.
  double link_gap_ratio = 0.1;
  double link_max_m = 1.5;
  double ndt_max_shift_m = 0.1;
  double ndt_max_shift_rad = 0.03;
  double loop_radius_m = 5.0;          // loop candidates: earlier nodes within this distance
  int loop_min_separation = 25;        // and at least this many nodes back
  int loop_candidates = 2;             // closest candidates tried per new node
  double loop_min_score = 0.25;        // acceptance: score_per_point at the finest level
  double loop_min_overlap = 0.75;      // and overlap
  double loop_max_correction_m = 2.5;  // and a correction no larger than this
  // Dense data (the new key scan at least loop_check_min_scans scans after the previous one)
  // tracks with millimetres of drift, so a closure correcting it by more than
  // loop_check_correction_m is more likely an alias along a corridor (NDT's best score slid a metre
  // or two, which the chain then absorbs a few centimetres per edge) than true drift. Such a
  // closure is kept only when the correlative search of the same map and window (the tracker's
  // prior toward the current estimate, no lateral term) has no second distinct peak within
  // loop_ambiguity_drop of its best and that best lies within loop_agree_m / loop_agree_rad of
  // the NDT pose. Thinned logs (a key scan per scan) skip the
  // check: their drift is real. loop_agree_m 0 = off.
  double loop_agree_m = 0.3;
  double loop_agree_rad = 0.1;
  double loop_ambiguity_drop = 0.05;
  double loop_check_correction_m = 0.25;
  size_t loop_check_min_scans = 3;
  // Submap closures (Hess et al. 2016), in addition: every submap_keyframes consecutive nodes form
  // a submap; when finished, its key scans (at their tracked poses, in its first node's frame,
  // rigid from then on) become a correlative field and NDT grids. Each new node is searched
  // (branch and bound: the window's exact maximum, with the tracker's prior toward the estimate)
  // against the finished submaps with a node within loop_radius_m of its map-frame estimate and
  // the last node at least loop_min_separation nodes back, the nearest submap_candidates first. A
  // match is kept when it scores at least submap_min_score (mean field value), sees through at
  // most submap_max_free_space of the submap's points and puts at most that fraction of its own
  // points into the free space the submap's key scans saw (FreeSpaceCheck), has no second distinct
  // peak within loop_ambiguity_drop, and corrects the estimate by at most submap_max_correction_m,
  // or by more (up to submap_confirmed_correction_m) when confirmed (below). NDT on the finest grid
  // refines it (kept within ndt_max_shift). The closure is a robust (Huber) edge from the submap's
  // first node. submap_candidates 0 = off. Since the tracker works in its own frame (the graph
  // cannot break it), they are on: whole logs ATE intel 0.100 -> 0.074 m, aces 0.120 -> 0.084 m,
  // csail 0.445 -> 0.149 m (docs/reconstruction.md).
  int submap_keyframes = 10;
  CorrelativeWindow submap_window{2.0, 0.35};
  int submap_candidates = 3;
  double submap_min_score = 0.55;
  double submap_max_correction_m = 0.3;
  // A larger correction (up to submap_confirmed_correction_m) is kept only when another submap
  // closure of a node at most submap_confirm_nodes later (or earlier) implies the same map pose
  // for it, moved by the tracked motion in between, within submap_confirm_m / submap_confirm_rad;
  // both are then added.
  double submap_confirmed_correction_m = 2.5;
  int submap_confirm_nodes = 5;
  double submap_confirm_m = 0.3;
  double submap_confirm_rad = 0.05;
  double submap_max_free_space = 0.1;
  bool submap_dense = false;  // also on dense data (on the simulated run they cost ATE 4 -> 16 mm)
  // The node closures (loop_candidates) are searched only for nodes whose submap closures are not
  // (dense data unless submap_dense): where both are, the node closures cost four fifths of the
  // closure job (an NDT pyramid built and searched per candidate) and make the whole logs no more
  // accurate (ATE intel 0.080 -> 0.072 m, aces 0.084 -> 0.076 m, csail 0.154 m either way).
  bool node_loops_only_without_submaps = true;
  // The graph is re-optimised after this many loop edges. It moves the map-frame estimates only,
  // never the tracker's frame.
  int optimize_every = 5;
  // The loop-closure search of a new node (every closure_every-th; and the optimisation earlier
  // closures asked for, and the submaps finished since the last job) runs as one job on a worker
  // thread, so that the tracking thread only matches; its result is taken up (the worker joined)
  // when the next job is launched, a point fixed by the data: the poses are the same with false
  // (the job run inline, taken up at the same point), only the tracking thread's time differs.
  bool background_closures = true;
  // The job is launched at every closure_every-th node only (its node's closures searched, the
  // submaps filled since finished) and taken up at the next launch, closure_every nodes later: the
  // worker then has that many nodes of tracking time for one node's searches, and the tracking
  // thread on the thinned logs (a node per scan) rarely waits for it. 1 = every node (whole logs
  // ATE intel / aces / csail 0.070 / 0.087 / 0.163 m; 2: 0.070 / 0.081 / 0.133 m).
  int closure_every = 2;
  // After every optimisation, loop edges more than 10 sigma off are dropped and the graph
  // optimised again (as at the end of the run, where it is always done).
  bool remove_outliers_every_optimisation = true;
  double edge_sigma_m = 0.03;  // registration uncertainty for the graph edges
  double edge_sigma_rad = 0.01;
  // After the final optimisation, the key scans globally aligned (align_scans) before the final pass.
  ScanAlignmentOptions scan_alignment;
  bool scan_alignment_dense = false;  // also on dense data (on the simulated run it cost ATE 3.9 -> 7.0 mm)
  bool refine_against_map = true;     // final pass: every scan against the whole map
  // Also the key scans when scan_alignment ran (false: they keep their aligned poses; whole logs
  // intel ATE 0.070 -> 0.068 m, but relative 1 m aces 0.046 -> 0.048 m, csail 0.037 -> 0.039 m).
  bool refine_aligned_key_scans = true;
  double final_max_shift_m = 0.3;  // a final-pass match moving the scan farther is not kept (0 = any)
  double final_max_shift_rad = 0.1;
  double map_cell_size_m = 0.5;  // finest cell size of the final map
};

struct LocalizationResult {
  std::vector<TimedPose2> poses;  // one per input scan, scanner frame in the map frame
  size_t keyframes = 0;
  size_t loop_closures = 0;
  size_t graph_iterations = 0;
  // CPU seconds per stage, of the thread that ran it (the calling thread unless said otherwise):
  // local_map_s + matching_s is the local matching (issue #19's per-scan real-time budget).
  struct Timing {
    double local_map_s = 0;     // the local map's field, NDT grids and free-space set; key-scan patches
    double matching_s = 0;      // correlative search, free-space judging, NDT refinement
    double closures_s = 0;      // loop-closure searches (node and submap), finishing submaps
    double optimization_s = 0;  // pose-graph optimisations during the run (worker) and at the end
    double alignment_s = 0;     // global alignment of the key scans (align_scans)
    double final_pass_s = 0;    // every scan against the whole map
    // closures_s and the in-run optimisations count the worker's CPU time (background_closures);
    // this is the tracking thread's wall time spent waiting for the worker at the hand-over.
    double closure_wait_s = 0;
  } timing;
};

// Runs mapping and localization over `scans` (ordered by time). Fails only on empty input.
// Loop closures and the pose-graph optimisation run in one worker thread (background_closures;
// joined before returning); everything else, and the progress reports 0..1, on the calling thread.
Result<LocalizationResult> localize_scans(const std::vector<PlanarScan>& scans, const LocalizationOptions& options = {},
                                          const ProgressFn& progress = {});
// The L1 scans of a data set, localised, turned into cart poses through L1's mounting pose.
Result<std::vector<TimedPose2>> localize_dataset(const AcquisitionDataset& dataset,
                                                 const LocalizationOptions& options = {},
                                                 const ProgressFn& progress = {});

// The returns of one sweep with min_range_m <= r <= max_range_m as points in the scanner frame
// (beam i at start_angle_rad + i * angle_step_rad); 0, NaN and out-of-range readings are dropped.
PlanarScan make_planar_scan(double stamp_s, const std::vector<float>& range_m, double start_angle_rad,
                            double angle_step_rad, double min_range_m, double max_range_m);
// The FLASER scans of a CARMEN log as localization input (ranges filtered by the options; the
// logged poses and odometry are not used).
std::vector<PlanarScan> planar_scans(const std::vector<CarmenScan>& log, const LocalizationOptions& options = {});

// Accuracy against a reference trajectory with corresponding entries (same length).
struct TrajectoryErrors {
  double ate_rms_m = 0;       // absolute trajectory error after the best rigid 2D alignment
  double rpe_1m_rms_m = 0;    // relative pose error (translation) over 1 m of reference travel
  double rpe_1m_rms_rad = 0;  // (rotation)
  double rpe_5m_rms_m = 0;    // over 5 m
  double rpe_5m_rms_rad = 0;
  size_t count = 0;
  // Kuemmerle et al. 2009 style: over pose pairs (i, j), the error of the relative motion
  // (ref_i^-1 ref_j)^-1 (est_i^-1 est_j): mean and standard deviation of its translation norm and
  // of its absolute rotation. by_distance: j the first pose at least `distance_m` of reference
  // travel after i; by_time: at least `time_s` later (only with stamps; pairs whose stamps go
  // back are skipped, and none are formed where fewer than half the stamps increase).
  struct Relative {
    double trans_mean_m = 0, trans_std_m = 0;
    double rot_mean_rad = 0, rot_std_rad = 0;
    size_t pairs = 0;
  };
  Relative by_distance, by_time;
};
struct EvaluationOptions {
  double distance_m = 1.0;  // pair spacing in reference travel
  double time_s = 5.0;      // pair spacing in time
};
// `stamps` (optional, same length as the poses, seconds) enable the time-based pairs.
TrajectoryErrors compare_trajectories(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference,
                                      const std::vector<double>& stamps = {}, const EvaluationOptions& options = {});
// The rigid 2D transform A minimising sum |A * estimate_i - reference_i|^2 over the positions
// (2D Kabsch; the first min(size) entries); identity for fewer than 2 poses. A.compose(estimate_i)
// is estimate_i in the reference frame.
Pose2 align_trajectory(const std::vector<Pose2>& estimate, const std::vector<Pose2>& reference);

}  // namespace fog::reconstruction
