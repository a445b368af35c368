// Intrinsics and lens distortion of the head-tracking camera from a chessboard or ChArUco image
// sequence, with the reprojection error and a coverage hint; read and written as OpenCV FileStorage
// YAML (keys camera_matrix, distortion_coefficients, image_width, image_height) so OpenCV users
// and the tracking module's camera source read the same file.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"

namespace fog::calibration {

inline constexpr int kCameraIntrinsicsVersion = 1;

struct CameraIntrinsics {
  int image_width = 0;  // pixels
  int image_height = 0;
  std::array<double, 9> camera_matrix{};  // row-major K: fx 0 cx / 0 fy cy / 0 0 1, pixels
  std::vector<double> distortion;         // OpenCV order k1 k2 p1 p2 k3 (5 values)
  double reprojection_error_px = 0;       // RMS over all corners of all views used
  int views = 0;                          // images that contributed
  std::string camera;                     // what it was made for: device name/path or "files"
  std::string board;                      // "chessboard 9x6 25mm" / "charuco 7x5 40mm/30mm DICT_4X4_50"
  std::string created;                    // ISO 8601 UTC
  double fx() const { return camera_matrix[0]; }
  double fy() const { return camera_matrix[4]; }
  double cx() const { return camera_matrix[2]; }
  double cy() const { return camera_matrix[5]; }
};

// Writes the intrinsics as OpenCV FileStorage YAML, atomically. Error names the file.
Status write_camera_intrinsics(const std::filesystem::path& path, const CameraIntrinsics& intrinsics);
// Reads a FileStorage YAML/XML/JSON file written by this tool or by OpenCV's own samples (only
// camera_matrix is required; image size and distortion default to 0 / none). Errors name the file
// and the key (missing, wrong shape, non-positive focal length, newer fog_version).
Result<CameraIntrinsics> read_camera_intrinsics(const std::filesystem::path& path);

enum class BoardKind { kChessboard, kCharuco };

struct BoardOptions {
  BoardKind kind = BoardKind::kChessboard;
  int squares_x = 10;                      // squares along the board's width (inner corners = squares - 1)
  int squares_y = 7;                       // squares along its height
  double square_m = 0.025;                 // printed square side
  double marker_m = 0.018;                 // ChArUco only: printed marker side
  std::string dictionary = "DICT_4X4_50";  // ChArUco only: an OpenCV predefined dictionary name
  std::string describe() const;
};

// Checks a board description (sizes, known dictionary); the error names the option.
Status check_board(const BoardOptions& board);

// One grey-level image: width * height bytes, row-major, no padding.
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;
};

struct ViewDetection {
  bool found = false;
  int corners = 0;      // board corners found in this view
  std::string message;  // why a view was not used ("board not found", "wrong image size")
};

struct CameraCalibrationResult {
  CameraIntrinsics intrinsics;
  std::vector<double> per_view_error_px;  // RMS per used view, in the order they were added
  std::vector<std::string> uncovered;     // image regions without any corner ("top-left", ...)
  std::string coverage_hint;              // one line for the operator; empty when coverage is good
};

// Accumulates board views and solves for the intrinsics (cv::calibrateCamera or the ChArUco
// variant). Not thread-safe; one instance per calibration session.
class CameraCalibrator {
 public:
  // `board` must pass check_board (an unknown dictionary falls back to DICT_4X4_50).
  explicit CameraCalibrator(BoardOptions board);
  ~CameraCalibrator();
  CameraCalibrator(const CameraCalibrator&) = delete;
  CameraCalibrator& operator=(const CameraCalibrator&) = delete;

  // Detects the board (sub-pixel corners). Views where it is not found are counted, not kept.
  // The first kept view fixes the image size; later views of another size are refused.
  ViewDetection add_view(const GrayImage& image);
  // Reads an image file (any format OpenCV reads) and adds it; error when the file is unreadable.
  Result<ViewDetection> add_view_file(const std::filesystem::path& path);
  int views() const;
  // Image corners of the last kept view (pixels, x y interleaved), for an operator overlay.
  std::vector<float> last_corners() const;
  // Coverage of the views kept so far: regions of a 3x3 grid of the image without corners.
  std::vector<std::string> uncovered_regions() const;

  // Needs at least `min_views` (default 5) views; error otherwise or when OpenCV's solver fails.
  Result<CameraCalibrationResult> calibrate(int min_views = 5) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Renders a printable board image (for the operator to print, and for synthetic tests):
// `pixels_per_square` pixels per square, with a white margin of one square.
Result<GrayImage> render_board(const BoardOptions& board, int pixels_per_square);

}  // namespace fog::calibration
