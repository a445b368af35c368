// The "laser" reconstruction flow: L2/L3 sweeps -> world points with the L1 poses, coloured from
// the panoramas (nearest in time first) behind a per-panorama depth buffer of the whole cloud.
#include "fog/reconstruction/laser_flow.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <optional>
#include <thread>

#include "fog/core/log.hpp"
#include "fog/core/units.hpp"
#include "fog/reconstruction/stereo.hpp"

namespace fog::reconstruction::laser {
namespace {

constexpr double kSplatFootprintM = 0.03;  // a point's size for the depth buffer (~ beam spacing at 3 m)
constexpr int kMaxSplatBins = 3;           // a near point covers at most +-3 bins
constexpr double kMinTriangleArea = 1e-7;  // m^2: a standing cart sweeps the same line twice

// One sweep of a geometry laser placed in the world.
struct Sweep {
  double stamp_s = 0;
  size_t first_vertex = 0;              // its points are [first_vertex, first_vertex + count)
  std::vector<int32_t> vertex_of_beam;  // -1 = no point for that beam
  std::array<int, 8> candidates{};      // panorama indices nearest in time, best first
  int candidate_count = 0;
};

struct Cloud {
  std::vector<Vec3> points;
  std::vector<float> range;                // of each point from its scanner
  std::vector<std::vector<Sweep>> sweeps;  // per geometry laser, in time order
};

// Depth buffer of one panorama: nearest distance per azimuth x elevation bin.
struct DepthBuffer {
  int width = 0, height = 0;
  double bin_rad = 0, min_elevation = 0;
  std::vector<float> depth;
  std::optional<std::pair<int, int>> bin(const Vec3& d) const {
    const double az = std::atan2(d.y(), d.x());
    const double el = std::atan2(d.z(), std::hypot(d.x(), d.y()));
    const int u = static_cast<int>(std::floor((az + M_PI) / bin_rad));
    const int v = static_cast<int>(std::floor((el - min_elevation) / bin_rad));
    if (v < 0 || v >= height) return std::nullopt;
    return std::make_pair(((u % width) + width) % width, v);
  }
};

std::array<uint8_t, 3> sample(const stereo::Image8& image, const Vec2& uv) {
  const double u = std::clamp(uv.x(), 0.0, image.width - 1.0), v = std::clamp(uv.y(), 0.0, image.height - 1.0);
  const int x0 = static_cast<int>(u), y0 = static_cast<int>(v);
  const int x1 = std::min(x0 + 1, image.width - 1), y1 = std::min(y0 + 1, image.height - 1);
  const double fx = u - x0, fy = v - y0;
  std::array<uint8_t, 3> out{};
  for (int c = 0; c < 3; ++c) {
    const int ch = image.channels >= 3 ? c : 0;
    const double value = (1 - fy) * ((1 - fx) * image.at(x0, y0, ch) + fx * image.at(x1, y0, ch)) +
                         fy * ((1 - fx) * image.at(x0, y1, ch) + fx * image.at(x1, y1, ch));
    out[static_cast<size_t>(c)] = static_cast<uint8_t>(std::clamp(std::lround(value), 0L, 255L));
  }
  return out;
}

Cloud project_sweeps(const AcquisitionDataset& ds, const std::vector<TimedPose2>& trajectory,
                     const LaserFlowOptions& o) {
  Cloud cloud;
  for (const auto& laser : ds.lasers) {
    if (laser.role != "geometry") continue;
    std::vector<Sweep>& sweeps = cloud.sweeps.emplace_back();
    const double max_range = std::min(o.max_range_m, std::nextafter(laser.max_range_m, 0.0));
    for (const auto& scan : laser.scans) {
      const std::optional<Pose2> cart = interpolate_pose(trajectory, scan.stamp_s, o.max_pose_gap_s);
      if (!cart) continue;
      const Isometry3 to_world = cart_to_world(*cart) * laser.mount;
      Sweep& s = sweeps.emplace_back();
      s.stamp_s = scan.stamp_s;
      s.first_vertex = cloud.points.size();
      s.vertex_of_beam.assign(scan.range_m.size(), -1);
      for (size_t b = 0; b < scan.range_m.size(); ++b) {
        const double r = scan.range_m[b];
        if (!(r >= o.min_range_m && r <= max_range)) continue;
        const double a = laser.beam_angle(static_cast<int>(b));
        s.vertex_of_beam[b] = static_cast<int32_t>(cloud.points.size());
        cloud.points.push_back(to_world * Vec3(r * std::cos(a), r * std::sin(a), 0.0));
        cloud.range.push_back(static_cast<float>(r));
      }
    }
  }
  return cloud;
}

// Colours every point (RGBA) from the panoramas; returns how many points a panorama saw.
Result<size_t> colorize(const AcquisitionDataset& ds, const std::vector<TimedPose2>& trajectory,
                        const LaserFlowOptions& o, int threads, Cloud& cloud, std::vector<uint8_t>& rgba,
                        const ProgressFn& progress) {
  const PanoramicCamera& camera = *ds.camera;
  const auto& model = camera.model;
  const size_t frames = camera.frames.size();
  std::vector<std::optional<Isometry3>> world_to_camera(frames);
  std::vector<int> usable;
  for (size_t f = 0; f < frames; ++f) {
    const auto cart = interpolate_pose(trajectory, camera.frames[f].stamp_s, o.max_pose_gap_s);
    if (!cart) continue;
    world_to_camera[f] = (cart_to_world(*cart) * camera.mount).inverse();
    usable.push_back(static_cast<int>(f));
  }
  if (usable.empty()) return size_t{0};
  // Candidates of each sweep: the usable panoramas nearest in time.
  const int k = std::clamp(o.color_candidates, 1, 8);
  std::vector<std::vector<std::pair<size_t, size_t>>> sweeps_of_frame(frames);  // (laser, sweep)
  for (size_t l = 0; l < cloud.sweeps.size(); ++l) {
    for (size_t i = 0; i < cloud.sweeps[l].size(); ++i) {
      Sweep& s = cloud.sweeps[l][i];
      std::vector<std::pair<double, int>> by_time;
      for (int f : usable) by_time.push_back({std::abs(camera.frames[static_cast<size_t>(f)].stamp_s - s.stamp_s), f});
      const size_t n = std::min(by_time.size(), static_cast<size_t>(k));
      std::partial_sort(by_time.begin(), by_time.begin() + static_cast<std::ptrdiff_t>(n), by_time.end());
      s.candidate_count = static_cast<int>(n);
      for (size_t c = 0; c < n; ++c) {
        s.candidates[c] = by_time[c].second;
        sweeps_of_frame[static_cast<size_t>(by_time[c].second)].push_back({l, i});
      }
    }
  }
  const size_t n_points = cloud.points.size();
  std::vector<uint8_t> best_rank(n_points, static_cast<uint8_t>(k));  // k = no colour yet
  const double bin = deg_to_rad(std::max(0.05, o.occlusion_bin_deg));
  size_t done = 0;
  for (int f : usable) {
    const auto& sweeps_here = sweeps_of_frame[static_cast<size_t>(f)];
    if (sweeps_here.empty()) continue;
    const Isometry3& to_cam = *world_to_camera[static_cast<size_t>(f)];
    DepthBuffer z;
    z.bin_rad = bin;
    z.min_elevation = model.min_elevation_rad();
    z.width = static_cast<int>(std::ceil(2 * M_PI / bin));
    z.height = static_cast<int>(std::ceil((model.max_elevation_rad() - z.min_elevation) / bin)) + 1;
    z.depth.assign(static_cast<size_t>(z.width) * z.height, std::numeric_limits<float>::infinity());
    // Depth buffer of the whole cloud, split over threads by point ranges, merged by min.
    const int workers = std::max(1, threads);
    std::vector<std::vector<float>> partial(static_cast<size_t>(workers));
    auto splat = [&](int w) {
      std::vector<float>& d = w == 0 ? z.depth : partial[static_cast<size_t>(w)];
      if (w != 0) d.assign(z.depth.size(), std::numeric_limits<float>::infinity());
      const size_t begin = n_points * static_cast<size_t>(w) / workers,
                   end = n_points * static_cast<size_t>(w + 1) / workers;
      for (size_t i = begin; i < end; ++i) {
        const Vec3 c = to_cam * cloud.points[i];
        const double dist = c.norm();
        if (dist > o.max_color_distance_m + 1.0 || dist < 1e-3) continue;
        const auto b = z.bin(c);
        if (!b) continue;
        const int r = std::min(kMaxSplatBins, static_cast<int>(std::atan(kSplatFootprintM / dist) / bin));
        for (int dv = -r; dv <= r; ++dv) {
          const int v = b->second + dv;
          if (v < 0 || v >= z.height) continue;
          for (int du = -r; du <= r; ++du) {
            const int u = ((b->first + du) % z.width + z.width) % z.width;
            float& cell = d[static_cast<size_t>(v) * z.width + u];
            cell = std::min(cell, static_cast<float>(dist));
          }
        }
      }
    };
    std::vector<std::thread> pool;
    for (int w = 1; w < workers; ++w) pool.emplace_back(splat, w);
    splat(0);
    for (auto& t : pool) t.join();
    for (int w = 1; w < workers; ++w) {
      for (size_t i = 0; i < z.depth.size(); ++i) z.depth[i] = std::min(z.depth[i], partial[static_cast<size_t>(w)][i]);
    }
    Result<stereo::Image8> image = stereo::read_image(camera.frames[static_cast<size_t>(f)].file);
    if (!image) return image.error();
    if (image->width != model.width_px || image->height != model.height_px) {
      return Error(camera.frames[static_cast<size_t>(f)].file.string() + ": image is " + std::to_string(image->width) +
                   " x " + std::to_string(image->height) + ", the camera model says " + std::to_string(model.width_px) +
                   " x " + std::to_string(model.height_px));
    }
    for (const auto& [l, si] : sweeps_here) {
      const Sweep& s = cloud.sweeps[l][si];
      int rank = 0;
      while (rank < s.candidate_count && s.candidates[static_cast<size_t>(rank)] != f) ++rank;
      for (int32_t vi : s.vertex_of_beam) {
        if (vi < 0 || best_rank[static_cast<size_t>(vi)] <= rank) continue;
        const Vec3 c = to_cam * cloud.points[static_cast<size_t>(vi)];
        const double dist = c.norm();
        if (dist > o.max_color_distance_m) continue;
        const auto b = z.bin(c);
        if (!b) continue;
        const double nearest = z.depth[static_cast<size_t>(b->second) * z.width + b->first];
        if (dist > nearest + o.occlusion_tolerance_m + o.occlusion_relative * nearest) continue;  // hidden
        const std::optional<Vec2> px = model.ray_to_pixel(c);
        if (!px) continue;
        const auto rgb = sample(*image, *px);
        std::copy(rgb.begin(), rgb.end(), rgba.begin() + 4 * static_cast<std::ptrdiff_t>(vi));
        best_rank[static_cast<size_t>(vi)] = static_cast<uint8_t>(rank);
      }
    }
    ++done;
    if (progress) {
      progress(static_cast<double>(done) / usable.size(),
               "colouring panorama " + std::to_string(done) + "/" + std::to_string(usable.size()));
    }
  }
  size_t seen = 0;
  for (uint8_t r : best_rank) seen += r < k;
  return seen;
}

// Two triangles per quad of neighbouring beams in consecutive sweeps of one scanner.
void mesh_sweeps(const Cloud& cloud, const LaserFlowOptions& o, scenes::Model& model) {
  auto edge_ok = [&](int32_t a, int32_t b) {
    const double limit = o.mesh_max_edge_m + o.mesh_edge_factor * std::max(cloud.range[static_cast<size_t>(a)],
                                                                           cloud.range[static_cast<size_t>(b)]);
    return (cloud.points[static_cast<size_t>(a)] - cloud.points[static_cast<size_t>(b)]).squaredNorm() <= limit * limit;
  };
  auto add = [&](int32_t a, int32_t b, int32_t c) {
    if (!edge_ok(a, b) || !edge_ok(b, c) || !edge_ok(c, a)) return;
    const Vec3& pa = cloud.points[static_cast<size_t>(a)];
    const Vec3 n = (cloud.points[static_cast<size_t>(b)] - pa).cross(cloud.points[static_cast<size_t>(c)] - pa);
    if (0.5 * n.norm() < kMinTriangleArea) return;
    for (int32_t v : {a, b, c}) {
      model.indices.push_back(static_cast<uint32_t>(v));
      for (int k = 0; k < 3; ++k) model.normals[3 * static_cast<size_t>(v) + k] += static_cast<float>(n[k]);
    }
  };
  model.normals.assign(model.positions.size(), 0.f);
  for (const auto& sweeps : cloud.sweeps) {
    for (size_t i = 0; i + 1 < sweeps.size(); ++i) {
      const auto& s0 = sweeps[i].vertex_of_beam;
      const auto& s1 = sweeps[i + 1].vertex_of_beam;
      const size_t beams = std::min(s0.size(), s1.size());
      for (size_t b = 0; b + 1 < beams; ++b) {
        const int32_t v00 = s0[b], v01 = s0[b + 1], v10 = s1[b], v11 = s1[b + 1];
        if (v00 >= 0 && v10 >= 0 && v01 >= 0) add(v00, v10, v01);
        if (v01 >= 0 && v10 >= 0 && v11 >= 0) add(v01, v10, v11);
      }
    }
  }
  for (size_t v = 0; v < model.normals.size(); v += 3) {
    Eigen::Map<Eigen::Vector3f> n(&model.normals[v]);
    const float len = n.norm();
    if (len > 0) n /= len;
  }
}

Result<scenes::Model> flow_entry(const std::filesystem::path& dir, const FlowOptions& flow,
                                 const ProgressFn& progress) {
  Result<LaserFlowOptions> options = parse_laser_options(flow.params);
  if (!options) return options.error();
  if (flow.mesh) options->mesh = true;
  if (flow.threads > 0) options->threads = flow.threads;
  Result<AcquisitionDataset> dataset = load_acquisition(dir);
  if (!dataset) return dataset.error();
  return run_laser_flow(*dataset, *options, progress);
}

const bool kRegistered = register_flow("laser", flow_entry);

}  // namespace

Result<LaserFlowOptions> parse_laser_options(const Json& params) {
  LaserFlowOptions o;
  Diagnostics diag("laser flow params");
  JsonObject obj(params, "", diag);
  obj.get_enum("poses", o.poses, {"localized", "trajectory", "ground_truth"});
  obj.get("trajectory", o.trajectory_file);
  obj.get("align_to_ground_truth", o.align_to_ground_truth);
  obj.get("max_pose_gap_s", o.max_pose_gap_s, false, 0, 1e6);
  obj.get("min_range_m", o.min_range_m, false, 0, 1e3);
  obj.get("max_range_m", o.max_range_m, false, 0.01, 1e4);
  obj.get("color", o.color);
  obj.get("color_candidates", o.color_candidates, false, 1, 8);
  obj.get("occlusion_bin_deg", o.occlusion_bin_deg, false, 0.05, 10);
  obj.get("occlusion_tolerance_m", o.occlusion_tolerance_m, false, 0, 10);
  obj.get("occlusion_relative", o.occlusion_relative, false, 0, 10);
  obj.get("max_color_distance_m", o.max_color_distance_m, false, 0.1, 1e4);
  int grey = o.uncolored_grey;
  obj.get("uncolored_grey", grey, false, 0, 255);
  o.uncolored_grey = static_cast<uint8_t>(grey);
  obj.get("mesh", o.mesh);
  obj.get("threads", o.threads, false, 0, 1024);
  obj.get("mesh_max_edge_m", o.mesh_max_edge_m, false, 0, 10);
  obj.get("mesh_edge_factor", o.mesh_edge_factor, false, 0, 10);
  obj.finish();
  if (!diag.ok()) return diag.to_error();
  if (o.max_range_m <= o.min_range_m) return Error("laser flow params: max_range_m must exceed min_range_m");
  return o;
}

Result<std::vector<TimedPose2>> flow_trajectory(const AcquisitionDataset& ds, const LaserFlowOptions& o,
                                                const ProgressFn& progress) {
  const std::string where = (ds.dir / kAcquisitionFileName).string();
  std::vector<TimedPose2> trajectory;
  if (o.poses == "ground_truth") {
    if (ds.ground_truth.trajectory.empty()) {
      return Error(where + ": ground_truth: no trajectory (use poses = \"localized\")");
    }
    return ds.ground_truth.trajectory;
  }
  if (o.poses == "trajectory") {
    Result<std::vector<TimedPose2>> t = read_trajectory(ds.dir / o.trajectory_file);
    if (!t) return t.error();
    trajectory = std::move(*t);
  } else {
    Result<std::vector<TimedPose2>> t = localize_dataset(ds, o.localization, progress);
    if (!t) return t.error();
    trajectory = std::move(*t);
  }
  if (trajectory.empty()) return Error(where + ": the trajectory is empty");
  if (o.align_to_ground_truth && !ds.ground_truth.trajectory.empty()) {
    std::vector<Pose2> est, ref;
    for (const auto& p : trajectory) {
      if (auto gt = interpolate_pose(ds.ground_truth.trajectory, p.stamp_s, o.max_pose_gap_s)) {
        est.push_back(p.pose);
        ref.push_back(*gt);
      }
    }
    const Pose2 align = align_trajectory(est, ref);
    for (auto& p : trajectory) p.pose = align.compose(p.pose);
  }
  return trajectory;
}

Result<scenes::Model> run_laser_flow(const AcquisitionDataset& ds, const LaserFlowOptions& o,
                                     const ProgressFn& progress) {
  const std::string where = (ds.dir / kAcquisitionFileName).string();
  bool any_geometry = false;
  for (const auto& l : ds.lasers) any_geometry |= l.role == "geometry" && !l.scans.empty();
  if (!any_geometry) return Error(where + ": lasers: no laser with role \"geometry\" has scans");
  const bool localizing = o.poses == "localized";
  const double pose_share = localizing ? 0.6 : 0.05;
  auto sub = [&](double from, double span) -> ProgressFn {
    if (!progress) return {};
    return [=](double f, const std::string& stage) { progress(from + span * f, stage); };
  };
  Result<std::vector<TimedPose2>> trajectory = flow_trajectory(ds, o, sub(0, pose_share));
  if (!trajectory) return trajectory.error();
  if (progress) progress(pose_share, "projecting sweeps");
  Cloud cloud = project_sweeps(ds, *trajectory, o);
  if (cloud.points.empty()) return Error(where + ": no geometry laser return lies within the trajectory and range");

  scenes::Model model;
  const size_t n = cloud.points.size();
  model.positions.resize(3 * n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) model.positions[3 * i + k] = static_cast<float>(cloud.points[i][k]);
  }
  model.colors.assign(4 * n, o.uncolored_grey);
  for (size_t i = 0; i < n; ++i) model.colors[4 * i + 3] = 255;
  size_t colored = 0;
  if (o.color && ds.camera && !ds.camera->frames.empty()) {
    const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    Result<size_t> seen =
        colorize(ds, *trajectory, o, threads, cloud, model.colors, sub(pose_share + 0.05, 0.9 - pose_share));
    if (!seen) return seen.error();
    colored = *seen;
  }
  if (o.mesh) {
    if (progress) progress(0.95, "meshing");
    mesh_sweeps(cloud, o, model);
  }
  model.recompute_bounds();
  model.format = "laser flow";
  model.metadata.push_back("fogscreen laser flow: " + std::to_string(n) + " points (" + std::to_string(colored) +
                           " coloured from panoramas), poses " + o.poses + ", " +
                           std::to_string(model.triangle_count()) + " triangles");
  log().debug("laser flow: {} points, {} coloured, {} triangles", n, colored, model.triangle_count());
  if (progress) progress(1.0, "laser done");
  return model;
}

}  // namespace fog::reconstruction::laser
