#include "fog/tracking/head_filter.hpp"

#include <algorithm>
#include <cmath>

#include "fog/core/units.hpp"

namespace fog::tracking {

HeadFilter::HeadFilter(HeadFilterOptions options) : options_(options) { reset(); }

void HeadFilter::reset() {
  for (auto& f : axis_) f = OneEuroFilter(options_.one_euro);
  last_.reset();
  last_raw_.reset();
  candidate_.reset();
  outlier_run_ = 0;
}

void HeadFilter::seed(const HeadSample& s) {
  for (auto& f : axis_) f = OneEuroFilter(options_.one_euro);
  for (int i = 0; i < 3; ++i) axis_[i].filter(s.position_m[i], seconds_since_epoch(s.stamp));
  last_raw_ = s;
  last_ = s;
  velocity_ = Vec3::Zero();
  candidate_.reset();
  outlier_run_ = 0;
}

HeadSample to_screen(const HeadSample& raw, SampleFrame frame, const Mat4& t) {
  HeadSample s = raw;
  if (frame == SampleFrame::kTracker) {
    s.position_m = (t * raw.position_m.homogeneous()).head<3>();
    if (raw.orientation) {
      Mat3 a = t.topLeftCorner<3, 3>();
      Mat3 r = a / std::cbrt(a.determinant());
      s.orientation = Eigen::Quaterniond(r) * *raw.orientation;
    }
  }
  return s;
}

std::optional<HeadSample> HeadFilter::update(const HeadSample& raw, SampleFrame frame) {
  HeadSample s = to_screen(raw, frame, options_.tracker_to_screen);
  if (!s.position_m.allFinite()) return std::nullopt;
  s.side = side_of_z(s.position_m.z());

  // A long silence means whatever we knew is stale: start over rather than calling it a jump.
  if (!last_raw_ || to_seconds(s.stamp - last_raw_->stamp) > options_.timeout_s) {
    seed(s);
    ++stats_.accepted;
    return last_;
  }
  double dt = to_seconds(s.stamp - last_raw_->stamp);
  if (dt <= 0) return std::nullopt;

  double allowed = options_.max_jump_m + options_.max_speed_mps * dt;
  if ((s.position_m - last_raw_->position_m).norm() > allowed) {
    ++stats_.rejected_jumps;
    // Several outliers that agree with each other are a real jump (another viewer stepped in).
    if (candidate_ && (s.position_m - candidate_->position_m).norm() <= allowed) {
      if (++outlier_run_ >= options_.jump_confirm_samples) {
        seed(s);
        ++stats_.reseeds;
        ++stats_.accepted;
        return last_;
      }
    } else {
      candidate_ = s;
      outlier_run_ = 1;
    }
    return std::nullopt;
  }
  candidate_.reset();
  outlier_run_ = 0;
  last_raw_ = s;
  double t = seconds_since_epoch(s.stamp);
  HeadSample out = s;
  for (int i = 0; i < 3; ++i) out.position_m[i] = axis_[i].filter(s.position_m[i], t);
  out.side = side_of_z(out.position_m.z());
  double fdt = to_seconds(out.stamp - last_->stamp);
  if (fdt > 0) {
    double tau = 1.0 / (2 * kPi * options_.one_euro.d_cutoff_hz);
    velocity_ += (1.0 / (1.0 + tau / fdt)) * ((out.position_m - last_->position_m) / fdt - velocity_);
  }
  last_ = out;
  ++stats_.accepted;
  return out;
}

Vec3 HeadFilter::velocity_mps() const { return velocity_; }

bool HeadFilter::tracking(Time t) const { return last_ && to_seconds(t - last_->stamp) <= options_.timeout_s; }

std::optional<HeadSample> HeadFilter::predict(Time t) const {
  if (!tracking(t)) return std::nullopt;
  double ahead = to_seconds(t - last_->stamp) + options_.prediction_s;
  ahead = std::clamp(ahead, 0.0, options_.max_extrapolation_s);
  HeadSample out = *last_;
  out.position_m += velocity_mps() * ahead;
  out.side = side_of_z(out.position_m.z());
  out.stamp = t;
  return out;
}

}  // namespace fog::tracking
