// The 1-euro filter (Casiez, Roussel, Vogel, CHI 2012): an adaptive low-pass filter whose cutoff
// rises with speed, so slow motion is smoothed (no jitter) and fast motion is not lagged. Used for
// head positions and touch contacts. Not thread-safe; one instance per filtered signal.
#pragma once

#include <cmath>
#include <optional>

#include "fog/core/units.hpp"

namespace fog {

struct OneEuroParams {
  double min_cutoff_hz = 1.0;  // cutoff at rest: lower = less jitter, more lag when slow
  double beta = 0.01;          // speed coefficient (1/m per m/s... per unit of the signal): higher = less lag
  double d_cutoff_hz = 1.0;    // cutoff of the derivative estimate
};

class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroParams params = {}) : p_(params) {}
  // Filters `x` observed at time `t_s` (seconds, monotonic). A non-increasing time returns the last
  // output unchanged.
  double filter(double x, double t_s) {
    if (!last_t_) {
      last_t_ = t_s;
      x_ = x;
      dx_ = 0;
      return x;
    }
    double dt = t_s - *last_t_;
    if (dt <= 0) return x_;
    last_t_ = t_s;
    double dx = (x - x_) / dt;
    dx_ += alpha(p_.d_cutoff_hz, dt) * (dx - dx_);
    double cutoff = p_.min_cutoff_hz + p_.beta * std::fabs(dx_);
    x_ += alpha(cutoff, dt) * (x - x_);
    return x_;
  }
  double value() const { return x_; }
  double derivative() const { return dx_; }  // filtered rate of change, units per second
  void reset() { last_t_.reset(); }
  bool initialised() const { return last_t_.has_value(); }

 private:
  static double alpha(double cutoff_hz, double dt) {
    double tau = 1.0 / (2 * kPi * cutoff_hz);
    return 1.0 / (1.0 + tau / dt);
  }
  OneEuroParams p_;
  std::optional<double> last_t_;
  double x_ = 0, dx_ = 0;
};

}  // namespace fog
