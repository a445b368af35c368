// fogscreen-calibrate touch: targets on the film, touches from the scanner, a fitted homography
// written as the touch calibration file. Headless on a scan stream, or with a window (the
// projector, full screen, or a preview) that shows the targets.
#include <chrono>
#include <cstdio>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "fog/calibration/touch_session.hpp"
#include "fog/runtime/site.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/recording.hpp"
#include "fog/touch/touch_calibration.hpp"
#include "window.hpp"

namespace fog::calibrate {
namespace {

constexpr auto kHeadlessPoll = std::chrono::milliseconds(20);
constexpr int kCanvasWidthPx = 1280;  // preview canvas width; the height follows the film's aspect

struct TouchArgs {
  std::string installation;
  std::string port;
  std::string replay;
  std::string out;
  std::string grid = "3x3";
  double hold_s = 1.0;
  double timeout_s = 600;
  bool headless = false;
  int monitor = -1;
  bool mirror_x = false;
};

// Film metres (S) -> canvas pixels, as seen from the front (optionally mirrored for a rear
// projector whose image is flipped by the medium).
cv::Point2d to_canvas(const Vec2& s, const std::array<double, 2>& film, cv::Size canvas, bool mirror) {
  double u = s.x() / film[0] + 0.5, v = 0.5 - s.y() / film[1];
  if (mirror) u = 1 - u;
  return {u * canvas.width, v * canvas.height};
}

cv::Mat draw_touch_screen(const calibration::TouchSessionSnapshot& s, const std::array<double, 2>& film,
                          cv::Size canvas, bool mirror, const std::string& footer) {
  cv::Mat img(canvas, CV_8UC3, cv::Scalar(20, 20, 20));
  const double r = canvas.width / 40.0;
  for (size_t i = 0; i < s.targets_m.size(); ++i) {
    const cv::Point c = to_canvas(s.targets_m[i], film, canvas, mirror);
    const bool taken = std::find(s.taken.begin(), s.taken.end(), i) != s.taken.end();
    const bool current = i == s.current && s.step != calibration::TouchStep::kDone;
    cv::Scalar color = taken ? cv::Scalar(80, 200, 80) : current ? cv::Scalar(0, 220, 255) : cv::Scalar(90, 90, 90);
    cv::circle(img, c, static_cast<int>(r), color, current ? 3 : 1, cv::LINE_AA);
    cv::line(img, c - cv::Point(static_cast<int>(1.5 * r), 0), c + cv::Point(static_cast<int>(1.5 * r), 0), color, 1);
    cv::line(img, c - cv::Point(0, static_cast<int>(1.5 * r)), c + cv::Point(0, static_cast<int>(1.5 * r)), color, 1);
    if (current && s.hold_progress > 0) {
      cv::ellipse(img, c, cv::Size(static_cast<int>(r * 1.6), static_cast<int>(r * 1.6)), -90, 0, 360 * s.hold_progress,
                  cv::Scalar(0, 255, 0), 5, cv::LINE_AA);
    }
    draw_text(img, std::to_string(i + 1), c + cv::Point(static_cast<int>(r), -static_cast<int>(r)), 0.6, color);
  }
  for (const auto& p : s.contacts_m)
    cv::circle(img, to_canvas(p, film, canvas, mirror), 5, cv::Scalar(255, 160, 0), -1);
  if (s.cursor_m) cv::circle(img, to_canvas(*s.cursor_m, film, canvas, mirror), 9, cv::Scalar(255, 255, 0), 2);
  draw_text(img, s.status, cv::Point(20, canvas.height - 50), 0.8);
  draw_text(img, footer, cv::Point(20, canvas.height - 18), 0.55, cv::Scalar(180, 180, 180));
  return img;
}

Result<std::unique_ptr<touch::ScanSource>> make_source(const TouchArgs& a, touch::TouchConfig& config) {
  if (!a.replay.empty()) {
    auto rec = touch::read_scan_recording(a.replay);
    if (!rec.ok()) return rec.error();
    if (!rec->warning.empty()) std::fprintf(stderr, "%s: %s\n", a.replay.c_str(), rec->warning.c_str());
    touch::ReplayOptions ro;
    ro.realtime = true;  // the hold and lift times are judged on the scans' stamps either way
    return touch::make_replay_source(std::move(*rec), ro);
  }
  if (!a.port.empty()) config.scanner.port = a.port;
  if (auto s = touch::validate_lms200_options(config.scanner); !s) return s.error();
  return touch::make_lms200_source(config.scanner);
}

int run_touch(const TouchArgs& a) {
  auto site = runtime::load_site(a.installation);
  if (!site.ok()) {
    std::fprintf(stderr, "%s\n", site.error().message.c_str());
    return kExitUsage;
  }
  if (!site->touch) {
    std::fprintf(stderr, "%s: touch: the installation has no touch section\n", a.installation.c_str());
    return kExitUsage;
  }
  auto config = &*site->touch;
  auto grid = calibration::parse_grid(a.grid);
  if (!grid.ok()) {
    std::fprintf(stderr, "%s\n", grid.error().message.c_str());
    return kExitUsage;
  }
  const auto film = config->pipeline.film_size_m;
  auto targets = calibration::make_targets(*grid, film[0], film[1]);
  if (!targets.ok()) {
    std::fprintf(stderr, "%s\n", targets.error().message.c_str());
    return kExitUsage;
  }
  auto source = make_source(a, *config);
  if (!source.ok()) {
    std::fprintf(stderr, "%s\n", source.error().message.c_str());
    return kExitUsage;
  }
  calibration::TouchProcedureOptions po;
  po.hold.hold_s = a.hold_s;
  auto session = calibration::TouchSession::create(*config, std::move(*source), std::move(*targets), po);
  if (!session.ok()) {
    std::fprintf(stderr, "%s\n", session.error().message.c_str());
    return kExitUsage;
  }
  auto& ses = **session;
  std::unique_ptr<Window> window;
  cv::Size canvas(kCanvasWidthPx, static_cast<int>(kCanvasWidthPx * film[1] / film[0]));
  if (!a.headless) {
    auto w = Window::open("fogscreen-calibrate touch", canvas.width, canvas.height, a.monitor);
    if (!w.ok()) {
      std::fprintf(stderr, "%s\n", w.error().message.c_str());
      return kExitUsage;
    }
    window = std::move(*w);
  }
  if (auto s = ses.start(); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return kExitUsage;
  }
  std::printf("touch calibration: %s, %zu targets, film %.3f x %.3f m\n", ses.snapshot().source.c_str(),
              ses.snapshot().targets_m.size(), film[0], film[1]);
  std::fflush(stdout);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.timeout_s);
  std::string last_status;
  bool save = a.headless;
  while (true) {
    const auto snap = ses.snapshot();
    // Status lines at each change of step or target (not each progress percent) for logs and tests.
    const std::string key = fmt::format("{} {} {}", calibration::to_string(snap.step), snap.current, snap.learning);
    if (key != last_status) {
      last_status = key;
      std::printf("%s\n", snap.status.c_str());
      std::fflush(stdout);
    }
    if (snap.step == calibration::TouchStep::kAborted) break;
    if (a.headless && snap.step == calibration::TouchStep::kDone) break;
    if (std::chrono::steady_clock::now() > deadline) {
      std::fprintf(stderr, "touch calibration: timed out after %.0f s with %zu of %zu targets\n", a.timeout_s,
                   snap.current, snap.targets_m.size());
      ses.stop();
      return kExitFailed;
    }
    if (window) {
      std::string footer = "U undo   R restart   Esc abort";
      if (snap.step == calibration::TouchStep::kDone) {
        auto fit = ses.fit();
        footer = fit.ok() ? fmt::format("RMS {:.1f} mm, {} rejected.  Enter: save  U: undo  R: restart  Esc: abort",
                                        fit->rms_m * 1e3, fit->rejected.size())
                          : fit.error().message;
      }
      window->show(draw_touch_screen(snap, film, canvas, a.mirror_x, footer));
      for (const auto& k : window->take_keys()) {
        if (k.is('u') || k.key == viewer::Key::kBackspace) ses.undo();
        if (k.is('r')) ses.restart();
        if (k.key == viewer::Key::kEscape) ses.abort();
        if ((k.key == viewer::Key::kEnter || k.is('s')) && snap.step == calibration::TouchStep::kDone) save = true;
      }
      if (window->should_close()) ses.abort();
      if (save) break;
      window->poll(0.01);
    } else {
      std::this_thread::sleep_for(kHeadlessPoll);
    }
  }
  ses.stop();
  if (ses.snapshot().step == calibration::TouchStep::kAborted) {
    std::fprintf(stderr, "touch calibration: aborted; nothing written\n");
    return kExitAborted;
  }
  auto fit = ses.fit();
  if (!fit.ok()) {
    std::fprintf(stderr, "%s\n", fit.error().message.c_str());
    return kExitFailed;
  }
  const auto cal = calibration::make_touch_calibration(*fit, config->scanner.port, film[0], film[1]);
  if (auto s = touch::save_touch_calibration(cal, a.out); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return kExitFailed;
  }
  std::printf("wrote %s\n", a.out.c_str());
  std::printf("%s", calibration::format_touch_report(ses.taken(), *fit).c_str());
  std::fflush(stdout);
  return kExitOk;
}

}  // namespace

