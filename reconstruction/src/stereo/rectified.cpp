// The graph-cut matcher on rectified pairs, OpenCV's SGBM for comparison, disparity files and the
// Middlebury-style evaluation.
#include <algorithm>
#include <cmath>
#include <string>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fog/reconstruction/stereo.hpp"

namespace fog::reconstruction::stereo {
namespace {

constexpr double kPngDisparityScale = 256.0;  // 16-bit PNG holds disparity * 256 (KITTI-style)
constexpr int kSgbmDisparityScale = 16;       // StereoSGBM's fixed-point output (4 fractional bits)

// Channel planes as float, so the dissimilarity loops do not convert per access.
std::vector<cv::Mat> float_planes(const Image8& image) {
  cv::Mat packed(image.height, image.width, CV_8UC(image.channels), const_cast<uint8_t*>(image.data.data()));
  std::vector<cv::Mat> planes;
  cv::split(packed, planes);
  for (cv::Mat& plane : planes) plane.convertTo(plane, CV_32F);
  return planes;
}

Status check_pair(const Image8& left, const Image8& right, int max_disparity) {
  if (left.width <= 0 || left.height <= 0 || left.channels <= 0) return Error("stereo: left image is empty");
  if (left.width != right.width || left.height != right.height || left.channels != right.channels) {
    return Error("stereo: left and right images differ in size or channels (" + std::to_string(left.width) + "x" +
                 std::to_string(left.height) + "x" + std::to_string(left.channels) + " vs " +
                 std::to_string(right.width) + "x" + std::to_string(right.height) + "x" +
                 std::to_string(right.channels) + ")");
  }
  if (left.data.size() != static_cast<size_t>(left.width) * left.height * left.channels ||
      right.data.size() != left.data.size()) {
    return Error("stereo: image data size does not match width * height * channels");
  }
  if (max_disparity < 2) return Error("stereo: max_disparity must be >= 2, got " + std::to_string(max_disparity));
  if (max_disparity >= left.width) return Error("stereo: max_disparity must be below the image width");
  return Status::Ok();
}

// Birchfield-Tomasi: distance of `value` to the range spanned by the linear interpolation of
// `row` half a pixel either side of x.
inline float interval_distance(float value, const float* row, int x, int width) {
  const float centre = row[x];
  const float minus = 0.5f * (centre + row[std::max(x - 1, 0)]);
  const float plus = 0.5f * (centre + row[std::min(x + 1, width - 1)]);
  const float lo = std::min({centre, minus, plus});
  const float hi = std::max({centre, minus, plus});
  return std::max({0.f, value - hi, lo - value});
}

}  // namespace

Result<DataCost> rectified_data_cost(const Image8& left, const Image8& right, const MatcherOptions& options) {
  if (Status s = check_pair(left, right, options.max_disparity); !s) return s.error();
  if (options.window_radius < 0) return Error("stereo: window_radius must be >= 0");
  const int width = left.width;
  const int height = left.height;
  const int labels = options.max_disparity;
  const std::vector<cv::Mat> lp = float_planes(left);
  const std::vector<cv::Mat> rp = float_planes(right);
  const float channel_norm = 1.f / static_cast<float>(left.channels);

  DataCost data{width, height, labels, {}};
  data.cost.resize(static_cast<size_t>(width) * height * labels);
  cv::Mat diss(height, width, CV_32F);
  cv::Mat aggregated;
  const int window = 2 * options.window_radius + 1;
  for (int d = 0; d < labels; ++d) {
    for (int y = 0; y < height; ++y) {
      float* out = diss.ptr<float>(y);
      for (int x = 0; x < width; ++x) {
        const int xr = std::max(x - d, 0);
        float sum = 0;
        for (size_t c = 0; c < lp.size(); ++c) {
          const float* lrow = lp[c].ptr<float>(y);
          const float* rrow = rp[c].ptr<float>(y);
          float e;
          if (options.sampling_insensitive) {
            e = std::min(interval_distance(lrow[x], rrow, xr, width), interval_distance(rrow[xr], lrow, x, width));
          } else {
            e = lrow[x] - rrow[xr];
          }
          sum += options.squared ? e * e : std::abs(e);
        }
        out[x] = sum * channel_norm;
      }
    }
    if (window > 1) {
      cv::boxFilter(diss, aggregated, CV_32F, cv::Size(window, window), cv::Point(-1, -1), true, cv::BORDER_REFLECT);
    } else {
      aggregated = diss;
    }
    for (int y = 0; y < height; ++y) {
      const float* a = aggregated.ptr<float>(y);
      float* dst = &data.cost[static_cast<size_t>(y) * width * labels + d];
      for (int x = 0; x < width; ++x) dst[static_cast<size_t>(x) * labels] = std::min(a[x], options.truncation);
    }
  }
  return data;
}

SmoothnessWeights edge_weights(const Image8& image, float smoothness, float edge_threshold, float same_surface_factor,
                               bool wrap_x) {
  const int width = image.width;
  const int height = image.height;
  SmoothnessWeights w;
  w.wrap_x = wrap_x;
  w.right.assign(static_cast<size_t>(width) * height, smoothness);
  w.down.assign(static_cast<size_t>(width) * height, smoothness);
  auto step = [&](int x0, int y0, int x1, int y1) {
    int largest = 0;
    for (int c = 0; c < image.channels; ++c)
      largest = std::max(largest, std::abs(image.at(x0, y0, c) - image.at(x1, y1, c)));
    return static_cast<float>(largest);
  };
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const size_t p = static_cast<size_t>(y) * width + x;
      const int xn = x + 1 < width ? x + 1 : 0;
      if (x + 1 < width || wrap_x) {
        if (step(x, y, xn, y) < edge_threshold) w.right[p] = smoothness * same_surface_factor;
      }
      if (y + 1 < height && step(x, y, x, y + 1) < edge_threshold) w.down[p] = smoothness * same_surface_factor;
    }
  }
  return w;
}

