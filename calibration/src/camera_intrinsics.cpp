#include "fog/calibration/camera_intrinsics.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <map>

#include <fmt/format.h>
#include <opencv2/aruco/charuco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "fog/core/config_version.hpp"
#include "fog/core/file.hpp"

namespace fog::calibration {
namespace {

constexpr int kCoverageGrid = 3;                  // the image is split into 3x3 regions for the coverage hint
constexpr double kSubPixelWindowFraction = 0.25;  // cornerSubPix half-window vs. square size in px

const std::map<std::string, int>& dictionaries() {
  static const std::map<std::string, int> names{{"DICT_4X4_50", cv::aruco::DICT_4X4_50},
                                                {"DICT_4X4_100", cv::aruco::DICT_4X4_100},
                                                {"DICT_4X4_250", cv::aruco::DICT_4X4_250},
                                                {"DICT_5X5_50", cv::aruco::DICT_5X5_50},
                                                {"DICT_5X5_100", cv::aruco::DICT_5X5_100},
                                                {"DICT_5X5_250", cv::aruco::DICT_5X5_250},
                                                {"DICT_6X6_50", cv::aruco::DICT_6X6_50},
                                                {"DICT_6X6_250", cv::aruco::DICT_6X6_250},
                                                {"DICT_ARUCO_ORIGINAL", cv::aruco::DICT_ARUCO_ORIGINAL}};
  return names;
}

std::string iso_utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

const char* region_name(int gx, int gy) {
  static const char* names[3][3] = {
      {"top-left", "top", "top-right"}, {"left", "centre", "right"}, {"bottom-left", "bottom", "bottom-right"}};
  return names[gy][gx];
}

}  // namespace

std::string BoardOptions::describe() const {
  if (kind == BoardKind::kChessboard) {
    return fmt::format("chessboard {}x{} squares of {:.1f} mm", squares_x, squares_y, square_m * 1e3);
  }
  return fmt::format("charuco {}x{} squares of {:.1f} mm, markers {:.1f} mm, {}", squares_x, squares_y, square_m * 1e3,
                     marker_m * 1e3, dictionary);
}

Status check_board(const BoardOptions& board) {
  if (board.squares_x < 3 || board.squares_y < 3) {
    return Error(fmt::format("board: {}x{} squares; needs at least 3x3", board.squares_x, board.squares_y));
  }
  if (board.kind == BoardKind::kChessboard && board.squares_x == board.squares_y) {
    return Error("board: a square chessboard is ambiguous under rotation; use different square counts");
  }
  if (!(board.square_m > 0)) return Error("board: square size must be positive");
  if (board.kind == BoardKind::kCharuco) {
    if (!(board.marker_m > 0) || board.marker_m >= board.square_m) {
      return Error("board: the marker size must be positive and smaller than the square size");
    }
    if (dictionaries().find(board.dictionary) == dictionaries().end()) {
      std::string names;
      for (const auto& [name, id] : dictionaries()) names += (names.empty() ? "" : ", ") + name;
      return Error("board: unknown ArUco dictionary '" + board.dictionary + "' (known: " + names + ")");
    }
  }
  return Status::Ok();
}

struct CameraCalibrator::Impl {
  BoardOptions board;
  cv::Ptr<cv::aruco::CharucoBoard> charuco;
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Size image_size{0, 0};
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;

  cv::Size inner() const { return {board.squares_x - 1, board.squares_y - 1}; }

