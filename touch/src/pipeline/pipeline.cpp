#include "fog/touch/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "fog/core/units.hpp"

namespace fog::touch {
namespace {

// MAD -> standard deviation for Gaussian noise.
constexpr double kMadToSigma = 1.4826;
// Learned noise is clamped: a flickering beam must not make its background insensitive forever.
constexpr double kMaxNoiseM = 0.05;
// Geometry changes smaller than this are the same scan layout.
constexpr double kAngleToleranceRad = 1e-9;
// A stalled source (or a replay with a gap) must not make one scan adapt the background fully.
constexpr double kMaxAdaptDtS = 0.5;
// Prediction is not extrapolated further than this after a track was last seen.
constexpr double kMaxPredictS = 0.3;
// Weight of the newest measured velocity in a track's prediction velocity.
constexpr double kVelocityBlend = 0.5;

bool beam_valid(const Scan& scan, size_t i, double max_range_m) {
  float r = scan.range_m[i];
  return (i >= scan.flags.size() || scan.flags[i] == kBeamOk) && std::isfinite(r) && r > 0.0f && r <= max_range_m;
}

Vec2 beam_point(const Scan& scan, size_t i) {
  double a = scan.angle(i);
  double r = scan.range_m[i];
  return {r * std::cos(a), r * std::sin(a)};
}

bool in_region(const Vec2& p, const std::array<double, 2>& film, double margin) {
  return std::fabs(p.x()) <= film[0] / 2 + margin && std::fabs(p.y()) <= film[1] / 2 + margin;
}

double alpha_for(double dt_s, double tau_s) {
  if (tau_s <= 0) return 1.0;
  return 1.0 - std::exp(-dt_s / tau_s);
}

double seconds_between(Time a, Time b) { return to_seconds(b - a); }

}  // namespace

Vec2 normalise(const Vec2& p, const std::array<double, 2>& film) {
  return {p.x() / film[0] + 0.5, 0.5 - p.y() / film[1]};
}

// ---------------------------------------------------------------------------------------------
// Background

void BackgroundModel::relearn() {
  learned_ = false;
  learn_start_.reset();
  last_stamp_.reset();
  samples_.clear();
  background_.clear();
  noise_.clear();
}

void BackgroundModel::finish_learning() {
  const float no_return = static_cast<float>(o_.max_range_m + 1.0);
  background_.assign(beams_, no_return);
  noise_.assign(beams_, 0.0f);
  for (size_t i = 0; i < beams_; ++i) {
    auto& s = samples_[i];
    if (s.empty()) continue;
    std::sort(s.begin(), s.end());
    float median = s[s.size() / 2];
    background_[i] = median;
    if (median >= no_return) continue;
    std::vector<float> dev;
    dev.reserve(s.size());
    for (float v : s) {
      if (v < no_return) dev.push_back(std::fabs(v - median));
    }
    std::sort(dev.begin(), dev.end());
    double sigma = dev.empty() ? 0.0 : kMadToSigma * dev[dev.size() / 2];
    noise_[i] = static_cast<float>(std::min(sigma, kMaxNoiseM));
  }
  samples_.clear();
  samples_.shrink_to_fit();
  learned_ = true;
}

void BackgroundModel::update(const Scan& scan, std::vector<uint8_t>& foreground,
                             const std::vector<uint8_t>* inside_region) {
  const size_t n = scan.size();
  if (n != beams_ || std::fabs(scan.start_angle_rad - start_angle_) > kAngleToleranceRad ||
      std::fabs(scan.angle_step_rad - step_) > kAngleToleranceRad) {
    relearn();
    beams_ = n;
    start_angle_ = scan.start_angle_rad;
    step_ = scan.angle_step_rad;
  }
  foreground.assign(n, 0);
  const float no_return = static_cast<float>(o_.max_range_m + 1.0);
  if (!learned_) {
    if (!learn_start_) learn_start_ = scan.stamp;
    samples_.resize(n);
    for (size_t i = 0; i < n; ++i) {
      samples_[i].push_back(beam_valid(scan, i, o_.max_range_m) ? scan.range_m[i] : no_return);
    }
    last_stamp_ = scan.stamp;
    if (seconds_between(*learn_start_, scan.stamp) >= o_.learn_time_s &&
        samples_.front().size() >= static_cast<size_t>(std::max(1, o_.min_learn_scans))) {
      finish_learning();
    }
    return;
  }
  double dt = last_stamp_ ? std::clamp(seconds_between(*last_stamp_, scan.stamp), 0.0, kMaxAdaptDtS) : 0.0;
  last_stamp_ = scan.stamp;
  const double a_far = alpha_for(dt, o_.far_adapt_s);
  const double a_near = alpha_for(dt, o_.near_adapt_s);
  const double a_drift = alpha_for(dt, o_.drift_adapt_s);
  for (size_t i = 0; i < n; ++i) {
    const bool valid = beam_valid(scan, i, o_.max_range_m);
    // Dazzle and error beams say nothing about the scene: neither foreground nor adaptation.
    if (!valid && i < scan.flags.size() && scan.flags[i] != kBeamOk && scan.flags[i] != kBeamNoReturn) continue;
    const double r = valid ? scan.range_m[i] : no_return;
    double b = background_[i];
    const double threshold = std::max(o_.min_delta_m, o_.noise_sigmas * noise_[i]);
    if (valid && r < b - threshold) {
      foreground[i] = 1;
      // Something static that appeared outside the film (a person standing behind it) slowly
      // becomes background; on the film it never does, so a held finger is never absorbed.
      bool on_film = inside_region && i < inside_region->size() && (*inside_region)[i];
      if (!on_film) b += a_near * (r - b);
    } else if (r > b + threshold) {
      b += a_far * (r - b);
    } else {
      b += a_drift * (r - b);
    }
    background_[i] = static_cast<float>(std::min(b, static_cast<double>(no_return)));
  }
}

// ---------------------------------------------------------------------------------------------
// Clustering

namespace {

struct ClusterPoint {
  size_t beam;
  Vec2 scanner;
  Vec2 screen;
  bool inside;
};

// Ratio of the spread along the cluster's main axis to the spread across it (PCA): an arm seen
// side-on is a line (large), the visible arc of a torso is not (about 2).
double elongation(const std::vector<ClusterPoint>& pts) {
  Vec2 mean = Vec2::Zero();
  for (const auto& p : pts) mean += p.scanner;
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : pts) {
    Vec2 d = p.scanner - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  double minor = std::max(eig.eigenvalues()(0), 0.0), major = std::max(eig.eigenvalues()(1), 0.0);
  return std::sqrt(major / std::max(minor, 1e-12));
}

void close_cluster(const std::vector<ClusterPoint>& pts, const Scan& scan, const ScanToScreen& map,
                   const ClusterOptions& o, std::vector<Contact>& out) {
  if (static_cast<int>(pts.size()) < std::max(1, o.min_points)) return;
  bool any_inside = false, any_outside = false;
  Vec2 centroid = Vec2::Zero();
  double near = std::numeric_limits<double>::infinity();
  for (const auto& p : pts) {
    any_inside = any_inside || p.inside;
    any_outside = any_outside || !p.inside;
    centroid += p.scanner;
    near = std::min(near, p.scanner.norm());
  }
  if (!any_inside) return;
  centroid /= static_cast<double>(pts.size());
  const Vec2& first = pts.front().scanner;
  const Vec2& last = pts.back().scanner;
  // One beam's footprint at the cluster's range: a single-beam finger still has a width.
  double width = (last - first).norm() + centroid.norm() * std::fabs(scan.angle_step_rad);

  Contact c;
  c.first_beam = pts.front().beam;
  c.last_beam = pts.back().beam;
  c.near_range_m = near;
  c.points = static_cast<int>(pts.size());
  c.size_m = width;
  // An arm reaching in from the side shows up as a long thin cluster with one end on the film and
  // the other beyond its edge: the touch is its tip, the end on the film. Also while it is still
  // short, so the touch does not jump when the arm grows past the body width.
  const bool first_in = pts.front().inside, last_in = pts.back().inside;
  const bool crosses_edge = any_outside && first_in != last_in;
  if (crosses_edge && (width < o.body_min_width_m || elongation(pts) >= o.arm_min_elongation)) {
    c.scanner_m = first_in ? first : last;
    c.position_m = map.to_screen(c.scanner_m);
    c.kind = Contact::Kind::kTouch;
    out.push_back(c);
    return;
  }
  if (width < o.body_min_width_m) {
    // The scanner sees the near half of a round contact: the mean of a half circle's depth lies
    // pi/4 of the radius in front of its centre, along the beams.
    Vec2 dir = centroid.norm() > 1e-9 ? Vec2(centroid.normalized()) : Vec2(0.0, 1.0);
    c.scanner_m = centroid + dir * (kPi / 4.0) * (width / 2.0);
    c.position_m = map.to_screen(c.scanner_m);
    c.kind = Contact::Kind::kTouch;
    out.push_back(c);
    return;
  }
  c.scanner_m = centroid;
  c.position_m = map.to_screen(centroid);
  c.kind = Contact::Kind::kBody;
  out.push_back(c);
}

}  // namespace

std::vector<Contact> cluster_foreground(const Scan& scan, const std::vector<uint8_t>& foreground,
                                        const ScanToScreen& map, const std::array<double, 2>& film,
                                        const ClusterOptions& o) {
  std::vector<Contact> out;
  std::vector<ClusterPoint> current;
  const size_t n = std::min(scan.size(), foreground.size());
  for (size_t i = 0; i < n; ++i) {
    if (!foreground[i]) continue;
    ClusterPoint p{i, beam_point(scan, i), {}, false};
    p.screen = map.to_screen(p.scanner);
    p.inside = in_region(p.screen, film, o.region_margin_m);
    if (!current.empty()) {
      const auto& prev = current.back();
      size_t skipped = i - prev.beam - 1;
      // The spacing of neighbouring beams grows with range: allow it for each bridged beam.
      double allowed =
          o.max_gap_m + static_cast<double>(skipped + 1) * p.scanner.norm() * std::fabs(scan.angle_step_rad);
      if (skipped > static_cast<size_t>(std::max(0, o.max_gap_beams)) || (p.scanner - prev.scanner).norm() > allowed) {
        close_cluster(current, scan, map, o, out);
        current.clear();
      }
    }
    current.push_back(p);
  }
  if (!current.empty()) close_cluster(current, scan, map, o, out);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Tracking

struct ContactTracker::Track {
  uint32_t id = 0;
  bool active = false;
  int hits = 0;
  int misses = 0;
  Vec2 raw = Vec2::Zero();       // last measured position (S)
  Vec2 velocity = Vec2::Zero();  // for prediction only
  Time last_seen{};
  double size_m = 0;
  OneEuroFilter fx, fy;
  Vec2 last_velocity_norm = Vec2::Zero();
  std::optional<Time> last_filtered;
  bool occluded = false;
  explicit Track(const OneEuroParams& p) : fx(p), fy(p) {}
  Vec2 predict(Time t) const {
    double dt = std::clamp(seconds_between(last_seen, t), 0.0, kMaxPredictS);
    return raw + velocity * dt;
  }
};

bool ContactTracker::occluded(const Track& track, const Scan& scan, const ScanToScreen& map,
                              const std::vector<Contact>& contacts) const {
  (void)contacts;
  if (scan.size() == 0 || scan.angle_step_rad == 0) return false;
  Vec2 s = map.to_scanner(track.raw);
  double range = s.norm();
  double bearing = std::atan2(s.y(), s.x());
  double k = (bearing - scan.start_angle_rad) / scan.angle_step_rad;
  // The track's half width, in beams, around its bearing: any nearer return there hides it.
  double half_beams = range > 1e-6 ? (track.size_m / 2.0) / (range * std::fabs(scan.angle_step_rad)) : 0.0;
  long lo = static_cast<long>(std::floor(k - half_beams - 1));
  long hi = static_cast<long>(std::ceil(k + half_beams + 1));
  for (long i = std::max(0L, lo); i <= std::min(static_cast<long>(scan.size()) - 1, hi); ++i) {
    size_t b = static_cast<size_t>(i);
    if (b < scan.flags.size() && scan.flags[b] != kBeamOk) continue;
    float r = scan.range_m[b];
    if (std::isfinite(r) && r > 0 && r < range - o_.occlusion_margin_m) return true;
  }
  return false;
}

void ContactTracker::lift_all(const Scan& scan, std::vector<TouchEvent>& events) {
  for (const auto& t : tracks_) {
    if (!t->active) continue;
    TouchEvent e;
    e.type = TouchEventType::kUp;
    e.id = t->id;
    e.position_m = {t->fx.value(), t->fy.value()};
    e.position_norm = normalise(e.position_m, film_);
    e.size_m = t->size_m;
    e.scan_stamp = scan.stamp;
    e.scan_sequence = scan.sequence;
    events.push_back(e);
  }
  tracks_.clear();
}

void ContactTracker::update(const Scan& scan, const ScanToScreen& map, const std::vector<Contact>& contacts,
                            std::vector<TouchEvent>& events, std::vector<TouchPoint>& live) {
  const Time t = scan.stamp;
  std::vector<const Contact*> touch;
  for (const auto& c : contacts) {
    if (c.kind == Contact::Kind::kTouch) touch.push_back(&c);
  }

  // Greedy assignment on distance to the prediction, nearest pairs first, inside each gate.
  struct Pair {
    double d;
    size_t track, contact;
  };
  std::vector<Pair> pairs;
  for (size_t ti = 0; ti < tracks_.size(); ++ti) {
    const Track& tr = *tracks_[ti];
    Vec2 pred = tr.predict(t);
    double dt = std::clamp(seconds_between(tr.last_seen, t), 0.0, kMaxPredictS);
    double gate = o_.gate_m + o_.gate_speed_factor * tr.velocity.norm() * dt;
    if (tr.occluded) gate += o_.gate_m;  // it may have moved unseen
    for (size_t ci = 0; ci < touch.size(); ++ci) {
      double d = (touch[ci]->position_m - pred).norm();
      if (d <= gate) pairs.push_back({d, ti, ci});
    }
  }
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<long> track_match(tracks_.size(), -1);
  std::vector<bool> contact_used(touch.size(), false);
  for (const auto& p : pairs) {
    if (track_match[p.track] >= 0 || contact_used[p.contact]) continue;
    track_match[p.track] = static_cast<long>(p.contact);
    contact_used[p.contact] = true;
  }

  auto make_event = [&](TouchEventType type, const Track& tr) {
    TouchEvent e;
    e.type = type;
    e.id = tr.id;
    e.position_m = {tr.fx.value(), tr.fy.value()};
    e.position_norm = normalise(e.position_m, film_);
    e.velocity_mps = {tr.fx.derivative(), tr.fy.derivative()};
    e.size_m = tr.size_m;
    e.scan_stamp = scan.stamp;
    e.scan_sequence = scan.sequence;
    return e;
  };

  std::vector<std::shared_ptr<Track>> kept;
  for (size_t ti = 0; ti < tracks_.size(); ++ti) {
    auto& tr = *tracks_[ti];
    if (track_match[ti] >= 0) {
      const Contact& c = *touch[static_cast<size_t>(track_match[ti])];
      double dt = seconds_between(tr.last_seen, t);
      if (dt > 0) tr.velocity = (1 - kVelocityBlend) * tr.velocity + kVelocityBlend * (c.position_m - tr.raw) / dt;
      tr.raw = c.position_m;
      tr.size_m = c.size_m;
      tr.last_seen = t;
      tr.misses = 0;
      tr.occluded = false;
      ++tr.hits;
      double ts = seconds_since_epoch(t);
      tr.fx.filter(c.position_m.x(), ts);
      tr.fy.filter(c.position_m.y(), ts);
      if (!tr.active && tr.hits >= o_.down_after_scans) {
        tr.active = true;
        events.push_back(make_event(TouchEventType::kDown, tr));
      } else if (tr.active) {
        events.push_back(make_event(TouchEventType::kMove, tr));
      }
      kept.push_back(tracks_[ti]);
      continue;
    }
    // Not seen this scan.
    double unseen_s = seconds_between(tr.last_seen, t);
    if (tr.active && unseen_s <= o_.occlusion_hold_s && occluded(tr, scan, map, contacts)) {
      tr.occluded = true;
      kept.push_back(tracks_[ti]);
      continue;
    }
    if (!tr.active) continue;  // a tentative contact must be seen in consecutive scans
    ++tr.misses;
    if (tr.misses >= o_.up_after_misses || (tr.occluded && unseen_s > o_.occlusion_hold_s)) {
      events.push_back(make_event(TouchEventType::kUp, tr));
      continue;
    }
    kept.push_back(tracks_[ti]);
  }
  for (size_t ci = 0; ci < touch.size(); ++ci) {
    if (contact_used[ci] || kept.size() >= o_.max_touches) continue;
    auto tr = std::make_shared<Track>(o_.smoothing);
    tr->id = next_id_++;
    tr->raw = touch[ci]->position_m;
    tr->size_m = touch[ci]->size_m;
    tr->last_seen = t;
    tr->hits = 1;
    double ts = seconds_since_epoch(t);
    tr->fx.filter(tr->raw.x(), ts);
    tr->fy.filter(tr->raw.y(), ts);
    if (o_.down_after_scans <= 1) {
      tr->active = true;
      events.push_back(make_event(TouchEventType::kDown, *tr));
    }
    kept.push_back(tr);
  }
  tracks_ = std::move(kept);

  live.clear();
  for (auto& tr : tracks_) {
    if (!tr->active) continue;
    TouchPoint p;
    p.id = tr->id;
    p.position_m = {tr->fx.value(), tr->fy.value()};
    p.position_norm = normalise(p.position_m, film_);
    p.velocity_mps = {tr->fx.derivative(), tr->fy.derivative()};
    Vec2 vn(p.velocity_mps.x() / film_[0], -p.velocity_mps.y() / film_[1]);
    if (tr->last_filtered) {
      double dt = seconds_between(*tr->last_filtered, t);
      if (dt > 0) p.accel_norm = (vn - tr->last_velocity_norm).norm() / dt;
    }
    p.velocity_norm = vn;
    tr->last_velocity_norm = vn;
    tr->last_filtered = t;
    p.size_m = tr->size_m;
    p.occluded = tr->occluded;
    live.push_back(p);
  }
}

// ---------------------------------------------------------------------------------------------
// Pipeline

TouchPipeline::TouchPipeline(PipelineOptions options, ScanToScreen map)
    : o_(std::move(options)), map_(map), background_(o_.background), tracker_(o_.tracker, o_.film_size_m) {}

void TouchPipeline::relearn() { relearn_pending_ = true; }

const TouchFrame& TouchPipeline::process(const Scan& scan) {
  frame_.scan_stamp = scan.stamp;
  frame_.scan_sequence = scan.sequence;
  frame_.events.clear();
  frame_.contacts.clear();
  if (relearn_pending_) {
    relearn_pending_ = false;
    tracker_.lift_all(scan, frame_.events);
    background_.relearn();
  }
  const size_t n = scan.size();
  inside_.assign(n, 0);
  for (size_t i = 0; i < n; ++i) {
    if (!std::isfinite(scan.range_m[i]) || scan.range_m[i] <= 0) continue;
    inside_[i] = in_region(map_.to_screen(beam_point(scan, i)), o_.film_size_m, o_.cluster.region_margin_m);
  }
  background_.update(scan, frame_.foreground, &inside_);
  frame_.learning = background_.learning();
  if (!frame_.learning) {
    frame_.contacts = cluster_foreground(scan, frame_.foreground, map_, o_.film_size_m, o_.cluster);
  }
  tracker_.update(scan, map_, frame_.contacts, frame_.events, frame_.touches);
  for (const auto& c : frame_.contacts) {
    if (c.kind != Contact::Kind::kBody) continue;
    TouchEvent e;
    e.type = TouchEventType::kBody;
    e.position_m = c.position_m;
    e.position_norm = normalise(c.position_m, o_.film_size_m);
    e.size_m = c.size_m;
    e.scan_stamp = scan.stamp;
    e.scan_sequence = scan.sequence;
    frame_.events.push_back(e);
  }
  if (!frame_.events.empty()) {
    Time stamp = o_.clock ? o_.clock() : scan.stamp;
    for (auto& e : frame_.events) e.event_stamp = stamp;
  }
  return frame_;
}

}  // namespace fog::touch
