// fogscreen-calibrate tracker: the operator holds the tracked target (face or marker) still at the
// film's corners and centre at a given distance (or at listed points); a rigid or similarity fit
// gives the tracker -> S transform, written as the tracking module's calibration file. From the
// installation's live head source, or headless from a recorded session.
#include <chrono>
#include <cstdio>
#include <mutex>
#include <thread>

#include <fmt/format.h>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "fog/calibration/tracker_procedure.hpp"
#include "fog/core/config.hpp"
#include "fog/core/strings.hpp"
#include "fog/runtime/site.hpp"
#include "fog/tracking/simulated.hpp"
#include "fog/tracking/tracker_calibration.hpp"
#include "fog/tracking/tracking_config.hpp"
#include "window.hpp"

namespace fog::calibrate {
namespace {

constexpr auto kHeadlessPoll = std::chrono::milliseconds(20);
constexpr int kCanvasWidthPx = 1280;

struct TrackerArgs {
  std::string installation;
  std::string out;
  std::string recording;
  double distance_m = 1.0;
  std::string points;  // "x,y,z x,y,z ..." in S
  bool similarity = false;
  bool headless = false;
  double hold_s = 1.0;
  double timeout_s = 600;
  int viewer = 0;  // which of tracking.viewers wears the target being calibrated
};

Result<std::vector<Vec3>> parse_points(const std::string& text) {
  std::vector<Vec3> out;
  for (auto part : split_whitespace(text)) {
    auto v = parse_number_list(part, ',');
    if (!v || v->size() != 3) return Error(fmt::format("--points: '{}' is not 'x,y,z' (metres in S)", part));
    out.emplace_back((*v)[0], (*v)[1], (*v)[2]);
  }
  if (out.size() < 3) return Error("--points: at least 3 points are needed");
  return out;
}

// Top view is not needed: the points are drawn on the film as seen from the front, with their
// distance written beside them; the tracked position is drawn the same way under the current fit.
cv::Mat draw_tracker_screen(const calibration::TrackerProcedure& p, const std::array<double, 2>& film,
                            const std::optional<Vec3>& last_tracker, Time now) {
  const cv::Size canvas(kCanvasWidthPx, static_cast<int>(kCanvasWidthPx * film[1] / film[0]));
  cv::Mat img(canvas, CV_8UC3, cv::Scalar(25, 25, 25));
  auto to_px = [&](const Vec3& s) {
    const double margin = 0.1;
    const double u = margin + (1 - 2 * margin) * (s.x() / film[0] + 0.5);
    const double v = margin + (1 - 2 * margin) * (0.5 - s.y() / film[1]);
    return cv::Point(static_cast<int>(u * canvas.width), static_cast<int>(v * canvas.height));
  };
  cv::rectangle(img, to_px(Vec3(-film[0] / 2, film[1] / 2, 0)), to_px(Vec3(film[0] / 2, -film[1] / 2, 0)),
                cv::Scalar(120, 120, 120), 1);
  for (size_t i = 0; i < p.points().size(); ++i) {
    const bool taken = i < p.current();
    const bool current = i == p.current();
    const cv::Scalar color = taken     ? cv::Scalar(80, 200, 80)
                             : current ? cv::Scalar(0, 220, 255)
                                       : cv::Scalar(90, 90, 90);
    const cv::Point c = to_px(p.points()[i]);
    cv::circle(img, c, 18, color, current ? 3 : 1, cv::LINE_AA);
    if (current && p.hold_progress(now) > 0) {
      cv::ellipse(img, c, cv::Size(26, 26), -90, 0, 360 * p.hold_progress(now), cv::Scalar(0, 255, 0), 4);
    }
    draw_text(img, fmt::format("{} z={:.2f}m", i + 1, p.points()[i].z()), c + cv::Point(22, -10), 0.55, color);
  }
  if (last_tracker) {
    draw_text(
        img,
        fmt::format("tracker: ({:+.3f}, {:+.3f}, {:+.3f}) m", last_tracker->x(), last_tracker->y(), last_tracker->z()),
        {20, 30}, 0.6);
  } else {
    draw_text(img, "tracker: no sample", {20, 30}, 0.6, {0, 0, 255});
  }
  draw_text(img, p.status_line(now), {20, canvas.height - 50}, 0.8);
  draw_text(img, "U undo   R restart   Esc abort", {20, canvas.height - 18}, 0.55, {180, 180, 180});
  return img;
}

int run_tracker(const TrackerArgs& a) {
  auto site = runtime::load_site(a.installation);
  if (!site.ok()) {
    std::fprintf(stderr, "%s\n", site.error().message.c_str());
    return kExitUsage;
  }
  // Several viewers: calibrate with one viewer's target (the transform is the tracker's, so any
  // one of them serves); the others' samples must not mix into the fit.
  auto one = tracking::config_for_one_viewer(site->tracking.value_or(tracking::TrackingConfig{}), a.viewer);
  if (!one.ok()) {
    std::fprintf(stderr, "%s: %s\n", a.installation.c_str(), one.error().message.c_str());
    return kExitUsage;
  }
  const auto config = *one;
  // In a recording of several targets, this viewer's (marker id, sensor); -1: every sample.
  const auto& listed = site->tracking ? site->tracking->viewers : std::vector<tracking::ExpectedViewer>{};
  const int target = size_t(a.viewer) < listed.size() ? listed[size_t(a.viewer)].target : -1;
  const std::array<double, 2> film{site->installation.screen_width_m, site->installation.screen_height_m};
  std::vector<Vec3> points = calibration::film_points(film[0], film[1], a.distance_m);
  if (!a.points.empty()) {
    auto p = parse_points(a.points);
    if (!p.ok()) {
      std::fprintf(stderr, "%s\n", p.error().message.c_str());
      return kExitUsage;
    }
    points = *p;
  }
  calibration::TrackerProcedureOptions po;
  po.hold.hold_s = a.hold_s;
  po.fit.with_scale = a.similarity;
  calibration::TrackerProcedure proc(points, po);
  int samples = 0;
  std::string source_kind = config.source;
  std::string tracker_desc;

  if (!a.recording.empty()) {
    // Headless replay: the recorded samples in order, judged on their own stamps.
    auto rec = tracking::load_head_recording(a.recording);
    if (!rec.ok()) {
      std::fprintf(stderr, "%s\n", rec.error().message.c_str());
      return kExitUsage;
    }
    if (rec->frame != tracking::SampleFrame::kTracker) {
      std::fprintf(stderr, "%s: the recording is in the screen frame; record the raw tracker frame to calibrate\n",
                   a.recording.c_str());
      return kExitUsage;
    }
    tracker_desc = rec->source;
    std::string last;
    for (const auto& s : rec->samples) {
      if (target >= 0 && s.target >= 0 && s.target != target) continue;  // another viewer's target
      proc.update(s.stamp, s.position_m);
      ++samples;
      const std::string line = proc.status_line(s.stamp);
      if (proc.step() != calibration::TrackerStep::kHolding && line != last) {
        std::printf("%s\n", line.c_str());
        last = line;
      }
    }
  } else {
    auto source = tracking::make_head_source(config, site->folder());
    if (!source.ok()) {
      std::fprintf(stderr, "%s\n", source.error().message.c_str());
      return kExitUsage;
    }
    if ((*source)->frame() != tracking::SampleFrame::kTracker) {
      std::fprintf(stderr, "tracker: source '%s' delivers screen-frame positions; nothing to calibrate\n",
                   (*source)->describe().c_str());
      return kExitUsage;
    }
    tracker_desc = (*source)->describe();
    std::mutex mutex;
    std::optional<Vec3> last_pos;
    Time last_stamp = now();
    auto s = (*source)->start([&](const tracking::HeadSample& hs) {
      std::lock_guard lock(mutex);
      proc.update(hs.stamp, hs.position_m);
      last_pos = hs.position_m;
      last_stamp = hs.stamp;
      ++samples;
    });
    if (!s) {
      std::fprintf(stderr, "%s\n", s.error().message.c_str());
      return kExitUsage;
    }
    std::unique_ptr<Window> window;
    if (!a.headless) {
      auto w = Window::open("fogscreen-calibrate tracker", kCanvasWidthPx,
                            static_cast<int>(kCanvasWidthPx * film[1] / film[0]));
      if (!w.ok()) {
        (*source)->stop();
        std::fprintf(stderr, "%s\n", w.error().message.c_str());
        return kExitUsage;
      }
      window = std::move(*w);
    }
    std::printf("tracker calibration: %s, %zu points\n", tracker_desc.c_str(), points.size());
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.timeout_s);
    std::string last;
    while (true) {
      cv::Mat img;
      {
        std::lock_guard lock(mutex);
        // Lost tracking: feed the absence so a hold does not survive a long gap.
        if (to_seconds(now() - last_stamp) > po.hold.dropout_s) proc.update(now(), std::nullopt);
        const std::string line = proc.status_line(now());
        if (proc.step() != calibration::TrackerStep::kHolding && line != last) {
          std::printf("%s\n", line.c_str());
          std::fflush(stdout);
          last = line;
        }
        if (proc.step() == calibration::TrackerStep::kDone || proc.step() == calibration::TrackerStep::kAborted) break;
        if (window) img = draw_tracker_screen(proc, film, last_pos, now());
      }
      if (std::chrono::steady_clock::now() > deadline) {
        std::fprintf(stderr, "tracker calibration: timed out\n");
        break;
      }
      if (window) {
        window->show(img);
        std::lock_guard lock(mutex);
        for (const auto& k : window->take_keys()) {
          if (k.is('u') || k.key == viewer::Key::kBackspace) proc.undo();
          if (k.is('r')) proc.restart();
          if (k.key == viewer::Key::kEscape) proc.abort();
        }
        if (window->should_close()) proc.abort();
      } else {
        std::this_thread::sleep_for(kHeadlessPoll);
      }
    }
    (*source)->stop();
  }
  if (proc.step() == calibration::TrackerStep::kAborted) {
    std::fprintf(stderr, "tracker calibration: aborted; nothing written\n");
    return kExitAborted;
  }
  if (proc.step() != calibration::TrackerStep::kDone) {
    std::fprintf(stderr, "tracker calibration: only %zu of %zu points were held\n", proc.current(), points.size());
    return kExitFailed;
  }
  auto fit = proc.fit();
  if (!fit.ok()) {
    std::fprintf(stderr, "%s\n", fit.error().message.c_str());
    return kExitFailed;
  }
  const auto cal = calibration::make_tracker_calibration(*fit, samples, a.installation, source_kind, tracker_desc);
  if (auto s = tracking::save_tracker_calibration(a.out, cal); !s) {
    std::fprintf(stderr, "%s\n", s.error().message.c_str());
    return kExitFailed;
  }
  std::printf("wrote %s\n", a.out.c_str());
  std::printf("%s", calibration::format_tracker_report(proc.taken(), *fit).c_str());
  return kExitOk;
}

}  // namespace