  ViewDetection detect(const cv::Mat& gray) {
    ViewDetection d;
    if (gray.empty()) {
      d.message = "empty image";
      return d;
    }
    if (image_size.width != 0 && gray.size() != image_size) {
      d.message = fmt::format("image is {}x{} but earlier views were {}x{}", gray.cols, gray.rows, image_size.width,
                              image_size.height);
      return d;
    }
    std::vector<cv::Point2f> corners;
    std::vector<cv::Point3f> object;
    if (board.kind == BoardKind::kChessboard) {
      if (!cv::findChessboardCorners(gray, inner(), corners,
                                     cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE)) {
        d.message = "chessboard not found";
        return d;
      }
      // Sub-pixel window: a quarter of the apparent square, at least 3 px.
      const double square_px = cv::norm(corners[0] - corners[1]);
      const int win = std::max(3, static_cast<int>(square_px * kSubPixelWindowFraction));
      cv::cornerSubPix(gray, corners, cv::Size(win, win), cv::Size(-1, -1),
                       cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 40, 0.001));
      for (int y = 0; y < inner().height; ++y)
        for (int x = 0; x < inner().width; ++x)
          object.emplace_back(static_cast<float>(x * board.square_m), static_cast<float>(y * board.square_m), 0.f);
    } else {
      std::vector<std::vector<cv::Point2f>> marker_corners;
      std::vector<int> ids;
      cv::aruco::detectMarkers(gray, dictionary, marker_corners, ids);
      if (ids.size() < 2) {
        d.message = fmt::format("ChArUco: {} markers found, need 2 or more", ids.size());
        return d;
      }
      std::vector<int> corner_ids;
      cv::aruco::interpolateCornersCharuco(marker_corners, ids, gray, charuco, corners, corner_ids);
      // Fewer than 6 corners constrain a view too weakly (and may all lie on one row).
      if (corner_ids.size() < 6) {
        d.message = fmt::format("ChArUco: {} corners interpolated, need 6 or more", corner_ids.size());
        return d;
      }
      for (int id : corner_ids) object.push_back(charuco->chessboardCorners[static_cast<size_t>(id)]);
    }
    image_size = gray.size();
    d.found = true;
    d.corners = static_cast<int>(corners.size());
    object_points.push_back(std::move(object));
    image_points.push_back(std::move(corners));
    return d;
  }
};

CameraCalibrator::CameraCalibrator(BoardOptions board) : impl_(std::make_unique<Impl>()) {
  impl_->board = std::move(board);
  if (impl_->board.kind == BoardKind::kCharuco) {
    const auto it = dictionaries().find(impl_->board.dictionary);
    const int dict = it == dictionaries().end() ? cv::aruco::DICT_4X4_50 : it->second;
    impl_->dictionary = cv::aruco::getPredefinedDictionary(dict);
    impl_->charuco = cv::aruco::CharucoBoard::create(impl_->board.squares_x, impl_->board.squares_y,
                                                     static_cast<float>(impl_->board.square_m),
                                                     static_cast<float>(impl_->board.marker_m), impl_->dictionary);
  }
}

CameraCalibrator::~CameraCalibrator() = default;

ViewDetection CameraCalibrator::add_view(const GrayImage& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.pixels.size() != static_cast<size_t>(image.width) * static_cast<size_t>(image.height)) {
    return ViewDetection{false, 0, "image buffer does not match its width x height"};
  }
  const cv::Mat gray(image.height, image.width, CV_8UC1, const_cast<uint8_t*>(image.pixels.data()));
  return impl_->detect(gray);
}

Result<ViewDetection> CameraCalibrator::add_view_file(const std::filesystem::path& path) {
  const cv::Mat gray = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  if (gray.empty()) return Error(path.string() + ": not an image OpenCV can read");
  return impl_->detect(gray);
}

int CameraCalibrator::views() const { return static_cast<int>(impl_->image_points.size()); }

std::vector<float> CameraCalibrator::last_corners() const {
  std::vector<float> out;
  if (impl_->image_points.empty()) return out;
  for (const auto& p : impl_->image_points.back()) {
    out.push_back(p.x);
    out.push_back(p.y);
  }
  return out;
}

std::vector<std::string> CameraCalibrator::uncovered_regions() const {
  std::vector<std::string> out;
  if (impl_->image_size.width == 0) return out;
  int count[kCoverageGrid][kCoverageGrid] = {};
  for (const auto& view : impl_->image_points) {
    for (const auto& p : view) {
      const int gx = std::clamp(static_cast<int>(p.x * kCoverageGrid / impl_->image_size.width), 0, kCoverageGrid - 1);
      const int gy = std::clamp(static_cast<int>(p.y * kCoverageGrid / impl_->image_size.height), 0, kCoverageGrid - 1);
      ++count[gy][gx];
    }
  }
  for (int gy = 0; gy < kCoverageGrid; ++gy)
    for (int gx = 0; gx < kCoverageGrid; ++gx)
      if (count[gy][gx] == 0) out.emplace_back(region_name(gx, gy));
  return out;
}

