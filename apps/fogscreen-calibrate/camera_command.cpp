// fogscreen-calibrate camera: intrinsics and distortion of the head-tracking camera from chessboard
// or ChArUco views (image files, or a live camera with views taken every interval), with the
// reprojection error and a coverage hint; written as OpenCV FileStorage YAML.
#include <chrono>
#include <cstdio>
#include <sstream>
#include <filesystem>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "commands.hpp"
#include "fog/calibration/camera_intrinsics.hpp"
#include "fog/calibration/touch_procedure.hpp"
#include "window.hpp"

namespace fog::calibrate {
namespace {

constexpr int kMinViews = 5;            // fewer views do not constrain 4 intrinsics + 5 distortion terms
constexpr double kImagePreviewS = 0.3;  // each image file is shown this long in a window

struct CameraArgs {
  std::vector<std::string> images;
  std::string out;
  std::string board = "chessboard";
  std::string squares = "10x7";
  double square_mm = 25;
  double marker_mm = 18;
  std::string dictionary = "DICT_4X4_50";
  int device = -1;
  std::string size = "640x480";
  int views = 15;
  double interval_s = 1.0;
  bool headless = false;
  std::string print_board;
  std::string camera_name;
};

cv::Mat gray_to_mat(const calibration::GrayImage& g) {
  return cv::Mat(g.height, g.width, CV_8UC1, const_cast<uint8_t*>(g.pixels.data())).clone();
}

calibration::GrayImage to_gray(const cv::Mat& bgr) {
  cv::Mat g;
  if (bgr.channels() == 3) {
    cv::cvtColor(bgr, g, cv::COLOR_BGR2GRAY);
  } else {
    g = bgr;
  }
  calibration::GrayImage out;
  out.width = g.cols;
  out.height = g.rows;
  out.pixels.assign(g.datastart, g.dataend);
  return out;
}

cv::Mat overlay(const cv::Mat& frame, const calibration::CameraCalibrator& cal, const std::string& line) {
  cv::Mat img;
  if (frame.channels() == 1) {
    cv::cvtColor(frame, img, cv::COLOR_GRAY2BGR);
  } else {
    img = frame.clone();
  }
  // Shade the regions no view has covered yet, so the operator knows where to hold the board.
  for (const auto& r : cal.uncovered_regions()) {
    static const std::vector<std::string> names{"top-left", "top",         "top-right", "left",        "centre",
                                                "right",    "bottom-left", "bottom",    "bottom-right"};
    const auto idx = static_cast<int>(std::find(names.begin(), names.end(), r) - names.begin());
    const cv::Rect cell(idx % 3 * img.cols / 3, idx / 3 * img.rows / 3, img.cols / 3, img.rows / 3);
    cv::Mat roi = img(cell);
    roi = roi * 0.5 + cv::Scalar(0, 0, 90);
  }
  const auto c = cal.last_corners();
  for (size_t i = 0; i + 1 < c.size(); i += 2) {
    cv::circle(img, cv::Point2f(c[i], c[i + 1]), 3, cv::Scalar(0, 255, 0), -1, cv::LINE_AA);
  }
  draw_text(img, line, {10, img.rows - 15}, 0.55);
  return img;
}

int finish(const CameraArgs& a, const calibration::CameraCalibrator& cal, const std::string& camera) {
  auto res = cal.calibrate(kMinViews);
  if (!res.ok()) {
    std::fprintf(stderr, "%s\n", res.error().message.c_str());
    return kExitFailed;
  }
  auto in = res->intrinsics;
  in.camera = camera;
  if (auto s = calibration::write_camera_intrinsics(a.out, in); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return kExitFailed;
  }
  std::printf("wrote %s (%d views, %dx%d)\n", a.out.c_str(), in.views, in.image_width, in.image_height);
  std::printf("fx %.2f fy %.2f cx %.2f cy %.2f  k1 %.4f k2 %.4f p1 %.5f p2 %.5f k3 %.4f\n", in.fx(), in.fy(), in.cx(),
              in.cy(), in.distortion[0], in.distortion[1], in.distortion[2], in.distortion[3], in.distortion[4]);
  for (size_t i = 0; i < res->per_view_error_px.size(); ++i) {
    std::printf("view %zu: %.3f px\n", i + 1, res->per_view_error_px[i]);
  }
  if (!res->coverage_hint.empty()) std::printf("coverage: %s\n", res->coverage_hint.c_str());
  std::printf("reprojection_px %.4f\n", in.reprojection_error_px);
  return kExitOk;
}

int run_camera(const CameraArgs& a) {
  calibration::BoardOptions board;
  board.kind = a.board == "charuco" ? calibration::BoardKind::kCharuco : calibration::BoardKind::kChessboard;
  auto sq = calibration::parse_grid(a.squares);
  if (!sq.ok()) {
    std::fprintf(stderr, "--squares: %s\n", sq.error().message.c_str());
    return kExitUsage;
  }
  board.squares_x = sq->columns;
  board.squares_y = sq->rows;
  board.square_m = a.square_mm * 1e-3;
  board.marker_m = a.marker_mm * 1e-3;
  board.dictionary = a.dictionary;
  if (auto s = calibration::check_board(board); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return kExitUsage;
  }
  if (!a.print_board.empty()) {
    auto img = calibration::render_board(board, 100);
    if (!img.ok() || !cv::imwrite(a.print_board, gray_to_mat(*img))) {
      std::fprintf(stderr, "%s: cannot write the board image\n", a.print_board.c_str());
      return kExitFailed;
    }
    std::printf("wrote %s (%s; print it at %.0f mm per square)\n", a.print_board.c_str(), board.describe().c_str(),
                a.square_mm);
    return kExitOk;
  }
  if (a.out.empty()) {
    std::fprintf(stderr, "camera: --out is required\n");
    return kExitUsage;
  }
  calibration::CameraCalibrator cal(board);
  std::unique_ptr<Window> window;
  auto open_window = [&](int w, int h) -> bool {
    if (a.headless || window) return true;
    auto win = Window::open("fogscreen-calibrate camera", w, h);
    if (!win.ok()) {
      std::fprintf(stderr, "%s\n", win.error().message.c_str());
      return false;
    }
    window = std::move(*win);
    return true;
  };

  if (!a.images.empty()) {
    for (const auto& f : a.images) {
      auto d = cal.add_view_file(f);
      if (!d.ok()) {
        std::fprintf(stderr, "%s\n", d.error().message.c_str());
        continue;
      }
      std::printf("%s: %s\n", f.c_str(), d->found ? fmt::format("{} corners", d->corners).c_str() : d->message.c_str());
      if (!a.headless) {
        const cv::Mat frame = cv::imread(f, cv::IMREAD_COLOR);
        if (!open_window(frame.cols, frame.rows)) return kExitUsage;
        const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(kImagePreviewS);
        while (std::chrono::steady_clock::now() < until && !window->should_close()) {
          window->show(overlay(frame, cal,
                               fmt::format("{}: {} views", std::filesystem::path(f).filename().string(), cal.views())));
          window->poll(0.02);
        }
      }
    }
    return finish(a, cal, a.camera_name.empty() ? "files" : a.camera_name);
  }

  if (a.device < 0) {
    std::fprintf(stderr, "camera: give image files or --device N\n");
    return kExitUsage;
  }
  int width_px = 0, height_px = 0;
  if (!a.size.empty()) {
    char x = 0;
    std::istringstream in(a.size);
    if (!(in >> width_px >> x >> height_px) || x != 'x' || width_px < 16 || height_px < 16 || width_px > 16384 ||
        height_px > 16384) {
      std::fprintf(stderr, "camera: --size: expected WIDTHxHEIGHT in pixels (e.g. 640x480), got \"%s\"\n",
                   a.size.c_str());
      return kExitUsage;
    }
  }
  cv::VideoCapture cap(a.device);
  if (!cap.isOpened()) {
    std::fprintf(stderr, "camera: cannot open /dev/video%d\n", a.device);
    return kExitUsage;
  }
  if (width_px > 0) {
    cap.set(cv::CAP_PROP_FRAME_WIDTH, width_px);
    cap.set(cv::CAP_PROP_FRAME_HEIGHT, height_px);
  }
  auto last_try = std::chrono::steady_clock::now();
  cv::Mat frame;
  while (cal.views() < a.views) {
    if (!cap.read(frame) || frame.empty()) {
      std::fprintf(stderr, "camera: /dev/video%d stopped delivering frames\n", a.device);
      break;
    }
    bool take = std::chrono::steady_clock::now() - last_try > std::chrono::duration<double>(a.interval_s);
    if (window) {
      for (const auto& k : window->take_keys()) {
        if (k.key == viewer::Key::kSpace) take = true;
        if (k.is('c') || k.key == viewer::Key::kEnter) return finish(a, cal, fmt::format("/dev/video{}", a.device));
        if (k.key == viewer::Key::kEscape) return kExitAborted;
      }
      if (window->should_close()) return kExitAborted;
    }
    if (take) {
      last_try = std::chrono::steady_clock::now();
      const auto d = cal.add_view(to_gray(frame));
      if (d.found) std::printf("view %d/%d: %d corners\n", cal.views(), a.views, d.corners);
      std::fflush(stdout);
    }
    if (!open_window(frame.cols, frame.rows)) return kExitUsage;
    if (window) {
      window->show(overlay(
          frame, cal, fmt::format("{}/{} views  Space: take now  C: calibrate  Esc: abort", cal.views(), a.views)));
    }
  }
  return finish(a, cal, fmt::format("/dev/video{}", a.device));
}

}  // namespace

Runner add_camera_command(CLI::App& app) {
  auto a = std::make_shared<CameraArgs>();
  auto* sub = app.add_subcommand("camera", "Camera intrinsics from chessboard/ChArUco views (files or live)");
  sub->add_option("images", a->images, "image files of the board (instead of --device)");
  sub->add_option("--out", a->out, "intrinsics file to write (OpenCV FileStorage YAML)");
  sub->add_option("--board", a->board, "chessboard or charuco")
      ->check(CLI::IsMember({"chessboard", "charuco"}))
      ->capture_default_str();
  sub->add_option("--squares", a->squares, "squares COLUMNSxROWS of the printed board")->capture_default_str();
  sub->add_option("--square-mm", a->square_mm, "printed square side")->capture_default_str();
  sub->add_option("--marker-mm", a->marker_mm, "printed marker side (charuco)")->capture_default_str();
  sub->add_option("--dictionary", a->dictionary, "ArUco dictionary (charuco)")->capture_default_str();
  sub->add_option("--device", a->device, "live camera /dev/videoN");
  sub->add_option("--size", a->size, "live capture size WIDTHxHEIGHT")->capture_default_str();
  sub->add_option("--views", a->views, "live: views to take before calibrating")->capture_default_str();
  sub->add_option("--interval-s", a->interval_s, "live: seconds between automatic views")->capture_default_str();
  sub->add_option("--camera-name", a->camera_name, "what the file is made for (default: the device or 'files')");
  sub->add_flag("--headless", a->headless, "no window");
  sub->add_option("--print-board", a->print_board, "write a printable board PNG and exit");
  return [a] { return run_camera(*a); };
}

}  // namespace fog::calibrate
