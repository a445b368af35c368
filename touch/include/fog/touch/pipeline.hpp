// The scan -> touch pipeline: a per-beam background model of the empty installation, foreground
// points inside the active region (the film rectangle mapped into the scan plane), clusters with
// sizes (fingers, hands, arms; bodies apart), and a tracker that gives contacts stable ids with
// debounce, 1-euro smoothing and an occlusion hold. Deterministic: everything depends on the scans
// and their stamps only, so a replayed recording gives bit-identical events.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "fog/core/one_euro.hpp"
#include "fog/core/side.hpp"
#include "fog/touch/placement.hpp"
#include "fog/touch/scan.hpp"
#include "fog/touch/touch_events.hpp"

namespace fog::touch {

struct BackgroundOptions {
  double learn_time_s = 2.0;    // learning after the first scan (by scan stamps); at most 3 s
  int min_learn_scans = 10;     // and at least this many scans
  double min_delta_m = 0.05;    // foreground is at least this much nearer than the background
  double noise_sigmas = 5.0;    // ... and this many noise sigmas (per beam, learned)
  double max_range_m = 8.0;     // readings beyond are ignored (LMS200 8 m mode)
  double far_adapt_s = 2.0;     // time constant toward a farther reading (clutter that left)
  double near_adapt_s = 60.0;   // time constant toward a nearer static object outside the region
  double drift_adapt_s = 10.0;  // time constant inside the noise band (slow drift)
};

struct ClusterOptions {
  double max_gap_m = 0.06;         // neighbouring points farther apart start a new cluster
  int max_gap_beams = 2;           // missing beams bridged inside one cluster
  int min_points = 1;              // fewer points: noise
  double body_min_width_m = 0.25;  // wider clusters are bodies (or arms, see below), not fingers
  // A cluster that crosses the region's edge (one end on the film) and is at least this elongated
  // (main over minor spread) is an arm reaching in from the side: its touch is the tip on the film.
  double arm_min_elongation = 4.0;
  double region_margin_m = 0.0;  // grows (+) or shrinks (-) the film rectangle for the region
};

struct TrackerOptions {
  int down_after_scans = 2;          // consecutive scans a new contact must be seen before its down
  int up_after_misses = 3;           // consecutive missed scans before an up
  double gate_m = 0.12;              // max distance from the prediction to a matching contact
  double gate_speed_factor = 1.0;    // + this * |velocity| * dt (fast contacts get wider gates)
  double occlusion_hold_s = 0.5;     // a contact hidden behind another keeps its id this long
  double occlusion_margin_m = 0.03;  // the occluder must be this much nearer the scanner
  size_t max_touches = 32;           // new contacts beyond this are ignored
  // Position smoothing (metres); the cutoff rises with speed so fast drags are not lagged.
  OneEuroParams smoothing{.min_cutoff_hz = 2.0, .beta = 8.0, .d_cutoff_hz = 2.0};
};

struct PipelineOptions {
  BackgroundOptions background;
  ClusterOptions cluster;
  TrackerOptions tracker;
  std::array<double, 2> film_size_m{2.0, 1.5};  // the film rectangle |x| <= w/2, |y| <= h/2 in S
  double plane_z_m = 0.0;                       // scan plane offset from the film (+ = front); events carry no side:
                                                // the runtime assigns one from the view plan
  // Event stamps. Empty = the scan stamp (deterministic; what replays use). The live runtime
  // passes fog::now.
  std::function<Time()> clock;
};

// A group of neighbouring foreground beams.
struct Contact {
  enum class Kind : uint8_t { kTouch, kBody };
  Kind kind = Kind::kTouch;
  Vec2 position_m = Vec2::Zero();  // in S; the estimated centre (or the arm's tip)
  Vec2 scanner_m = Vec2::Zero();   // the same point in the scanner frame
  double size_m = 0;               // width along the scan
  size_t first_beam = 0, last_beam = 0;
  double near_range_m = 0;  // nearest range of its points (for occlusion)
  int points = 0;
};

// A live (down, not yet up) touch.
struct TouchPoint {
  uint32_t id = 0;
  Vec2 position_m = Vec2::Zero();
  Vec2 position_norm = Vec2::Zero();
  Vec2 velocity_mps = Vec2::Zero();
  Vec2 velocity_norm = Vec2::Zero();  // the same in normalised units per second (TUIO's X, Y)
  double accel_norm = 0;              // |d velocity_norm / dt| (TUIO's m), normalised units per s^2
  double size_m = 0;
  bool occluded = false;  // held by the occlusion rule this scan
};

// What one scan produced.
struct TouchFrame {
  Time scan_stamp{};
  uint64_t scan_sequence = 0;
  bool learning = true;             // background still being learned: no contacts yet
  std::vector<uint8_t> foreground;  // per beam: 1 = foreground inside or outside the region
  std::vector<Contact> contacts;    // touches and bodies inside the region
  std::vector<TouchPoint> touches;  // live touches after this scan
  std::vector<TouchEvent> events;   // down/move/up/body of this scan
};

// Per-beam background: median of the learning scans, noise from their spread, slow adaptation.
// Not thread-safe.
class BackgroundModel {
 public:
  explicit BackgroundModel(BackgroundOptions options = {}) : o_(options) {}
  // Feeds a scan; fills `foreground` (one per beam, 1 = nearer than the background). While learning
  // every beam reads 0. A scan of another geometry (beam count, angles) restarts learning.
  // `inside_region` (optional, per beam) stops near-adaptation where a point is on the film.
  void update(const Scan& scan, std::vector<uint8_t>& foreground, const std::vector<uint8_t>* inside_region = nullptr);
  bool learning() const { return !learned_; }
  void relearn();  // forget everything; learns again from the next scan
  // Per beam; a value above max_range_m means "no return" (nothing within range).
  const std::vector<float>& background_m() const { return background_; }
  const std::vector<float>& noise_m() const { return noise_; }
  const BackgroundOptions& options() const { return o_; }

