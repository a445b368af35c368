#include "fog/reconstruction/simulation.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <random>
#include <thread>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "fog/core/units.hpp"

namespace fog::reconstruction {
namespace {

namespace fs = std::filesystem;

constexpr int kChaikinIterations = 4;
constexpr double kHeadingBaseM = 0.05;  // heading from the path tangent over +-5 cm
constexpr double kImageNoiseDn = 2.0;   // camera read noise, grey levels (1 sigma)
constexpr int kLmsBeams = 361;
constexpr double kLmsStepDeg = 0.5;

// Waypoints through the building's hallway, room A (north), room E (south) and back.
const std::vector<Vec2>& waypoints() {
  static const std::vector<Vec2> w = {{1.5, 0.0},   {3.5, 0.0},   {3.5, 2.2},   {5.3, 2.6},   {5.3, 5.0},
                                      {1.7, 5.0},   {1.7, 2.6},   {3.5, 2.4},   {3.5, 0.0},   {15.0, 0.0},
                                      {15.0, -2.2}, {17.5, -2.5}, {17.5, -4.8}, {12.5, -4.8}, {12.5, -2.5},
                                      {15.0, -2.2}, {15.0, 0.0},  {8.0, 0.0},   {6.0, 0.0}};
  return w;
}

struct Path {
  std::vector<Vec2> points;
  std::vector<double> s;  // arc length at each point

