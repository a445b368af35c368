// Synthesised camera images of an ArUco marker at a known pose (test and bench helper): the marker,
// on a white card, is drawn with cv::aruco::drawMarker, projected through known intrinsics by a
// homography at 4x resolution, box-filtered down (anti-aliased edges like a real sensor), and
// Gaussian noise is added.
#pragma once

#include <random>
#include <vector>

#include <opencv2/aruco.hpp>
#include <opencv2/imgproc.hpp>

#include "fog/core/geometry.hpp"
#include "fog/tracking/camera.hpp"

namespace fog::tracking::test {

struct MarkerScene {
  int width = 640, height = 480;
  CameraIntrinsics k = guess_intrinsics(640, 480, 60);
  int dictionary = cv::aruco::DICT_4X4_50;
  int id = 0;
  double size_m = 0.15;
  double card_margin = 0.25;  // white border around the marker, as a fraction of its side
  double noise_sigma = 2.0;   // grey levels
  uint8_t background = 90;
  // Marker pose in the camera frame: p_cam = R * p_marker + t (marker frame: x right, y up, z out).
  Mat3 R = Eigen::DiagonalMatrix<double, 3>(1, -1, -1).toDenseMatrix();
  Vec3 t = Vec3(0, 0, 2);
};

// Marker frame that faces the camera, then tilted by yaw (about marker y) and pitch (about x).
inline Mat3 facing_camera(double yaw_deg, double pitch_deg) {
  Mat3 base = Eigen::DiagonalMatrix<double, 3>(1, -1, -1).toDenseMatrix();
  return base * (Eigen::AngleAxisd(yaw_deg * M_PI / 180, Vec3::UnitY()) *
                 Eigen::AngleAxisd(pitch_deg * M_PI / 180, Vec3::UnitX()))
                    .toRotationMatrix();
}

// Several markers in one image (each scene's marker, id and pose; the first scene's camera,
// image size, background and noise).
inline cv::Mat render_marker_scenes(const std::vector<MarkerScene>& scenes, unsigned seed = 1) {
  constexpr int kSuper = 4;
  constexpr int kMarkerPx = 600;
  const MarkerScene& first = scenes.front();
  cv::Mat big(first.height * kSuper, first.width * kSuper, CV_8UC1, cv::Scalar(first.background));
  for (const MarkerScene& s : scenes) {
    cv::Mat marker;
    cv::aruco::drawMarker(cv::aruco::getPredefinedDictionary(s.dictionary), s.id, kMarkerPx, marker, 1);
    int margin = int(kMarkerPx * s.card_margin);
    cv::Mat card(kMarkerPx + 2 * margin, kMarkerPx + 2 * margin, CV_8UC1, cv::Scalar(255));
    marker.copyTo(card(cv::Rect(margin, margin, kMarkerPx, kMarkerPx)));
    // Card corners in the marker frame (metres) and in the card image (pixel edges at -0.5).
    double half = s.size_m / 2 * (1 + 2 * s.card_margin);
    Vec3 obj[4] = {{-half, half, 0}, {half, half, 0}, {half, -half, 0}, {-half, -half, 0}};
    double e = card.cols - 0.5;
    std::vector<cv::Point2f> src = {{-0.5f, -0.5f}, {float(e), -0.5f}, {float(e), float(e)}, {-0.5f, float(e)}};
    std::vector<cv::Point2f> dst;
    for (auto& p : obj) {
      Vec3 c = s.R * p + s.t;
      double u = first.k.fx * c.x() / c.z() + first.k.cx, v = first.k.fy * c.y() / c.z() + first.k.cy;
      // Super-sampled image: pixel centre i*kSuper + (kSuper-1)/2 is the centre of pixel i.
      dst.emplace_back(float((u + 0.5) * kSuper - 0.5), float((v + 0.5) * kSuper - 0.5));
    }
    cv::warpPerspective(card, big, cv::getPerspectiveTransform(src, dst), big.size(), cv::INTER_LINEAR,
                        cv::BORDER_TRANSPARENT);
  }
  cv::Mat img;
  cv::resize(big, img, cv::Size(first.width, first.height), 0, 0, cv::INTER_AREA);
  cv::Mat noise(img.size(), CV_16SC1);
  cv::theRNG().state = seed;
  cv::randn(noise, 0, first.noise_sigma);
  cv::Mat out;
  img.convertTo(out, CV_16SC1);
  out += noise;
  out.convertTo(out, CV_8UC1);  // saturates
  return out;
}

inline cv::Mat render_marker_scene(const MarkerScene& s, unsigned seed = 1) { return render_marker_scenes({s}, seed); }

}  // namespace fog::tracking::test