 private:
  void finish_learning();
  BackgroundOptions o_;
  bool learned_ = false;
  std::optional<Time> learn_start_;
  std::optional<Time> last_stamp_;
  size_t beams_ = 0;
  double start_angle_ = 0, step_ = 0;
  std::vector<std::vector<float>> samples_;
  std::vector<float> background_, noise_;
};

// Clusters the foreground of `scan` and keeps the clusters that reach into the active region.
std::vector<Contact> cluster_foreground(const Scan& scan, const std::vector<uint8_t>& foreground,
                                        const ScanToScreen& map, const std::array<double, 2>& film_size_m,
                                        const ClusterOptions& options);

// Ids, debounce, smoothing, occlusion. Not thread-safe.
class ContactTracker {
 public:
  ContactTracker(TrackerOptions options, std::array<double, 2> film_size_m) : o_(options), film_(film_size_m) {}
  // Matches this scan's touch contacts to the tracks and appends the resulting events (without
  // side/event stamp, which the pipeline sets). `scan` and `map` answer whether a lost track is
  // hidden behind a nearer contact.
  void update(const Scan& scan, const ScanToScreen& map, const std::vector<Contact>& contacts,
              std::vector<TouchEvent>& events, std::vector<TouchPoint>& live);
  // Lifts every live touch (an up event each) and forgets every track.
  void lift_all(const Scan& scan, std::vector<TouchEvent>& events);

 private:
  struct Track;
  bool occluded(const Track& track, const Scan& scan, const ScanToScreen& map,
                const std::vector<Contact>& contacts) const;
  TrackerOptions o_;
  std::array<double, 2> film_;
  std::vector<std::shared_ptr<Track>> tracks_;
  uint32_t next_id_ = 1;
};

// Normalised film coordinates (0..1, origin top-left seen from the front) of a point in S.
Vec2 normalise(const Vec2& position_m, const std::array<double, 2>& film_size_m);

// The whole chain. Not thread-safe: one thread feeds it (the runtime's worker or a replay).
class TouchPipeline {
 public:
  TouchPipeline(PipelineOptions options, ScanToScreen map);
  // Processes one scan; the returned frame stays valid until the next call.
  const TouchFrame& process(const Scan& scan);
  // Re-learns the background from the next scan and lifts every touch (with up events then).
  void relearn();
  const BackgroundModel& background() const { return background_; }
  const ScanToScreen& map() const { return map_; }
  const PipelineOptions& options() const { return o_; }

 private:
  PipelineOptions o_;
  ScanToScreen map_;
  BackgroundModel background_;
  ContactTracker tracker_;
  TouchFrame frame_;
  std::vector<uint8_t> inside_;
  bool relearn_pending_ = false;
};

}  // namespace fog::touch