Result<CameraCalibrationResult> CameraCalibrator::calibrate(int min_views) const {
  if (views() < std::max(min_views, 1)) {
    return Error(fmt::format("camera calibration: {} views with the board found, need at least {}", views(),
                             std::max(min_views, 1)));
  }
  cv::Mat k = cv::Mat::eye(3, 3, CV_64F), dist = cv::Mat::zeros(5, 1, CV_64F);
  std::vector<cv::Mat> rvecs, tvecs;
  cv::Mat std_intr, std_extr, per_view;
  double rms = 0;
  try {
    rms = cv::calibrateCamera(impl_->object_points, impl_->image_points, impl_->image_size, k, dist, rvecs, tvecs,
                              std_intr, std_extr, per_view, 0,
                              cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  } catch (const cv::Exception& e) {
    return Error(std::string("camera calibration: OpenCV refused the views: ") + e.what());
  }
  if (!std::isfinite(rms) || k.at<double>(0, 0) <= 0 || k.at<double>(1, 1) <= 0) {
    return Error("camera calibration: the solver diverged; add views with the board tilted in different directions");
  }
  CameraCalibrationResult out;
  auto& in = out.intrinsics;
  in.image_width = impl_->image_size.width;
  in.image_height = impl_->image_size.height;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) in.camera_matrix[static_cast<size_t>(r * 3 + c)] = k.at<double>(r, c);
  for (int i = 0; i < 5; ++i) in.distortion.push_back(dist.at<double>(i));
  in.reprojection_error_px = rms;
  in.views = views();
  in.board = impl_->board.describe();
  in.created = iso_utc_now();
  for (int i = 0; i < per_view.rows; ++i) out.per_view_error_px.push_back(per_view.at<double>(i));
  out.uncovered = uncovered_regions();
  if (!out.uncovered.empty()) {
    std::string list;
    for (const auto& r : out.uncovered) list += (list.empty() ? "" : ", ") + r;
    out.coverage_hint = "no board corners near the " + list +
                        " of the image: add views with the board there (distortion is extrapolated)";
  }
  return out;
}

Status write_camera_intrinsics(const std::filesystem::path& path, const CameraIntrinsics& in) {
  if (in.distortion.empty() && in.camera_matrix[0] == 0) return Error(path.string() + ": no intrinsics to write");
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
  fs << "fog_version" << kCameraIntrinsicsVersion;
  fs << "created" << in.created;
  fs << "camera" << in.camera;
  fs << "board" << in.board;
  fs << "image_width" << in.image_width;
  fs << "image_height" << in.image_height;
  fs << "camera_matrix" << cv::Mat(3, 3, CV_64F, const_cast<double*>(in.camera_matrix.data()));
  cv::Mat d(static_cast<int>(in.distortion.size()), 1, CV_64F, const_cast<double*>(in.distortion.data()));
  fs << "distortion_coefficients" << d;
  fs << "avg_reprojection_error" << in.reprojection_error_px;
  fs << "nr_of_frames" << in.views;
  const std::string text = fs.releaseAndGetString();
  if (auto s = write_file_atomic(path, text); !s) return s.error().with_context(path.string());
  return Status::Ok();
}