Runner add_tracker_command(CLI::App& app) {
  auto a = std::make_shared<TrackerArgs>();
  auto* sub = app.add_subcommand("tracker", "Tracker -> screen transform: hold the tracked target at known points");
  sub->add_option("--installation", a->installation, "installation file (tracking section, screen size)")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--out", a->out, "tracker calibration file to write")->required();
  sub->add_option("--recording", a->recording, "a head recording (tracker frame) instead of the live source")
      ->check(CLI::ExistingFile);
  sub->add_option("--distance-m", a->distance_m, "distance of the points in front of the film")->capture_default_str();
  sub->add_option("--points", a->points, "\"x,y,z x,y,z ...\" points in S instead of the film's corners and centre");
  sub->add_flag("--similarity", a->similarity, "fit a uniform scale too (trackers with a wrong size prior)");
  sub->add_flag("--headless", a->headless, "no window");
  sub->add_option("--hold-s", a->hold_s, "seconds to hold still at each point")->capture_default_str();
  sub->add_option("--timeout-s", a->timeout_s, "give up after this many seconds")->capture_default_str();
  sub->add_option("--viewer", a->viewer, "which of tracking.viewers wears the target (default 0)")
      ->check(CLI::Range(0, 15));
  return [a] { return run_tracker(*a); };
}

}  // namespace fog::calibrate