Runner add_touch_command(CLI::App& app) {
  auto a = std::make_shared<TouchArgs>();
  auto* sub = app.add_subcommand("touch", "Touch calibration: hold a finger on each target (scan plane -> film)");
  sub->add_option("--installation", a->installation, "installation file (touch.scanner, touch.placement, screen)")
      ->required()
      ->check(CLI::ExistingFile);
  auto* port = sub->add_option("--port", a->port, "scanner port (overrides touch.scanner.port; an emulator pty)");
  sub->add_option("--replay", a->replay, "a scan recording instead of the scanner")
      ->excludes(port)
      ->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "touch calibration file to write")->required();
  sub->add_option("--grid", a->grid, "targets COLUMNSxROWS at 10..90 % of the film")->capture_default_str();
  sub->add_option("--hold-s", a->hold_s, "seconds a finger must hold still on a target")
      ->capture_default_str()
      ->check(CLI::Range(0.2, 10.0));
  sub->add_option("--timeout-s", a->timeout_s, "give up after this many seconds")->capture_default_str();
  sub->add_flag("--headless", a->headless, "no window; print progress, save when every target is taken");
  sub->add_option("--monitor", a->monitor, "full screen on this monitor index (the projector)");
  sub->add_flag("--mirror-x", a->mirror_x, "mirror the target screen (rear projection)");
  return [a] { return run_touch(*a); };
}

}  // namespace fog::calibrate