  explicit Path(std::vector<Vec2> pts) : points(std::move(pts)) {
    s.resize(points.size());
    s[0] = 0;
    for (size_t i = 1; i < points.size(); ++i) s[i] = s[i - 1] + (points[i] - points[i - 1]).norm();
  }
  double length() const { return s.back(); }
  Vec2 at(double arc) const {
    arc = std::clamp(arc, 0.0, length());
    size_t i = static_cast<size_t>(std::upper_bound(s.begin(), s.end(), arc) - s.begin());
    if (i >= points.size()) return points.back();
    if (i == 0) return points.front();
    double f = (arc - s[i - 1]) / std::max(1e-12, s[i] - s[i - 1]);
    return points[i - 1] + f * (points[i] - points[i - 1]);
  }
  Pose2 pose(double arc) const {
    Vec2 p = at(arc);
    Vec2 d = at(arc + kHeadingBaseM) - at(arc - kHeadingBaseM);
    return {p.x(), p.y(), std::atan2(d.y(), d.x())};
  }
};

Path smoothed_path() {
  std::vector<Vec2> pts = waypoints();
  for (int it = 0; it < kChaikinIterations; ++it) {
    std::vector<Vec2> next{pts.front()};
    for (size_t i = 0; i + 1 < pts.size(); ++i) {
      next.push_back(0.75 * pts[i] + 0.25 * pts[i + 1]);
      next.push_back(0.25 * pts[i] + 0.75 * pts[i + 1]);
    }
    next.push_back(pts.back());
    pts = std::move(next);
  }
  return Path(std::move(pts));
}

LaserSensor lms200(const std::string& name, const std::string& role, const Isometry3& mount,
                   const SimulationOptions& o) {
  LaserSensor s;
  s.name = name;
  s.role = role;
  s.mount = mount;
  s.beam_count = kLmsBeams;
  s.start_angle_rad = deg_to_rad(-90.0);
  s.angle_step_rad = deg_to_rad(kLmsStepDeg);
  s.max_range_m = o.max_range_m;
  s.range_noise_m = o.range_noise_m;
  return s;
}

}  // namespace

std::vector<TimedPose2> default_cart_path(double speed_mps, double step_s) {
  Path path = smoothed_path();
  std::vector<TimedPose2> out;
  double duration = path.length() / speed_mps;
  for (double t = 0; t <= duration; t += step_s) out.push_back({t, path.pose(t * speed_mps)});
  return out;
}

Result<AcquisitionDataset> simulate_acquisition(const fs::path& out_dir, const SimulationOptions& o,
                                                const ProgressFn& progress) {
  if (!(o.speed_mps > 0) || !(o.laser_rate_hz > 0) || !(o.path_fraction > 0 && o.path_fraction <= 1) ||
      o.panorama_size_px < 16 || o.panorama_count < 0 || !(o.max_range_m > 0) || !(o.range_noise_m >= 0)) {
    return Error(
        "simulate_acquisition: options out of range (speed, rate, path fraction in (0, 1], "
        "panorama size >= 16, max range > 0)");
  }
  std::error_code ec;
  fs::create_directories(out_dir / "panoramas", ec);
  if (ec) return Error(out_dir.string() + ": cannot create folder: " + ec.message());

  AcquisitionDataset ds;
  ds.dir = out_dir;
  ds.description = "simulated acquisition run through the synthetic building (fogscreen simulate-acquisition)";
  // Platform calibration: L1 horizontal at the front, L2 (upper half) and L3 (lower half) scanning
  // the plane across the direction of travel, C1 on a mast. Rotations as in acquisition.json.
  ds.lasers.push_back(lms200("L1", "localization", make_transform({0.30, 0.0, 0.35}, {0, 0, 0}), o));
  ds.lasers.push_back(lms200("L2", "geometry", make_transform({-0.10, 0.0, 1.10}, {0, -90, 0}), o));
  ds.lasers.push_back(lms200("L3", "geometry", make_transform({-0.16, 0.0, 1.00}, {180, 90, 0}), o));
  PanoramicCamera cam;
  cam.model = PanoramicCameraModel::make_default(o.panorama_size_px, o.panorama_size_px);
  cam.model.azimuth_offset_rad = 0;
  cam.mount = make_transform({0.0, 0.0, 1.60}, {0, 0, 0});

  ds.ground_truth.geometry = make_synthetic_building();
  const SyntheticScene& scene = *ds.ground_truth.geometry;
  Path path = smoothed_path();
  double duration = o.path_fraction * path.length() / o.speed_mps;
  auto cart_at = [&](double t) { return path.pose(std::clamp(t, 0.0, duration) * o.speed_mps); };

  std::mt19937 rng(o.seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  double period = 1.0 / o.laser_rate_hz;
  size_t sweeps = static_cast<size_t>(std::floor(duration / period)) + 1;
  // L2/L3 sweep out of phase with L1, as unsynchronised scanners do.
  const double phase[3] = {0.0, period / 3, 2 * period / 3};
  for (size_t k = 0; k < sweeps; ++k) {
    for (size_t si = 0; si < ds.lasers.size(); ++si) {
      auto& sensor = ds.lasers[si];
      double t = k * period + phase[si];
      if (t > duration) continue;
      Pose2 cart = cart_at(t);
      if (si == 0) ds.ground_truth.trajectory.push_back({t, cart});
      Isometry3 world_sensor = cart_to_world(cart) * sensor.mount;
      LaserScan scan;
      scan.stamp_s = t;
      scan.range_m.resize(static_cast<size_t>(sensor.beam_count), 0.f);
      for (int b = 0; b < sensor.beam_count; ++b) {
        double a = sensor.beam_angle(b);
        Vec3 dir = world_sensor.linear() * Vec3(std::cos(a), std::sin(a), 0);
        auto hit = scene.raycast(world_sensor.translation(), dir, o.max_range_m);
        double n = noise(rng);
        double drop = uniform(rng);
        if (!hit || drop < o.dropout) continue;
        double r = hit->distance_m + o.range_noise_m * n;
        if (o.range_step_m > 0) r = std::round(r / o.range_step_m) * o.range_step_m;
        if (r > 0 && r < o.max_range_m) scan.range_m[static_cast<size_t>(b)] = static_cast<float>(r);
      }
      sensor.scans.push_back(std::move(scan));
    }
    if (progress && k % 200 == 0) progress(0.3 * k / sweeps, "laser scans");
  }

  // Panoramas at evenly spaced times, rendered row-parallel (each row owns its pixels).
  int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const auto& model = cam.model;
  for (int p = 0; p < o.panorama_count; ++p) {
    double t = o.panorama_count == 1 ? duration / 2 : duration * (p + 0.5) / o.panorama_count;
    Isometry3 world_cam = cart_to_world(cart_at(t)) * cam.mount;
    cv::Mat image(model.height_px, model.width_px, CV_8UC3, cv::Scalar(0, 0, 0));
    std::atomic<int> next_row{0};
    auto worker = [&](uint32_t seed) {
      std::mt19937 local(seed);
      std::normal_distribution<double> pixel_noise(0.0, kImageNoiseDn);
      for (int v = next_row++; v < model.height_px; v = next_row++) {
        auto* row = image.ptr<cv::Vec3b>(v);
        for (int u = 0; u < model.width_px; ++u) {
          auto ray = model.pixel_to_ray(u, v);
          if (!ray) continue;
          Vec3 dir = world_cam.linear() * *ray;
          auto hit = scene.raycast(world_cam.translation(), dir, 1e3);
          std::array<uint8_t, 3> rgb{128, 128, 128};
          double shade = 1.0;
          if (hit) {
            rgb = scene.color_at(*hit);
            const auto& q = scene.quads[static_cast<size_t>(hit->quad)];
            double cosine = std::abs(q.edge_u.cross(q.edge_v).normalized().dot(dir));
            shade = 0.7 + 0.3 * cosine;  // soft ambient + headlight-like term: no black faces
          }
          for (int c = 0; c < 3; ++c) {
            double val = rgb[static_cast<size_t>(c)] * shade + pixel_noise(local);
            row[u][2 - c] = static_cast<uint8_t>(std::clamp(val, 0.0, 255.0));  // OpenCV stores BGR
          }
        }
      }
    };
    std::vector<std::thread> pool;
    for (int i = 1; i < threads; ++i) pool.emplace_back(worker, o.seed * 1000u + static_cast<uint32_t>(p * 64 + i));
    worker(o.seed * 1000u + static_cast<uint32_t>(p * 64));
    for (auto& th : pool) th.join();
    char name[64];
    std::snprintf(name, sizeof name, "panoramas/pano_%04d.png", p);
    fs::path file = out_dir / name;
    bool written = false;
    try {
      written = cv::imwrite(file.string(), image);
    } catch (const cv::Exception& e) {
      return Error(file.string() + ": cannot write PNG: " + e.what());
    }
    if (!written) return Error(file.string() + ": cannot write PNG");
    cam.frames.push_back({t, file});
    if (progress) progress(0.3 + 0.65 * (p + 1) / o.panorama_count, "panorama " + std::to_string(p + 1));
  }
  if (o.panorama_count > 0) ds.camera = std::move(cam);
  if (auto st = save_acquisition(ds, out_dir); !st) return st.error();
  if (progress) progress(1.0, "saved");
  return ds;
}

}  // namespace fog::reconstruction