Result<DisparityMap> match_rectified(const Image8& left, const Image8& right, const MatcherOptions& options) {
  Result<DataCost> data = rectified_data_cost(left, right, options);
  if (!data) return data.error();
  const SmoothnessWeights weights =
      edge_weights(left, options.smoothness, options.edge_threshold, options.same_surface_factor);
  Result<ExpansionResult> solved = minimize_expansion(*data, weights, options.expansion);
  if (!solved) return solved.error();
  DisparityMap map;
  map.width = left.width;
  map.height = left.height;
  map.energy = solved->energy;
  map.initial_energy = solved->initial_energy;
  map.cycles = solved->cycles;
  map.converged = solved->converged;
  map.disparity.resize(solved->labels.size());
  for (int y = 0; y < map.height; ++y) {
    for (int x = 0; x < map.width; ++x) {
      const size_t p = static_cast<size_t>(y) * map.width + x;
      const int label = solved->labels[p];
      map.disparity[p] = static_cast<float>(label) + (options.subpixel ? subpixel_offset(*data, x, y, label) : 0.f);
    }
  }
  return map;
}

Result<DisparityMap> match_sgbm(const Image8& left, const Image8& right, int max_disparity, int block_size) {
  if (Status s = check_pair(left, right, max_disparity); !s) return s.error();
  const int cn = left.channels;
  const int disparities = (max_disparity + 15) / 16 * 16;  // SGBM needs a multiple of 16
  cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(0, disparities, block_size, 8 * cn * block_size * block_size,
                             32 * cn * block_size * block_size, 1, 63, 10, 100, 32, cv::StereoSGBM::MODE_SGBM_3WAY);
  auto to_mat = [](const Image8& im) {
    cv::Mat m(im.height, im.width, CV_8UC(im.channels), const_cast<uint8_t*>(im.data.data()));
    return m.clone();
  };
  cv::Mat disp;
  sgbm->compute(to_mat(left), to_mat(right), disp);
  DisparityMap map;
  map.width = left.width;
  map.height = left.height;
  map.disparity.resize(static_cast<size_t>(map.width) * map.height);
  for (int y = 0; y < map.height; ++y) {
    const int16_t* row = disp.ptr<int16_t>(y);
    for (int x = 0; x < map.width; ++x) {
      map.disparity[static_cast<size_t>(y) * map.width + x] =
          row[x] < 0 ? DisparityMap::kUnknown : static_cast<float>(row[x]) / kSgbmDisparityScale;
    }
  }
  return map;
}

