#include "fog/core/eye_path.hpp"

#include <algorithm>
#include <cmath>

#include "fog/core/config.hpp"
#include "fog/core/file.hpp"
#include "fog/core/config_version.hpp"

namespace fog {

EyePath::EyePath(std::vector<EyeKey> keys, Interpolation interpolation, bool loop)
    : keys_(std::move(keys)), interpolation_(interpolation), loop_(loop) {}

Vec3 EyePath::at(double t_s) const {
  if (keys_.empty()) return Vec3::Zero();
  if (keys_.size() == 1) return keys_.front().eye_m;
  double t0 = keys_.front().t_s, t1 = keys_.back().t_s;
  double t = t_s + t0;
  if (loop_ && t1 > t0) {
    t = t0 + std::fmod(std::max(0.0, t_s), t1 - t0);
  }
  if (t <= t0) return keys_.front().eye_m;
  if (t >= t1) return keys_.back().eye_m;
  auto it = std::upper_bound(keys_.begin(), keys_.end(), t, [](double v, const EyeKey& k) { return v < k.t_s; });
  size_t i = static_cast<size_t>(it - keys_.begin()) - 1;
  const EyeKey& a = keys_[i];
  const EyeKey& b = keys_[i + 1];
  double u = (t - a.t_s) / (b.t_s - a.t_s);
  if (interpolation_ == Interpolation::kLinear) return a.eye_m + u * (b.eye_m - a.eye_m);
  // Catmull-Rom with clamped end tangents.
  const Vec3& p0 = i > 0 ? keys_[i - 1].eye_m : a.eye_m;
  const Vec3& p3 = i + 2 < keys_.size() ? keys_[i + 2].eye_m : b.eye_m;
  const Vec3& p1 = a.eye_m;
  const Vec3& p2 = b.eye_m;
  double u2 = u * u, u3 = u2 * u;
  return 0.5 * ((2 * p1) + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u2 + (-p0 + 3 * p1 - 3 * p2 + p3) * u3);
}

Result<EyePath> parse_eye_path(const std::string& text, const std::string& file_name) {
  auto json = parse_json(text, file_name);
  if (!json) return json.error();
  Diagnostics diag(file_name);
  JsonObject root(*json, "", diag);
  int version = 1;
  get_version(root, "version", version, 1, false);
  std::string interp = "linear";
  root.get_enum("interpolation", interp, {"linear", "spline"});
  bool loop = false;
  root.get("loop", loop);
  std::vector<EyeKey> keys;
  for (auto& k : root.objects("keys", true)) {
    EyeKey key;
    std::array<double, 3> eye{};
    bool ok = k.get("t", key.t_s, true, 0.0, 1e7);
    ok = k.get("eye_m", eye, true, -1000.0, 1000.0) && ok;
    k.finish();
    if (!ok) continue;
    if (!keys.empty() && key.t_s <= keys.back().t_s) {
      diag.error(k.path() + ".t",
                 "times must increase strictly (previous key has t = " + std::to_string(keys.back().t_s) + ")");
      continue;
    }
    key.eye_m = Vec3(eye[0], eye[1], eye[2]);
    keys.push_back(key);
  }
  root.finish();
  if (diag.ok() && keys.empty()) diag.error("keys", "needs at least one key");
  if (!diag.ok()) return diag.to_error();
  return EyePath(std::move(keys),
                 interp == "spline" ? EyePath::Interpolation::kSpline : EyePath::Interpolation::kLinear, loop);
}

Result<EyePath> load_eye_path(const std::filesystem::path& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_eye_path(*text, path.string());
}

}  // namespace fog