Result<CameraIntrinsics> read_camera_intrinsics(const std::filesystem::path& path) {
  const std::string file = path.string();
  cv::FileStorage fs;
  try {
    if (!fs.open(file, cv::FileStorage::READ)) return Error(file + ": cannot open as OpenCV FileStorage");
  } catch (const cv::Exception& e) {
    return Error(file + ": not a valid OpenCV FileStorage file: " + e.what());
  }
  CameraIntrinsics in;
  try {
    if (!fs["fog_version"].empty()) {
      const int version = static_cast<int>(fs["fog_version"]);
      if (version > kCameraIntrinsicsVersion || version < 1) {
        return Error(file +
                     ": fog_version: " + unknown_version_message(std::to_string(version), 1, kCameraIntrinsicsVersion));
      }
    }
    cv::Mat k, d;
    fs["camera_matrix"] >> k;
    if (k.empty()) return Error(file + ": camera_matrix: missing");
    if (k.rows != 3 || k.cols != 3) {
      return Error(fmt::format("{}: camera_matrix: expected a 3x3 matrix, got {}x{}", file, k.rows, k.cols));
    }
    k.convertTo(k, CV_64F);
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) in.camera_matrix[static_cast<size_t>(r * 3 + c)] = k.at<double>(r, c);
    if (!(in.fx() > 0) || !(in.fy() > 0)) return Error(file + ": camera_matrix: focal lengths must be positive");
    fs["distortion_coefficients"] >> d;
    if (!d.empty()) {
      if (d.total() != 4 && d.total() != 5 && d.total() != 8 && d.total() != 12 && d.total() != 14) {
        return Error(
            fmt::format("{}: distortion_coefficients: {} values (expected 4, 5, 8, 12 or 14)", file, d.total()));
      }
      d.convertTo(d, CV_64F);
      d = d.reshape(1, static_cast<int>(d.total()));
      for (int i = 0; i < d.rows; ++i) in.distortion.push_back(d.at<double>(i));
    }
    if (!fs["image_width"].empty()) in.image_width = static_cast<int>(fs["image_width"]);
    if (!fs["image_height"].empty()) in.image_height = static_cast<int>(fs["image_height"]);
    if (in.image_width < 0 || in.image_height < 0) return Error(file + ": image_width/image_height: negative");
    if (!fs["avg_reprojection_error"].empty())
      in.reprojection_error_px = static_cast<double>(fs["avg_reprojection_error"]);
    if (!fs["nr_of_frames"].empty()) in.views = static_cast<int>(fs["nr_of_frames"]);
    if (!fs["camera"].empty()) in.camera = static_cast<std::string>(fs["camera"]);
    if (!fs["board"].empty()) in.board = static_cast<std::string>(fs["board"]);
    if (!fs["created"].empty()) in.created = static_cast<std::string>(fs["created"]);
  } catch (const cv::Exception& e) {
    return Error(file + ": malformed field: " + e.what());
  }
  return in;
}

Result<GrayImage> render_board(const BoardOptions& board, int pixels_per_square) {
  if (auto s = check_board(board); !s) return s.error();
  if (pixels_per_square < 4) return Error("board: needs at least 4 pixels per square");
  cv::Mat img;
  const int w = (board.squares_x + 2) * pixels_per_square, h = (board.squares_y + 2) * pixels_per_square;
  if (board.kind == BoardKind::kChessboard) {
    img = cv::Mat(h, w, CV_8UC1, cv::Scalar(255));
    for (int y = 0; y < board.squares_y; ++y)
      for (int x = 0; x < board.squares_x; ++x)
        if ((x + y) % 2 == 0) {
          cv::rectangle(
              img,
              cv::Rect((x + 1) * pixels_per_square, (y + 1) * pixels_per_square, pixels_per_square, pixels_per_square),
              cv::Scalar(0), cv::FILLED);
        }
  } else {
    const auto it = dictionaries().find(board.dictionary);
    auto b = cv::aruco::CharucoBoard::create(board.squares_x, board.squares_y, static_cast<float>(board.square_m),
                                             static_cast<float>(board.marker_m),
                                             cv::aruco::getPredefinedDictionary(it->second));
    b->draw(cv::Size(w, h), img, pixels_per_square, 1);
  }
  GrayImage out;
  out.width = img.cols;
  out.height = img.rows;
  out.pixels.assign(img.datastart, img.dataend);
  return out;
}

}  // namespace fog::calibration
