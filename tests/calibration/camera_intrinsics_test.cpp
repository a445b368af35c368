#include "fog/calibration/camera_intrinsics.hpp"

#include <cmath>

#include <gtest/gtest.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "fog/core/units.hpp"
#include "fog/test/support.hpp"

namespace fog::calibration {
namespace {

constexpr int kWidth = 640;
constexpr int kHeight = 480;
constexpr int kBoardPx = 40;  // pixels per square of the rendered board texture

struct TrueCamera {
  cv::Matx33d k{700, 0, 332, 0, 702, 238, 0, 0, 1};
  cv::Vec<double, 5> dist{-0.12, 0.04, 0.0, 0.0, 0.0};
};

// Renders the board texture as a camera with known intrinsics sees it from a known pose:
// for every (2x supersampled) pixel, undistort to a ray, intersect the board plane, sample.
cv::Mat render_view(const cv::Mat& board_img, const BoardOptions& board, const TrueCamera& cam, double rx_deg,
                    double ry_deg, double rz_deg, cv::Vec3d t) {
  constexpr int kSuper = 2;
  const cv::Vec3d centre(0.5 * (board.squares_x - 2) * board.square_m, 0.5 * (board.squares_y - 2) * board.square_m, 0);
  auto rot = [](int axis, double deg) {
    cv::Vec3d v(0, 0, 0);
    v[axis] = deg_to_rad(deg);
    cv::Matx33d m;
    cv::Rodrigues(v, m);
    return m;
  };
  const cv::Matx33d r = rot(0, rx_deg) * rot(1, ry_deg) * rot(2, rz_deg);
  const cv::Vec3d t_eff = t - r * centre;
  cv::Matx33d hn(r(0, 0), r(0, 1), t_eff[0], r(1, 0), r(1, 1), t_eff[1], r(2, 0), r(2, 1), t_eff[2]);
  const cv::Matx33d hinv = hn.inv();

  std::vector<cv::Point2f> pixels;
  pixels.reserve(static_cast<size_t>(kWidth * kHeight * kSuper * kSuper));
  for (int j = 0; j < kHeight * kSuper; ++j)
    for (int i = 0; i < kWidth * kSuper; ++i)
      pixels.emplace_back(static_cast<float>((i + 0.5) / kSuper - 0.5), static_cast<float>((j + 0.5) / kSuper - 0.5));
  std::vector<cv::Point2f> normalised;
  cv::undistortPoints(pixels, normalised, cam.k, cam.dist, cv::noArray(), cv::noArray(),
                      cv::TermCriteria(cv::TermCriteria::COUNT, 20, 0));
  cv::Mat map_x(kHeight * kSuper, kWidth * kSuper, CV_32F), map_y(kHeight * kSuper, kWidth * kSuper, CV_32F);
  for (int j = 0; j < kHeight * kSuper; ++j)
    for (int i = 0; i < kWidth * kSuper; ++i) {
      const auto& n = normalised[static_cast<size_t>(j * kWidth * kSuper + i)];
      const cv::Vec3d b = hinv * cv::Vec3d(n.x, n.y, 1.0);
      // Board metres -> texture pixels: the inner-corner origin sits 2 squares into the texture.
      map_x.at<float>(j, i) = static_cast<float>(kBoardPx * (2 + b[0] / b[2] / board.square_m) - 0.5);
      map_y.at<float>(j, i) = static_cast<float>(kBoardPx * (2 + b[1] / b[2] / board.square_m) - 0.5);
    }
  cv::Mat hi, out;
  cv::remap(board_img, hi, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar(200));
  cv::resize(hi, out, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_AREA);
  return out;
}

GrayImage to_gray(const cv::Mat& m) {
  GrayImage g;
  g.width = m.cols;
  g.height = m.rows;
  g.pixels.assign(m.datastart, m.dataend);
  return g;
}

struct Pose {
  double rx, ry, rz;
  cv::Vec3d t;
};

const std::vector<Pose>& poses() {
  static const std::vector<Pose> p{
      {0, 0, 0, {0, 0, 0.55}},           {25, 0, 5, {-0.08, -0.06, 0.5}},   {-25, 10, -5, {0.08, 0.06, 0.5}},
      {0, 30, 0, {0.09, -0.07, 0.6}},    {10, -30, 10, {-0.09, 0.07, 0.6}}, {-20, -20, 0, {0.1, -0.05, 0.55}},
      {20, 20, -10, {-0.1, 0.05, 0.55}}, {30, -10, 0, {0.0, 0.09, 0.65}},   {-30, 15, 5, {0.0, -0.09, 0.65}},
      {5, 35, 0, {-0.05, 0.0, 0.6}},     {-10, -35, -5, {0.05, 0.0, 0.6}},  {15, 5, 30, {0.0, 0.0, 0.7}}};
  return p;
}

TEST(CameraIntrinsics, ChessboardRecoversKnownIntrinsics) {
  BoardOptions board;  // 10x7 squares of 25 mm
  auto tex = render_board(board, kBoardPx);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  const cv::Mat board_img(tex->height, tex->width, CV_8UC1, tex->pixels.data());
  const TrueCamera cam;
  CameraCalibrator calib(board);
  for (const auto& p : poses()) {
    const auto d = calib.add_view(to_gray(render_view(board_img, board, cam, p.rx, p.ry, p.rz, p.t)));
    EXPECT_TRUE(d.found) << d.message;
  }
  ASSERT_GE(calib.views(), 10);
  auto res = calib.calibrate();
  ASSERT_TRUE(res.ok()) << res.error().message;
  const auto& in = res->intrinsics;
  EXPECT_LT(in.reprojection_error_px, 0.3);
  EXPECT_NEAR(in.fx(), 700, 7);  // 1 %
  EXPECT_NEAR(in.fy(), 702, 7);
  EXPECT_NEAR(in.cx(), 332, 5);  // pixels
  EXPECT_NEAR(in.cy(), 238, 5);
  ASSERT_EQ(in.distortion.size(), 5u);
  EXPECT_NEAR(in.distortion[0], -0.12, 0.03);
  EXPECT_EQ(in.image_width, kWidth);
  EXPECT_EQ(in.image_height, kHeight);
  EXPECT_EQ(res->per_view_error_px.size(), static_cast<size_t>(calib.views()));

  fog::test::TempDir dir;
  auto written = in;
  written.camera = "/dev/video0";
  ASSERT_TRUE(write_camera_intrinsics(dir / "camera.yaml", written).ok());
  auto back = read_camera_intrinsics(dir / "camera.yaml");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_DOUBLE_EQ(back->fx(), in.fx());
  EXPECT_EQ(back->distortion, in.distortion);
  EXPECT_EQ(back->camera, "/dev/video0");
  EXPECT_EQ(back->image_width, kWidth);
  // OpenCV's own reader sees the standard keys.
  cv::FileStorage fs((dir / "camera.yaml").string(), cv::FileStorage::READ);
  cv::Mat k;
  fs["camera_matrix"] >> k;
  EXPECT_DOUBLE_EQ(k.at<double>(0, 0), in.fx());
}

TEST(CameraIntrinsics, CoverageHintNamesEmptyRegions) {
  BoardOptions board;
  auto tex = render_board(board, kBoardPx);
  ASSERT_TRUE(tex.ok());
  const cv::Mat board_img(tex->height, tex->width, CV_8UC1, tex->pixels.data());
  CameraCalibrator calib(board);
  // Board far away, only in the image's left part.
  for (const auto& p :
       std::vector<Pose>{{0, 0, 0, {-0.25, 0, 1.2}}, {20, 0, 0, {-0.25, -0.1, 1.2}}, {-20, 10, 0, {-0.25, 0.1, 1.2}}}) {
    EXPECT_TRUE(calib.add_view(to_gray(render_view(board_img, board, TrueCamera{}, p.rx, p.ry, p.rz, p.t))).found);
  }
  const auto uncovered = calib.uncovered_regions();
  EXPECT_NE(std::find(uncovered.begin(), uncovered.end(), "right"), uncovered.end());
  EXPECT_EQ(std::find(uncovered.begin(), uncovered.end(), "left"), uncovered.end());
  auto few = calib.calibrate(5);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.error().message.find("3 views"), std::string::npos) << few.error().message;
  auto res = calib.calibrate(3);
  ASSERT_TRUE(res.ok()) << res.error().message;
  EXPECT_NE(res->coverage_hint.find("right"), std::string::npos) << res->coverage_hint;
}

TEST(CameraIntrinsics, CharucoViewsCalibrate) {
  BoardOptions board;
  board.kind = BoardKind::kCharuco;
  board.squares_x = 7;
  board.squares_y = 5;
  board.square_m = 0.04;
  board.marker_m = 0.03;
  auto tex = render_board(board, kBoardPx);
  ASSERT_TRUE(tex.ok()) << tex.error().message;
  const cv::Mat board_img(tex->height, tex->width, CV_8UC1, tex->pixels.data());
  CameraCalibrator calib(board);
  // The rendering's texture-to-metres mapping need not match the board's own object frame: any
  // in-plane offset or flip between the two is absorbed by the view's pose, not the intrinsics.
  int found = 0;
  for (const auto& p : poses()) {
    const cv::Vec3d t = p.t + cv::Vec3d(0, 0, 0.15);  // a larger board: a little further away
    const auto d = calib.add_view(to_gray(render_view(board_img, board, TrueCamera{}, p.rx, p.ry, p.rz, t)));
    found += d.found ? 1 : 0;
  }
  ASSERT_GE(found, 8);
  auto res = calib.calibrate();
  ASSERT_TRUE(res.ok()) << res.error().message;
  EXPECT_LT(res->intrinsics.reprojection_error_px, 0.5);
  EXPECT_NEAR(res->intrinsics.fx(), 700, 14);  // 2 %
  EXPECT_NEAR(res->intrinsics.cx(), 332, 8);
}

TEST(CameraIntrinsics, RefusesBadBoardsAndImages) {
  BoardOptions square;
  square.squares_x = square.squares_y = 8;
  EXPECT_FALSE(check_board(square).ok());
  BoardOptions dict;
  dict.kind = BoardKind::kCharuco;
  dict.dictionary = "DICT_4X4_51";
  auto s = check_board(dict);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("DICT_4X4_51"), std::string::npos);

