// Timed eye paths: where a (simulated) viewer's eye midpoint is over time, in the screen frame S.
// Read by `fogscreen render --path`, the simulated head tracker and the demo. File format
// (docs/files.md):
//   {"version": 1, "interpolation": "linear" | "spline", "loop": false,
//    "keys": [{"t": 0.0, "eye_m": [0, 0, 2.5]}, {"t": 4.0, "eye_m": [0.5, 0.1, 1.0]}, ...]}
// Keys must have strictly increasing t (seconds). "spline" is a Catmull-Rom curve through the keys.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"

namespace fog {

struct EyeKey {
  double t_s = 0;
  Vec3 eye_m = Vec3::Zero();
};

class EyePath {
 public:
  enum class Interpolation { kLinear, kSpline };

  EyePath() = default;
  EyePath(std::vector<EyeKey> keys, Interpolation interpolation, bool loop);

  // Eye at time t (seconds since the path's start); clamped to the end keys (or wrapped with loop).
  Vec3 at(double t_s) const;
  double duration_s() const { return keys_.empty() ? 0 : keys_.back().t_s - keys_.front().t_s; }
  const std::vector<EyeKey>& keys() const { return keys_; }
  bool empty() const { return keys_.empty(); }

 private:
  std::vector<EyeKey> keys_;
  Interpolation interpolation_ = Interpolation::kLinear;
  bool loop_ = false;
};

Result<EyePath> load_eye_path(const std::filesystem::path& path);
Result<EyePath> parse_eye_path(const std::string& text, const std::string& file_name);

}  // namespace fog
