// Graph-cut stereo between panoramas (Fleck et al.): the reference mirror image is resampled on an
// azimuth x elevation grid (rows = concentric circles of the mirror image); every depth label is a
// sphere around the reference centre, and a cell's candidate in a neighbour panorama is where the
// sphere point on its ray is imaged, i.e. a point of its epipolar curve. The SSD window is taken
// on the reference grid and warped through the same sphere into the neighbour, which rectifies it
// and scales it for the local zoom of the mirror.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <thread>

#include <opencv2/imgproc.hpp>

#include "fog/core/log.hpp"
#include "fog/core/units.hpp"
#include "fog/reconstruction/stereo_flow.hpp"

namespace fog::reconstruction::stereo {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// Gaussian pre-blur of the mirror images before resampling (px): the outer ring is sampled a few
// pixels apart along the azimuth, and unfiltered sampling there aliases the texture.
constexpr double kPreBlurSigmaPx = 1.0;
// A window counts only when at least this share of its cells project into the neighbour.
constexpr float kMinWindowCoverage = 0.5f;
constexpr int kMinLabels = 8;

cv::Mat to_float_mat(const Image8& image, bool blur) {
  cv::Mat packed(image.height, image.width, CV_8UC(image.channels), const_cast<uint8_t*>(image.data.data()));
  cv::Mat f;
  packed.convertTo(f, CV_32F);
  if (blur) cv::GaussianBlur(f, f, cv::Size(0, 0), kPreBlurSigmaPx);
  return f;
}

struct Grid {
  int width = 0, height = 0;
  std::vector<Vec3> rays_camera;
  cv::Mat map_x, map_y;  // reference image pixel of each cell
};

Result<Grid> make_grid(const PanoramicCameraModel& model, const PanoramicStereoOptions& o) {
  if (Status s = model.validate(); !s) return s.error();
  const double el_max = model.max_elevation_rad();
  const double el_min = model.min_elevation_rad();
  const double step = deg_to_rad(o.elevation_step_deg);
  Grid g;
  g.width = o.azimuth_samples;
  g.height = static_cast<int>(std::floor((el_max - el_min) / step));
  if (g.width < 16 || g.height < 4)
    return Error("stereo: the panorama grid is too small (azimuth_samples, elevation_step_deg)");
  g.rays_camera.resize(static_cast<size_t>(g.width) * g.height);
  g.map_x.create(g.height, g.width, CV_32F);
  g.map_y.create(g.height, g.width, CV_32F);
  for (int k = 0; k < g.height; ++k) {
    const double el = el_max - (k + 0.5) * step;
    for (int j = 0; j < g.width; ++j) {
      const double az = 2 * kPi * (j + 0.5) / g.width;
      const Vec3 ray(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
      g.rays_camera[static_cast<size_t>(k) * g.width + j] = ray;
      const std::optional<Vec2> px = model.ray_to_pixel(ray);
      g.map_x.at<float>(k, j) = px ? static_cast<float>((*px)(0)) : -1.f;
      g.map_y.at<float>(k, j) = px ? static_cast<float>((*px)(1)) : -1.f;
    }
  }
  return g;
}

Status check_image(const PanoramicCameraModel& model, const Image8* image, const char* what) {
  if (image == nullptr || image->data.empty()) return Error(std::string("stereo: ") + what + " image is missing");
  if (image->width != model.width_px || image->height != model.height_px) {
    return Error(std::string("stereo: ") + what + " image is " + std::to_string(image->width) + "x" +
                 std::to_string(image->height) + ", the camera model says " + std::to_string(model.width_px) + "x" +
                 std::to_string(model.height_px));
  }
  return Status::Ok();
}

int thread_count(int requested) {
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return requested > 0 ? requested : hw;
}

// Runs fn(label) for all labels on up to `threads` threads.
template <class Fn>
void parallel_labels(int labels, int threads, Fn&& fn) {
  const int n = std::min(labels, threads);
  if (n <= 1) {
    for (int l = 0; l < labels; ++l) fn(l);
    return;
  }
  std::vector<std::thread> pool;
  for (int t = 0; t < n; ++t) {
    pool.emplace_back([&, t] {
      for (int l = t; l < labels; l += n) fn(l);
    });
  }
  for (auto& th : pool) th.join();
}

// Fills NaN runs of one circle (wrapping around) no longer than max_run, by linear interpolation
// between the valid cells at both ends; `keep` cells (removed on purpose) are never filled.
size_t fill_circle(float* row, const uint8_t* keep, int width, int max_run) {
  size_t filled = 0;
  int first_valid = -1;
  for (int j = 0; j < width; ++j) {
    if (!std::isnan(row[j])) {
      first_valid = j;
      break;
    }
  }
  if (first_valid < 0) return 0;
  int j = first_valid;
  for (int visited = 0; visited < width;) {
    const int next = (j + 1) % width;
    if (!std::isnan(row[next])) {
      j = next;
      ++visited;
      continue;
    }
    int run = 0;
    bool fillable = true;
    int k = next;
    while (std::isnan(row[k]) && run < width) {
      fillable = fillable && !keep[k];
      k = (k + 1) % width;
      ++run;
    }
    if (fillable && run <= max_run) {
      const float a = row[j], b = row[k];
      for (int i = 1; i <= run; ++i) {
        row[(j + i) % width] = a + (b - a) * static_cast<float>(i) / static_cast<float>(run + 1);
      }
      filled += run;
    }
    visited += run + 1;
    j = k;
  }
  return filled;
}

}  // namespace

Result<PanoramicDepth> match_panoramic(const PanoramicCameraModel& model, const PosedPanorama& reference,
                                       const std::vector<PosedPanorama>& neighbours, const PanoramicStereoOptions& o) {
  if (neighbours.empty()) return Error("stereo: a reference panorama needs at least one neighbour");
  if (!(o.min_distance_m > 0) || !(o.max_distance_m > o.min_distance_m)) {
    return Error("stereo: need 0 < min_distance_m < max_distance_m");
  }
  if (Status s = check_image(model, reference.image, "reference"); !s) return s.error();
  for (const PosedPanorama& n : neighbours) {
    if (Status s = check_image(model, n.image, "neighbour"); !s) return s.error();
    if (n.image->channels != reference.image->channels) return Error("stereo: panoramas differ in channels");
  }
  Result<Grid> grid = make_grid(model, o);
  if (!grid) return grid.error();
  const int width = grid->width, height = grid->height;
  const size_t cells = static_cast<size_t>(width) * height;
  const int channels = reference.image->channels;

  PanoramicDepth depth;
  depth.width = width;
  depth.height = height;
  depth.origin_world = reference.camera_to_world.translation();
  depth.rays_world.resize(cells);
  const Mat3 rot = reference.camera_to_world.linear();
  for (size_t p = 0; p < cells; ++p) depth.rays_world[p] = (rot * grid->rays_camera[p]).normalized();

  // The reference on the grid: blurred (matching) and sharp (colour, edges of the smoothness term).
  cv::Mat ref_match, ref_sharp;
  cv::remap(to_float_mat(*reference.image, true), ref_match, grid->map_x, grid->map_y, cv::INTER_LINEAR,
            cv::BORDER_CONSTANT);
  cv::Mat ref8(reference.image->height, reference.image->width, CV_8UC(channels),
               const_cast<uint8_t*>(reference.image->data.data()));
  cv::remap(ref8, ref_sharp, grid->map_x, grid->map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  Image8 ref_grid{width, height, channels, std::vector<uint8_t>(cells * channels)};
  for (int k = 0; k < height; ++k) {
    std::copy_n(ref_sharp.ptr<uint8_t>(k), static_cast<size_t>(width) * channels,
                ref_grid.data.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(k) * width * channels));
  }
  depth.rgb.resize(cells * 3);
  for (size_t p = 0; p < cells; ++p) {
    for (int c = 0; c < 3; ++c) depth.rgb[p * 3 + c] = ref_grid.data[p * channels + (channels == 3 ? c : 0)];
  }

  // Labels: uniform in inverse distance, about label_step_cells of parallax per step at the
  // widest baseline (parallax angle ~ baseline * d(1/distance) perpendicular to the baseline).
  double baseline = 0;
  for (const PosedPanorama& n : neighbours) {
    baseline = std::max(baseline, (n.camera_to_world.translation() - depth.origin_world).norm());
  }
  const double inv_near = 1.0 / o.min_distance_m, inv_far = 1.0 / o.max_distance_m;
  const double cell_rad = std::min(2 * kPi / width, deg_to_rad(o.elevation_step_deg));
  const double wanted_step = o.label_step_cells * cell_rad / std::max(baseline, 1e-6);
  const int labels = std::clamp(static_cast<int>(std::ceil((inv_near - inv_far) / wanted_step)) + 1, kMinLabels,
                                std::max(o.max_labels, kMinLabels));
  const double inv_step = (inv_near - inv_far) / (labels - 1);
  depth.labels = labels;

  std::vector<cv::Mat> neighbour_images;
  std::vector<Isometry3> world_to_neighbour;
  for (const PosedPanorama& n : neighbours) {
    neighbour_images.push_back(to_float_mat(*n.image, true));
    world_to_neighbour.push_back(n.camera_to_world.inverse());
  }

  DataCost data{width, height, labels, std::vector<float>(cells * labels, o.truncation)};
  std::vector<uint8_t> covered(cells * labels, 0);  // some neighbour saw the candidate
  const int window = 2 * o.window_radius + 1;
  const float min_count = kMinWindowCoverage * static_cast<float>(window * window);
  parallel_labels(labels, thread_count(o.threads), [&](int l) {
    const double distance = 1.0 / (inv_far + l * inv_step);
    cv::Mat sum_cost(height, width, CV_32F, cv::Scalar(0)), sum_weight(height, width, CV_32F, cv::Scalar(0));
    cv::Mat map_x(height, width, CV_32F), map_y(height, width, CV_32F), diff(height, width, CV_32F),
        valid(height, width, CV_32F), warped, box_diff, box_valid;
    for (size_t n = 0; n < neighbours.size(); ++n) {
      for (int k = 0; k < height; ++k) {
        for (int j = 0; j < width; ++j) {
          const size_t p = static_cast<size_t>(k) * width + j;
          const Vec3 x = world_to_neighbour[n] * (depth.origin_world + distance * depth.rays_world[p]);
          const std::optional<Vec2> px = model.ray_to_pixel(x);
          const bool inside = px && grid->map_x.at<float>(k, j) >= 0;
          map_x.at<float>(k, j) = inside ? static_cast<float>((*px)(0)) : -1.f;
          map_y.at<float>(k, j) = inside ? static_cast<float>((*px)(1)) : -1.f;
          valid.at<float>(k, j) = inside ? 1.f : 0.f;
        }
      }
      cv::remap(neighbour_images[n], warped, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      for (int k = 0; k < height; ++k) {
        const float* a = ref_match.ptr<float>(k);
        const float* b = warped.ptr<float>(k);
        const float* v = valid.ptr<float>(k);
        float* d = diff.ptr<float>(k);
        for (int j = 0; j < width; ++j) {
          float s = 0;
          for (int c = 0; c < channels; ++c) {
            const float e = a[j * channels + c] - b[j * channels + c];
            s += e * e;
          }
          d[j] = v[j] > 0 ? s / static_cast<float>(channels) : 0.f;
        }
      }
      // Unnormalised box sums, so windows partly outside the neighbour's view average what is seen.
      cv::boxFilter(diff, box_diff, CV_32F, cv::Size(window, window), cv::Point(-1, -1), false, cv::BORDER_REFLECT);
      cv::boxFilter(valid, box_valid, CV_32F, cv::Size(window, window), cv::Point(-1, -1), false, cv::BORDER_REFLECT);
      for (int k = 0; k < height; ++k) {
        const float* bd = box_diff.ptr<float>(k);
        const float* bv = box_valid.ptr<float>(k);
        const float* v = valid.ptr<float>(k);
        float* sc = sum_cost.ptr<float>(k);
        float* sw = sum_weight.ptr<float>(k);
        for (int j = 0; j < width; ++j) {
          if (v[j] > 0 && bv[j] >= min_count) {
            sc[j] += std::min(bd[j] / bv[j], o.truncation);
            sw[j] += 1.f;
          }
        }
      }
    }
    for (int k = 0; k < height; ++k) {
      const float* sc = sum_cost.ptr<float>(k);
      const float* sw = sum_weight.ptr<float>(k);
      for (int j = 0; j < width; ++j) {
        const size_t p = static_cast<size_t>(k) * width + j;
        if (sw[j] > 0) {
          data.cost[p * labels + l] = sc[j] / sw[j];
          covered[p * labels + l] = 1;
        }
      }
    }
  });

  const SmoothnessWeights weights = edge_weights(ref_grid, o.smoothness, o.edge_threshold, o.same_surface_factor, true);
  Result<ExpansionResult> solved = minimize_expansion(data, weights, o.expansion);
  if (!solved) return solved.error();
  depth.energy = solved->energy;
  depth.initial_energy = solved->initial_energy;
  depth.cycles = solved->cycles;

  // Post-processing in the paper's order: sub-pixel, epipoles, floor, holes.
  depth.distance_m.assign(cells, kNaN);
  std::vector<uint8_t> removed(cells, 0);
  const float unreliable_cost = o.unreliable_cost_fraction * o.truncation;
  const double cos_exclusion = std::cos(deg_to_rad(o.epipole_exclusion_deg));
  std::vector<Vec3> baselines;
  for (const PosedPanorama& n : neighbours) {
    baselines.push_back((n.camera_to_world.translation() - depth.origin_world).normalized());
  }
  for (int k = 0; k < height; ++k) {
    for (int j = 0; j < width; ++j) {
      const size_t p = static_cast<size_t>(k) * width + j;
      const int l = solved->labels[p];
      if (grid->map_x.at<float>(k, j) < 0 || !covered[p * labels + l] || data.cost[p * labels + l] > unreliable_cost) {
        ++depth.unreliable;
        continue;
      }
      bool near_epipole = false;
      for (const Vec3& b : baselines)
        near_epipole = near_epipole || std::abs(b.dot(depth.rays_world[p])) > cos_exclusion;
      if (near_epipole) {
        removed[p] = 1;
        ++depth.removed_epipole;
        continue;
      }
      const double offset = o.subpixel ? subpixel_offset(data, j, k, l) : 0.0;
      const double inv = inv_far + (l + offset) * inv_step;
      double t = 1.0 / inv;
      if (o.floor_correction && depth.rays_world[p].z() < 0) {
        const double z = depth.origin_world.z() + t * depth.rays_world[p].z();
        if (z < o.floor_tolerance_m) {
          t = -depth.origin_world.z() / depth.rays_world[p].z();
          ++depth.floor_snapped;
        }
      }
      depth.distance_m[p] = static_cast<float>(t);
    }
  }
  const int max_run = static_cast<int>(std::floor(o.max_hole_deg / 360.0 * width));
  if (max_run > 0) {
    for (int k = 0; k < height; ++k) {
      depth.holes_filled += fill_circle(&depth.distance_m[static_cast<size_t>(k) * width],
                                        &removed[static_cast<size_t>(k) * width], width, max_run);
    }
  }
  return depth;
}

scenes::Model depth_to_model(const PanoramicDepth& depth) {
  scenes::Model model;
  const size_t cells = depth.distance_m.size();
  for (size_t p = 0; p < cells; ++p) {
    const float t = depth.distance_m[p];
    if (std::isnan(t)) continue;
    const Vec3 x = depth.origin_world + static_cast<double>(t) * depth.rays_world[p];
    for (int i = 0; i < 3; ++i) model.positions.push_back(static_cast<float>(x(i)));
    for (int c = 0; c < 3; ++c) model.colors.push_back(depth.rgb[p * 3 + c]);
    model.colors.push_back(255);
  }
  model.recompute_bounds();
  return model;
}

}  // namespace fog::reconstruction::stereo
