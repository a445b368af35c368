// Synthetic scans for the pipeline tests: a scanner placed on the film (a Placement) ray-casts
// circles (fingers, hands, bodies), capsules (arms) and walls given in the screen frame S, with
// Gaussian range noise. Independent of the LMS200 emulator, so pipeline tests need no pty.
#pragma once

#include <cmath>
#include <limits>
#include <optional>
#include <random>
#include <vector>

#include "fog/core/units.hpp"
#include "fog/touch/placement.hpp"
#include "fog/touch/scan.hpp"

namespace fog::touch::test {

struct Circle {
  Vec2 centre_m;  // S
  double radius_m;
};
struct Segment {
  Vec2 a, b;  // S
};
// A capsule = segment a-b thickened by radius (an arm).
struct Capsule {
  Vec2 a, b;
  double radius_m;
};

struct SynthWorld {
  std::vector<Segment> walls;
  std::vector<Circle> circles;
  std::vector<Capsule> capsules;
};

inline double ray_circle(const Vec2& o, const Vec2& d, const Vec2& c, double r) {
  Vec2 oc = o - c;
  double b = oc.dot(d);
  double disc = b * b - (oc.squaredNorm() - r * r);
  if (disc < 0) return std::numeric_limits<double>::infinity();
  double t = -b - std::sqrt(disc);
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

inline double ray_segment(const Vec2& o, const Vec2& d, const Vec2& a, const Vec2& b) {
  Vec2 e = b - a;
  double den = d.x() * e.y() - d.y() * e.x();
  if (std::fabs(den) < 1e-12) return std::numeric_limits<double>::infinity();
  Vec2 ao = a - o;
  double t = (ao.x() * e.y() - ao.y() * e.x()) / den;
  double u = (ao.x() * d.y() - ao.y() * d.x()) / den;
  return (t > 0 && u >= 0 && u <= 1) ? t : std::numeric_limits<double>::infinity();
}

inline double ray_capsule(const Vec2& o, const Vec2& d, const Capsule& c) {
  double t = std::min(ray_circle(o, d, c.a, c.radius_m), ray_circle(o, d, c.b, c.radius_m));
  Vec2 e = (c.b - c.a).normalized();
  Vec2 n(-e.y(), e.x());
  t = std::min(t, ray_segment(o, d, c.a + n * c.radius_m, c.b + n * c.radius_m));
  t = std::min(t, ray_segment(o, d, c.a - n * c.radius_m, c.b - n * c.radius_m));
  return t;
}

// A 180-deg scan (beam 0 at the scanner's right) of `beams` beams; rigid placements only.
class SynthScanner {
 public:
  SynthScanner(const Placement& placement, int beams = 361, double noise_m = 0.005, uint32_t seed = 7)
      : map_(ScanToScreen::from_placement(placement)), beams_(beams), noise_(noise_m), rng_(seed) {}

  Scan scan(const SynthWorld& w, double t_s, double max_range_m = 8.0) {
    Scan s;
    s.stamp = Time(from_seconds(100.0 + t_s));
    s.sequence = seq_++;
    s.start_angle_rad = 0;
    s.angle_step_rad = kPi / (beams_ - 1);
    Vec2 o = map_.to_screen({0, 0});
    std::normal_distribution<double> noise(0.0, noise_);
    for (int i = 0; i < beams_; ++i) {
      double a = s.angle(static_cast<size_t>(i));
      Vec2 d = (map_.to_screen({std::cos(a), std::sin(a)}) - o).normalized();
      double t = std::numeric_limits<double>::infinity();
      for (const auto& wall : w.walls) t = std::min(t, ray_segment(o, d, wall.a, wall.b));
      for (const auto& c : w.circles) t = std::min(t, ray_circle(o, d, c.centre_m, c.radius_m));
      for (const auto& c : w.capsules) t = std::min(t, ray_capsule(o, d, c));
      if (t > max_range_m) {
        s.range_m.push_back(max_range_m + 0.19f);
        s.flags.push_back(kBeamNoReturn);
      } else {
        s.range_m.push_back(static_cast<float>(t + (noise_ > 0 ? noise(rng_) : 0.0)));
        s.flags.push_back(kBeamOk);
      }
    }
    return s;
  }
  const ScanToScreen& map() const { return map_; }

 private:
  ScanToScreen map_;
  int beams_;
  double noise_;
  std::mt19937 rng_;
  uint64_t seq_ = 0;
};

// The test installation: a 2.0 x 1.5 m film, the scanner 5 cm above its top edge looking down,
// the fog device's frame (posts beside the film, the floor below) and a back wall as clutter.
inline Placement test_placement() { return Placement{{0.0, 0.80}, -90.0, 0.0}; }
inline SynthWorld test_room() {
  SynthWorld w;
  w.walls.push_back({{-1.15, 0.9}, {-1.15, -1.0}});  // left post
  w.walls.push_back({{1.15, 0.9}, {1.15, -1.0}});    // right post
  w.walls.push_back({{-3.0, -0.95}, {3.0, -0.95}});  // floor
  return w;
}

}  // namespace fog::touch::test