  CameraCalibrator calib(BoardOptions{});
  GrayImage broken{10, 10, std::vector<uint8_t>(5)};
  EXPECT_FALSE(calib.add_view(broken).found);
  GrayImage blank{kWidth, kHeight, std::vector<uint8_t>(kWidth * kHeight, 128)};
  const auto d = calib.add_view(blank);
  EXPECT_FALSE(d.found);
  EXPECT_EQ(d.message, "chessboard not found");
  fog::test::TempDir dir;
  fog::test::write_text(dir / "not_an_image.png", "hello");
  EXPECT_FALSE(calib.add_view_file(dir / "not_an_image.png").ok());
}

TEST(CameraIntrinsics, ReadRefusesMalformedFiles) {
  fog::test::TempDir dir;
  auto expect_error = [&](const std::string& name, const std::string& text, const std::string& needle) {
    fog::test::write_text(dir / name, text);
    auto r = read_camera_intrinsics(dir / name);
    ASSERT_FALSE(r.ok()) << name;
    EXPECT_NE(r.error().message.find(needle), std::string::npos) << r.error().message;
    EXPECT_NE(r.error().message.find(name), std::string::npos) << r.error().message;
  };
  expect_error("garbage.yaml", "%YAML:1.0\n---\ncamera_matrix: [1, 2\n", "");
  expect_error("missing.yaml", "%YAML:1.0\n---\nimage_width: 640\n", "camera_matrix: missing");
  expect_error(
      "shape.yaml",
      "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 2\n   cols: 2\n   dt: d\n   data: [1, 0, 0, 1]\n",
      "3x3");
  expect_error("future.yaml",
               "%YAML:1.0\n---\nfog_version: 9\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
               "   data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n",
               "fog_version");
  expect_error("focal.yaml",
               "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
               "   data: [0, 0, 320, 0, 500, 240, 0, 0, 1]\n",
               "focal");
  EXPECT_FALSE(read_camera_intrinsics(dir / "absent.yaml").ok());
  // An OpenCV-sample style file without our extra keys reads fine.
  fog::test::write_text(dir / "plain.yaml",
                        "%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n"
                        "   data: [500, 0, 320, 0, 500, 240, 0, 0, 1]\n");
  auto plain = read_camera_intrinsics(dir / "plain.yaml");
  ASSERT_TRUE(plain.ok()) << plain.error().message;
  EXPECT_TRUE(plain->distortion.empty());
}

}  // namespace
}  // namespace fog::calibration