Result<Image8> read_image(const std::filesystem::path& path) {
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) return Error(path.string() + ": cannot read the image (missing or not PNG/PGM/JPEG)");
  if (m.depth() != CV_8U) return Error(path.string() + ": only 8-bit images are supported");
  if (m.channels() == 3) {
    cv::cvtColor(m, m, cv::COLOR_BGR2RGB);
  } else if (m.channels() == 4) {
    cv::cvtColor(m, m, cv::COLOR_BGRA2RGB);
  } else if (m.channels() != 1) {
    return Error(path.string() + ": unsupported channel count " + std::to_string(m.channels()));
  }
  Image8 image{m.cols, m.rows, m.channels(), {}};
  image.data.resize(static_cast<size_t>(m.cols) * m.rows * m.channels());
  for (int y = 0; y < m.rows; ++y) {
    std::copy_n(m.ptr<uint8_t>(y), static_cast<size_t>(m.cols) * m.channels(),
                image.data.begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(y) * m.cols * m.channels()));
  }
  return image;
}

Status write_disparity_png(const std::filesystem::path& path, const DisparityMap& map) {
  cv::Mat out(map.height, map.width, CV_16U);
  for (int y = 0; y < map.height; ++y) {
    uint16_t* row = out.ptr<uint16_t>(y);
    for (int x = 0; x < map.width; ++x) {
      const float d = map.at(x, y);
      if (!(d >= 0.f)) {
        row[x] = 0;
      } else {
        // A known disparity of 0 is written as 1/256 so it stays distinct from "unknown".
        row[x] = static_cast<uint16_t>(std::clamp(std::lround(d * kPngDisparityScale), 1L, 65535L));
      }
    }
  }
  try {
    if (!cv::imwrite(path.string(), out)) return Error(path.string() + ": cannot write the PNG");
  } catch (const cv::Exception& e) {
    return Error(path.string() + ": cannot write the PNG: " + e.what());
  }
  return Status::Ok();
}

Result<DisparityMap> read_disparity(const std::filesystem::path& path, double scale) {
  cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (m.empty()) return Error(path.string() + ": cannot read the disparity image");
  if (m.channels() != 1 || (m.depth() != CV_8U && m.depth() != CV_16U)) {
    return Error(path.string() + ": a disparity image must be 8- or 16-bit grey");
  }
  if (!(scale > 0)) return Error(path.string() + ": disparity scale must be > 0");
  cv::Mat values;
  m.convertTo(values, CV_32F);
  DisparityMap map;
  map.width = m.cols;
  map.height = m.rows;
  map.disparity.resize(static_cast<size_t>(m.cols) * m.rows);
  for (int y = 0; y < m.rows; ++y) {
    const float* row = values.ptr<float>(y);
    for (int x = 0; x < m.cols; ++x) {
      map.disparity[static_cast<size_t>(y) * m.cols + x] =
          row[x] > 0 ? static_cast<float>(row[x] / scale) : DisparityMap::kUnknown;
    }
  }
  return map;
}

DisparityScore score_disparity(const DisparityMap& estimate, const DisparityMap& truth, double threshold_px,
                               int border_px) {
  DisparityScore score;
  if (estimate.width != truth.width || estimate.height != truth.height) return score;
  const int width = truth.width;
  size_t bad_all = 0, bad_nonocc = 0, with_estimate = 0;
  double abs_sum = 0;
  std::vector<float> nearest(width);
  for (int y = border_px; y < truth.height - border_px; ++y) {
    // The largest ground-truth disparity landing on each right-image column of this row.
    std::fill(nearest.begin(), nearest.end(), -1.f);
    for (int x = 0; x < width; ++x) {
      const float d = truth.at(x, y);
      if (d < 0) continue;
      const long xr = std::lround(x - d);
      if (xr >= 0 && xr < width) nearest[xr] = std::max(nearest[xr], d);
    }
    for (int x = border_px; x < width - border_px; ++x) {
      const float t = truth.at(x, y);
      if (t < 0) continue;
      const long xr = std::lround(x - t);
      const bool occluded = xr < 0 || xr >= width || t < nearest[xr] - 1.f;
      const float e = estimate.at(x, y);
      bool bad = true;
      if (e >= 0) {
        const double err = std::abs(static_cast<double>(e) - t);
        bad = err > threshold_px;
        abs_sum += err;
        ++with_estimate;
      } else {
        ++score.unknown;
      }
      ++score.scored_all;
      bad_all += bad;
      if (!occluded) {
        ++score.scored_nonocc;
        bad_nonocc += bad;
      }
    }
  }
  if (score.scored_all > 0) score.bad_percent_all = 100.0 * bad_all / score.scored_all;
  if (score.scored_nonocc > 0) score.bad_percent_nonocc = 100.0 * bad_nonocc / score.scored_nonocc;
  if (with_estimate > 0) score.mean_abs_error = abs_sum / with_estimate;
  return score;
}

}  // namespace fog::reconstruction::stereo
