// fogscreen-calibrate projector: per output, a test grid and corner-pin editing (mouse drag,
// keyboard nudges down to 0.1 px), with the warped grid previewed live, and the mirror toggle;
// saved into the installation's outputs[].warp_corners_px and mirror_x. Headless: --corners.
#include <cstdio>

#include <fmt/format.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "commands.hpp"
#include "fog/calibration/projector_warp.hpp"
#include "fog/scenes/installation.hpp"
#include "window.hpp"

namespace fog::calibrate {
namespace {

constexpr double kPickRadiusPx = 40;  // a click this close to a corner grabs it
constexpr double kNudgePx = 1.0;
constexpr double kFineNudgePx = 0.1;     // with Shift
constexpr double kCoarseNudgePx = 10.0;  // with Ctrl
constexpr int kGridCells = 16;

struct ProjectorArgs {
  std::string installation;
  std::string output;
  std::string corners;
  std::string mirror;  // "", "on", "off"
  bool reset = false;
  bool headless = false;
  int monitor = -1;
  std::string screenshot;  // write the preview to this PNG once (documentation, tests)
};

cv::Mat test_grid(cv::Size size, const std::string& name, bool back) {
  cv::Mat img(size, CV_8UC3, cv::Scalar(0, 0, 0));
  for (int i = 0; i <= kGridCells; ++i) {
    const int x = std::min(size.width - 1, i * size.width / kGridCells);
    const int y = std::min(size.height - 1, i * size.height / kGridCells);
    const cv::Scalar c = i % 4 == 0 ? cv::Scalar(255, 255, 255) : cv::Scalar(120, 120, 120);
    cv::line(img, {x, 0}, {x, size.height - 1}, c, i % 4 == 0 ? 2 : 1);
    cv::line(img, {0, y}, {size.width - 1, y}, c, i % 4 == 0 ? 2 : 1);
  }
  const cv::Point centre(size.width / 2, size.height / 2);
  cv::circle(img, centre, size.height / 4, cv::Scalar(0, 200, 255), 2, cv::LINE_AA);
  cv::circle(img, centre, size.height / 8, cv::Scalar(0, 200, 255), 1, cv::LINE_AA);
  draw_text(img, "TL", {20, 50}, 1.2, {0, 0, 255});
  draw_text(img, "TR", {size.width - 80, 50}, 1.2, {0, 255, 0});
  draw_text(img, "BR", {size.width - 80, size.height - 30}, 1.2, {255, 0, 0});
  draw_text(img, "BL", {20, size.height - 30}, 1.2, {0, 255, 255});
  draw_text(img, fmt::format("{} ({} view)", name, back ? "back" : "front"), centre + cv::Point(-150, -20), 1.0);
  draw_text(img, fmt::format("{}x{}", size.width, size.height), centre + cv::Point(-60, 30), 0.9);
  return img;
}

cv::Mat preview(const cv::Mat& grid, const calibration::CornerPinEditor& ed, bool show_help) {
  cv::Mat src = grid;
  if (ed.mirror_x()) cv::flip(grid, src, 1);
  cv::Mat out(grid.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  auto h = calibration::corner_pin_homography(grid.cols, grid.rows, ed.corners());
  if (h.ok()) {
    cv::Matx33d m;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) m(r, c) = (*h)(r, c);
    cv::warpPerspective(src, out, m, grid.size(), cv::INTER_LINEAR, cv::BORDER_CONSTANT);
  } else {
    draw_text(out, h.error().message, {20, grid.rows / 2}, 0.6, {0, 0, 255});
  }
  static const char* names[4] = {"TL", "TR", "BR", "BL"};
  for (int i = 0; i < 4; ++i) {
    const auto& c = ed.corners()[static_cast<size_t>(i)];
    const cv::Point p(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
    const bool sel = i == ed.selected();
    cv::circle(out, p, sel ? 14 : 9, sel ? cv::Scalar(0, 255, 255) : cv::Scalar(255, 0, 255), 2, cv::LINE_AA);
    const cv::Point label(std::clamp(p.x + 12, 10, grid.cols - 260),
                          std::clamp(p.y + (i < 2 ? 30 : -20), 30, grid.rows - 10));
    draw_text(out, fmt::format("{} {:.1f}, {:.1f}", names[i], c.x(), c.y()), label, 0.6,
              sel ? cv::Scalar(0, 255, 255) : cv::Scalar(255, 0, 255));
  }
  if (show_help) {
    draw_text(out,
              fmt::format("drag a corner | Tab/1-4 select | arrows 1 px, Shift 0.1 px, Ctrl 10 px | "
                          "M mirror ({}) | R reset | S save | Esc quit{}",
                          ed.mirror_x() ? "on" : "off", ed.dirty() ? " | UNSAVED" : ""),
              {20, grid.rows / 2 + 80}, 0.55, {255, 255, 255});
  }
  return out;
}

int run_projector(const ProjectorArgs& a) {
  auto inst = scenes::load_installation(a.installation);
  if (!inst.ok()) {
    std::fprintf(stderr, "%s\n", inst.error().message.c_str());
    return kExitUsage;
  }
  const scenes::OutputConfig* out = nullptr;
  std::string names;
  for (const auto& o : inst->outputs) {
    names += (names.empty() ? "" : ", ") + o.name;
    if (o.name == a.output || (a.output.empty() && !out)) out = &o;
  }
  if (!out) {
    std::fprintf(stderr, "%s: no output named '%s' (outputs: %s)\n", a.installation.c_str(), a.output.c_str(),
                 names.c_str());
    return kExitUsage;
  }
  const int w = out->size_px[0], h = out->size_px[1];
  std::optional<calibration::Corners> initial;
  if (out->warp_corners_px) {
    calibration::Corners c;
    for (size_t i = 0; i < 4; ++i) c[i] = Vec2((*out->warp_corners_px)[i][0], (*out->warp_corners_px)[i][1]);
    initial = c;
  }
  bool mirror = out->mirror_x;
  if (a.mirror == "on") mirror = true;
  if (a.mirror == "off") mirror = false;
  calibration::CornerPinEditor ed(w, h, initial, mirror);
  if (a.reset) ed.reset();
  if (!a.corners.empty()) {
    auto c = calibration::parse_corners(a.corners);
    if (!c.ok()) {
      std::fprintf(stderr, "%s\n", c.error().message.c_str());
      return kExitUsage;
    }
    for (int i = 0; i < 4; ++i) {
      ed.select(i);
      ed.move_selected_to((*c)[static_cast<size_t>(i)]);
    }
    ed.select(0);
  }
  auto save = [&]() -> bool {
    const bool identity = ed.corners() == calibration::identity_corners(w, h);
    std::optional<calibration::Corners> corners;
    if (!identity) corners = ed.corners();
    if (auto s = calibration::save_output_warp(a.installation, out->name, corners, ed.mirror_x()); !s) {
      std::fprintf(stderr, "%s\n", s.error().message.c_str());
      return false;
    }
    ed.mark_saved();
    const auto& c = ed.corners();
    std::printf("wrote %s: outputs[%s].warp_corners_px = %s, mirror_x = %s\n", a.installation.c_str(),
                out->name.c_str(),
                identity ? "(none)"
                         : fmt::format("[[{:.2f}, {:.2f}], [{:.2f}, {:.2f}], [{:.2f}, {:.2f}], [{:.2f}, {:.2f}]]",
                                       c[0].x(), c[0].y(), c[1].x(), c[1].y(), c[2].x(), c[2].y(), c[3].x(), c[3].y())
                               .c_str(),
                ed.mirror_x() ? "true" : "false");
    std::fflush(stdout);
    return true;
  };
  const cv::Mat grid = test_grid({w, h}, out->name, out->view == Side::kBack);
  if (a.headless) {
    if (a.corners.empty() && a.mirror.empty() && !a.reset) {
      std::fprintf(stderr, "projector --headless needs --corners, --mirror-x or --reset\n");
      return kExitUsage;
    }
    if (!ed.valid()) {
      std::fprintf(stderr, "corner pin: the corners do not form a convex quad\n");
      return kExitUsage;
    }
    if (!a.screenshot.empty()) cv::imwrite(a.screenshot, preview(grid, ed, false));
    return save() ? kExitOk : kExitFailed;
  }
  auto win = Window::open("fogscreen-calibrate projector: " + out->name, w, h, a.monitor);
  if (!win.ok()) {
    std::fprintf(stderr, "%s\n", win.error().message.c_str());
    return kExitUsage;
  }
  auto& window = **win;
  bool dragging = false;
  Vec2 grab_offset = Vec2::Zero();
  bool shot_done = false;
  while (!window.should_close()) {
    const cv::Point2d cur = window.cursor();
    const Vec2 p(cur.x, cur.y);
    if (window.mouse_pressed() && ed.pick(p, kPickRadiusPx)) {
      dragging = true;
      grab_offset = ed.corners()[static_cast<size_t>(ed.selected())] - p;
    }
    if (dragging && window.mouse_down()) ed.move_selected_to(p + grab_offset);
    if (!window.mouse_down()) dragging = false;
    bool quit = false;
    for (const auto& k : window.take_keys()) {
      const double step = k.shift ? kFineNudgePx : k.control ? kCoarseNudgePx : kNudgePx;
      using viewer::Key;
      if (k.key == Key::kTab) {
        ed.select_next();
      } else if (k.key == Key::kCharacter && k.character >= '1' && k.character <= '4') {
        ed.select(k.character - '1');
      } else if (k.key == Key::kLeft) {
        ed.nudge(-step, 0);
      } else if (k.key == Key::kRight) {
        ed.nudge(step, 0);
      } else if (k.key == Key::kUp) {
        ed.nudge(0, -step);
      } else if (k.key == Key::kDown) {
        ed.nudge(0, step);
      } else if (k.is('m')) {
        ed.toggle_mirror();
      } else if (k.is('r')) {
        ed.reset();
      } else if (k.is('s')) {
        if (ed.valid()) save();
      } else if (k.key == Key::kEscape || k.is('q')) {
        quit = true;
      }
    }
    const cv::Mat img = preview(grid, ed, true);
    if (!a.screenshot.empty() && !shot_done) {
      cv::imwrite(a.screenshot, img);
      shot_done = true;
    }
    window.show(img);
    if (quit) break;
    window.poll(0.01);
  }
  if (ed.dirty()) std::fprintf(stderr, "projector: quit with unsaved changes (press S to save)\n");
  return kExitOk;
}

}  // namespace

Runner add_projector_command(CLI::App& app) {
  auto a = std::make_shared<ProjectorArgs>();
  auto* sub = app.add_subcommand("projector", "Projector corner pin (keystone) and mirroring of one output");
  sub->add_option("--installation", a->installation, "installation file; outputs[].warp_corners_px is written back")
      ->required()
      ->check(CLI::ExistingFile);
  sub->add_option("--output", a->output, "output name (default: the first output)");
  sub->add_option("--corners", a->corners, "\"x,y x,y x,y x,y\": where the image's TL TR BR BL land, output pixels");
  sub->add_option("--mirror-x", a->mirror, "on or off")->check(CLI::IsMember({"on", "off"}));
  sub->add_flag("--reset", a->reset, "start from no warp");
  sub->add_flag("--headless", a->headless, "no window: write --corners / --mirror-x / --reset and exit");
  sub->add_option("--monitor", a->monitor, "full screen on this monitor index (the projector)");
  sub->add_option("--screenshot", a->screenshot, "write the preview to this PNG");
  return [a] { return run_projector(*a); };
}

}  // namespace fog::calibrate
