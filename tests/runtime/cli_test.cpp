// The `fogscreen` command line as a user meets it (docs/cli.md): one test per row of the table in
// issue #15 (exit code and message), the command modules found from the build tree, and the
// progress helper that keeps '\r' out of log files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "app_process.hpp"
#include "fog/core/progress.hpp"
#include "fog/scenes/loaders.hpp"
#include "fog/test/support.hpp"
#include "fog/runtime/site.hpp"
#include "fog/viewer/films.hpp"
#include "fog/viewer/image.hpp"
#include "fog/viewer/projection.hpp"

namespace fs = std::filesystem;

namespace fog::test {
namespace {

const fs::path kContent = FOG_CONTENT_DIR;
const fs::path kInstallation = kContent / "default" / "installation.json";
constexpr auto kLimit = std::chrono::seconds(120);  // a bound for a hung process, not a timing

struct Outcome {
  int code = -1;
  std::string output;  // stdout and stderr together
};

Outcome run_app(const std::vector<std::string>& args, const TempDir& dir, const std::string& name = "app.log") {
  AppProcess app(args, dir / name);
  Outcome o;
  o.code = app.wait(kLimit);
  o.output = app.log_text();
  return o;
}

void expect_usage_error(const Outcome& o, const std::string& message) {
  EXPECT_EQ(o.code, 2) << o.output;
  EXPECT_NE(o.output.find(message), std::string::npos) << "expected \"" << message << "\" in:\n" << o.output;
}

const std::vector<std::string> kCommands = {
    "check", "demo", "emulate-lms200",       "info",         "localize", "reconstruct", "render",
    "run",   "scan", "simulate-acquisition", "stereo-match", "touch",    "track"};

TEST(Cli, MisspeltSubcommandSuggestsTheClosest) {
  TempDir dir;
  expect_usage_error(run_app({"rendr"}, dir), "unknown sub-command 'rendr'; did you mean 'render'?");
  expect_usage_error(run_app({"qwertyuiop"}, dir), "unknown sub-command 'qwertyuiop'");
}

TEST(Cli, HelpListsEveryCommandAndHelpsWithOne) {
  TempDir dir;
  const Outcome all = run_app({"help"}, dir);
  EXPECT_EQ(all.code, 0) << all.output;
  for (const auto& c : kCommands) {
    EXPECT_NE(all.output.find("\n  " + c + " "), std::string::npos) << c << " missing from:\n" << all.output;
  }
  EXPECT_EQ(all.output.find("unavailable"), std::string::npos) << all.output;
  const Outcome render = run_app({"help", "render"}, dir);
  EXPECT_EQ(render.code, 0) << render.output;
  EXPECT_NE(render.output.find("--eye"), std::string::npos) << render.output;
  const Outcome scan = run_app({"scan", "--help"}, dir);
  EXPECT_EQ(scan.code, 0) << scan.output;
  EXPECT_NE(scan.output.find("--list-usb"), std::string::npos) << scan.output;
  expect_usage_error(run_app({"help", "rendr"}, dir), "did you mean 'render'?");
  // Every command's module loads and registers it (a table/module mismatch is a build error).
  for (const auto& c : kCommands) {
    const Outcome one = run_app({"help", c}, dir);
    EXPECT_EQ(one.code, 0) << c << ":\n" << one.output;
    EXPECT_NE(one.output.find("fogscreen " + c), std::string::npos) << one.output;
  }
}

// Start-up loads only what a command uses (docs/architecture.md, "Apps"): the light commands load
// neither GL nor OpenCV's video stack nor the reconstruction code. The dynamic loader's own trace
// (LD_DEBUG=libs, inherited by the child) lists every library the process initialises.
TEST(Cli, LightCommandsLoadNoGlVideoOrReconstruction) {
  TempDir dir;
  ASSERT_EQ(::setenv("LD_DEBUG", "libs", 1), 0);
  auto loaded = [](const Outcome& o, const std::string& library) {
    return std::regex_search(o.output, std::regex("calling init: [^\\n]*/" + library));
  };
  const std::vector<std::string> heavy = {
      "libOSMesa",           "libglfw",       "libopencv_videoio",    "libopencv_imgcodecs",
      "libopencv_objdetect", "libfog_viewer", "libfog_reconstruction"};
  for (const std::string command : {"info", "scan", "touch", "track"}) {
    const Outcome o = run_app({command, "--help"}, dir, command + ".log");
    EXPECT_EQ(o.code, 0) << o.output;
    for (const auto& library : heavy) EXPECT_FALSE(loaded(o, library)) << command << " loads " << library;
  }
  // The trace does show them where they are used.
  const Outcome run = run_app({"run", "--help"}, dir, "run.log");
  EXPECT_EQ(run.code, 0) << run.output;
  EXPECT_TRUE(loaded(run, "libfog_viewer")) << run.output.substr(0, 2000);
  EXPECT_TRUE(loaded(run, "libopencv_videoio"));
  ::unsetenv("LD_DEBUG");
}

TEST(Cli, VersionPrintsTheVersion) {
  TempDir dir;
  const Outcome o = run_app({"--version"}, dir);
  EXPECT_EQ(o.code, 0) << o.output;
  EXPECT_TRUE(std::regex_search(o.output, std::regex("^fogscreen [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << o.output;
}

TEST(Cli, UnknownOptionIsReportedAsSuchBeforeMissingOnes) {
  TempDir dir;
  expect_usage_error(run_app({"render", "--bogus"}, dir), "fogscreen render: error: unknown option '--bogus'");
  expect_usage_error(run_app({"render", "--eys", "0,0,2", "--out", (dir / "o").string()}, dir),
                     "unknown option '--eys'; did you mean '--eye'?");
  expect_usage_error(run_app({"--log-levl", "debug", "info", "x.ply"}, dir),
                     "unknown option '--log-levl'; did you mean '--log-level'?");
  // A negative number is a value, not an option.
  const Outcome negative = run_app({"render", "--eye", "-0.5,0,2"}, dir);
  expect_usage_error(negative, "--out is required");
}

TEST(Cli, UsageErrorsExitWithTwo) {
  TempDir dir;
  expect_usage_error(run_app({}, dir), "a sub-command is required");
  expect_usage_error(run_app({"render", "--eye", "0,0,2"}, dir), "--out is required");
  expect_usage_error(run_app({"info"}, dir), "models is required");
  expect_usage_error(run_app({"render", "--eye", "1,2", "--out", (dir / "o").string()}, dir), "--eye");
  expect_usage_error(run_app({"render", "--fps", "fast", "--out", (dir / "o").string()}, dir), "--fps");
  expect_usage_error(run_app({"info", "--json=maybe", "x.ply"}, dir), "--json");
  expect_usage_error(run_app({"--log-level", "loud", "info", "x.ply"}, dir), "'loud' is not one of");
  expect_usage_error(run_app({"info", "--help", "--bogus"}, dir), "unknown option '--bogus'");
}

TEST(Cli, PortsAreRangeChecked) {
  TempDir dir;
  expect_usage_error(run_app({"touch", "--installation", kInstallation.string(), "--tuio", "127.0.0.1:99999"}, dir),
                     "the port must be 1..65535");
  expect_usage_error(run_app({"touch", "--installation", kInstallation.string(), "--tuio", "127.0.0.1:0"}, dir),
                     "the port must be 1..65535");
  expect_usage_error(run_app({"track", "--source", "opentrack", "--port", "70000"}, dir),
                     "\"70000\" is not a port (1..65535)");
}

TEST(Cli, UnresolvableTuioHostFailsAtStart) {
  TempDir dir;
  const Outcome o = run_app({"touch", "--installation", kInstallation.string(), "--port", "/dev/null", "--tuio",
                             "nosuchhost.invalid:3333", "--duration", "30"},
                            dir);
  EXPECT_EQ(o.code, 1) << o.output;
  EXPECT_NE(o.output.find("nosuchhost.invalid"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("cannot resolve host"), std::string::npos) << o.output;
}

// A value that starts with '-' and is none of the command's options is the option's value.
TEST(Cli, ValuesMayStartWithADash) {
  TempDir dir;
  const std::string model = (kContent / "default" / "room.ply").string();
  const Outcome o = run_app({"info", "--scene-entry", "--up-axis", "-y", model}, dir);
  EXPECT_EQ(o.code, 0) << o.output;
  EXPECT_NE(o.output.find("\"up_axis\":\"-y\""), std::string::npos) << o.output;
  const Outcome bad = run_app({"info", "--scene-entry", "--up-axis", "-q", model}, dir);
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("up_axis"), std::string::npos) << bad.output;
  // An option of the command after a value-taking one is still that option.
  expect_usage_error(run_app({"render", "--eye", "--out", (dir / "o").string()}, dir), "--eye");
}

TEST(Cli, NumbersMustBeFinite) {
  TempDir dir;
  expect_usage_error(run_app({"render", "--eye", "nan,0,2", "--out", (dir / "o").string()}, dir),
                     "\"nan\" is not a finite number");
  expect_usage_error(run_app({"render", "--eye", "0,inf,2", "--out", (dir / "o").string()}, dir),
                     "\"inf\" is not a finite number");
  expect_usage_error(run_app({"touch", "--installation", kInstallation.string(), "--duration", "-1"}, dir),
                     "--duration");
  EXPECT_FALSE(fs::exists(dir / "o"));
}

// Mean pixel position of `rgb` (within 60 per channel) in `image`; nullopt when absent.
std::optional<Vec2> colour_centre(const viewer::Image& image, std::array<uint8_t, 3> rgb) {
  Vec2 sum(0, 0);
  size_t n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 0; x < image.width; ++x) {
      const uint8_t* p = image.pixel(x, y);
      if (std::abs(p[0] - rgb[0]) <= 60 && std::abs(p[1] - rgb[1]) <= 60 && std::abs(p[2] - rgb[2]) <= 60) {
        sum += Vec2(x + 0.5, y + 0.5);
        ++n;
      }
    }
  }
  if (n == 0) return std::nullopt;
  return sum / double(n);
}

// A coloured point in the scene (metres, the frame the scene is placed in).
struct ColourMarker {
  Vec3 p;
  std::array<uint8_t, 3> rgb;
};
// markers.ply (7 px points) and scene.json showing it on black, in `dir`.
void write_marker_scene(const fs::path& dir, const std::vector<ColourMarker>& markers) {
  scenes::Model cloud;
  for (const auto& m : markers) {
    cloud.positions.insert(cloud.positions.end(), {float(m.p.x()), float(m.p.y()), float(m.p.z())});
    cloud.colors.insert(cloud.colors.end(), {m.rgb[0], m.rgb[1], m.rgb[2], 255});
  }
  cloud.recompute_bounds();
  ASSERT_TRUE(scenes::write_ply(dir / "markers.ply", cloud).ok());
  write_text(dir / "scene.json", R"({"version": 1, "name": "markers", "background": [0, 0, 0],
    "models": [{"path": "markers.ply", "point_size_px": 7}]})");
}

TEST(Cli, RenderTwoEyesRendersEachSideForItsOwnViewer) {
  // `render --eye A --eye B`, A in front and B behind: coloured markers land, in each side's view
  // and in its mirrored projector output, where that side's own viewer's projection puts them.
  TempDir dir;
  const std::vector<ColourMarker> markers{{{-0.5, 0.3, 0.1}, {255, 0, 0}},
                                          {{0.4, -0.2, -0.1}, {0, 255, 0}},
                                          {{0.0, 0.0, 0.3}, {0, 0, 255}},
                                          {{0.3, 0.4, -0.4}, {255, 255, 0}}};
  write_marker_scene(dir.path(), markers);
  write_text(dir / "installation.json", R"({"version": 1, "name": "two viewers",
    "screen": {"width_m": 2.0, "height_m": 1.5},
    "outputs": [{"name": "front-projector", "view": "front", "size_px": [320, 240], "mirror_x": true},
                {"name": "back-projector", "view": "back", "size_px": [320, 240], "mirror_x": true}],
    "scene": "scene.json"})");
  const Vec3 front_eye(0.3, 0.2, 1.5), back_eye(-0.2, 0.1, -1.8);
  const fs::path out = dir / "out";
  const Outcome o = run_app({"render", "--installation", (dir / "installation.json").string(), "--eye", "0.3,0.2,1.5",
                             "--eye", "-0.2,0.1,-1.8", "--views", "--out", out.string()},
                            dir);
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_NE(o.output.find("viewer 0"), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("viewer 1"), std::string::npos) << o.output;
  for (Side side : {Side::kFront, Side::kBack}) {
    const Vec3& eye = side == Side::kFront ? front_eye : back_eye;
    const auto f = viewer::off_axis_frustum(viewer::view_corners(side, 2.0, 1.5), eye, 0.05, 100.0);
    const viewer::OutputMapping mirror(320, 240, true, std::nullopt);
    for (const bool projector : {false, true}) {
      const std::string name = std::string(to_string(side)) + (projector ? "-projector" : "");
      auto image = viewer::read_png(out / (name + ".png"));
      ASSERT_TRUE(image.ok()) << image.error().message;
      int checked = 0;
      for (const auto& m : markers) {
        auto p = viewer::project_to_pixel(f, m.p, image->width, image->height);
        if (!p || p->x() < 6 || p->y() < 6 || p->x() > image->width - 6 || p->y() > image->height - 6) continue;
        if (projector) *p = mirror.view_to_output(*p);
        const auto found = colour_centre(*image, m.rgb);
        ASSERT_TRUE(found.has_value()) << name << ": marker not found near " << p->transpose();
        EXPECT_LT((*found - *p).norm(), 1.5)
            << name << ": at " << found->transpose() << ", predicted " << p->transpose();
        ++checked;
      }
      EXPECT_GE(checked, 3) << name;
    }
  }
  // Each --eye must be three finite numbers.
  expect_usage_error(run_app({"render", "--eye", "0,0,2", "--eye", "1,2", "--out", out.string()}, dir), "--eye");
}

TEST(Cli, RenderSeveralFilmsRendersEveryOutputOfEveryFilmFromTheRoomEye) {
  // Three films in a room (two side by side, one at 90 degrees) and markers placed in R: one eye
  // in R in front of all three; every front output shows the markers where that film's own
  // projection of the eye (carried into its S_i) puts them, and every output of every film is
  // written.
  TempDir dir;
  const std::vector<ColourMarker> markers{
      {{-1.3, 0.3, 0.2}, {255, 0, 0}},   {{-0.6, -0.3, -0.1}, {0, 255, 0}},
      {{0.7, 0.2, 0.1}, {0, 0, 255}},    {{1.4, -0.3, -0.2}, {255, 255, 0}},
      {{2.4, 0.3, -0.6}, {255, 0, 255}}, {{2.3, -0.2, -1.4}, {0, 255, 255}}};  // in R
  write_marker_scene(dir.path(), markers);
  write_text(dir / "installation.json", R"({"version": 1, "name": "three films",
    "films": [
      {"name": "left", "width_m": 2.0, "height_m": 1.5, "position_m": [-1.0, 0, 0]},
      {"name": "right", "width_m": 2.0, "height_m": 1.5, "position_m": [1.0, 0, 0]},
      {"name": "side", "width_m": 1.6, "height_m": 1.5, "position_m": [2.6, 0, -1.0], "rotation_deg": [0, -90, 0]}],
    "outputs": [
      {"name": "left-front", "film": "left", "view": "front", "size_px": [240, 180]},
      {"name": "left-back", "film": "left", "view": "back", "size_px": [240, 180], "mirror_x": true},
      {"name": "right-front", "film": "right", "view": "front", "size_px": [240, 180], "mirror_x": true},
      {"name": "right-back", "film": "right", "view": "back", "size_px": [240, 180]},
      {"name": "side-front", "film": "side", "view": "front", "size_px": [192, 180]},
      {"name": "side-back", "film": "side", "view": "back", "size_px": [192, 180]}],
    "scene": "scene.json"})");
  auto site = runtime::load_site(dir / "installation.json");
  ASSERT_TRUE(site.ok()) << site.error().message;
  const auto films = viewer::film_geometry(site->installation);
  ASSERT_EQ(films.size(), 3u);
  const Vec3 eye_room(0.2, 0.1, 2.6);
  const fs::path out = dir / "out";
  const Outcome o = run_app({"render", "--installation", (dir / "installation.json").string(), "--eye", "0.2,0.1,2.6",
                             "--views", "--out", out.string()},
                            dir);
  ASSERT_EQ(o.code, 0) << o.output;
  for (const auto& output : site->installation.outputs) {
    EXPECT_TRUE(fs::exists(out / (output.name + ".png"))) << output.name;
  }
  for (const char* film : {"left", "right", "side"}) {
    EXPECT_TRUE(fs::exists(out / ("view-" + std::string(film) + "-front.png"))) << film;
    EXPECT_TRUE(fs::exists(out / ("view-" + std::string(film) + "-back.png"))) << film;
  }
  int checked_total = 0;
  for (const auto& output : site->installation.outputs) {
    const auto& film = films[output.film_index];
    const auto eye = viewer::eye_in_film(film, eye_room);
    ASSERT_EQ(eye.side, Side::kFront) << film.name << ": the eye stands in front of every film";
    if (output.view != Side::kFront) continue;
    const auto f =
        viewer::off_axis_frustum(viewer::view_corners(Side::kFront, film.width_m, film.height_m), eye.eye_m, 0.05, 100);
    auto image = viewer::read_png(out / (output.name + ".png"));
    ASSERT_TRUE(image.ok()) << image.error().message;
    const viewer::OutputMapping mapping(image->width, image->height, output.mirror_x, std::nullopt);
    int checked = 0;
    for (const auto& m : markers) {
      auto p = viewer::project_to_pixel(f, film.T_S_from_R() * m.p, image->width, image->height);
      if (!p || p->x() < 6 || p->y() < 6 || p->x() > image->width - 6 || p->y() > image->height - 6) continue;
      *p = mapping.view_to_output(*p);
      const auto found = colour_centre(*image, m.rgb);
      ASSERT_TRUE(found.has_value()) << output.name << ": marker not found near " << p->transpose();
      EXPECT_LT((*found - *p).norm(), 1.5)
          << output.name << ": at " << found->transpose() << ", predicted " << p->transpose();
      ++checked;
    }
    EXPECT_GE(checked, 1) << output.name;
    checked_total += checked;
  }
  EXPECT_GE(checked_total, 5);
}

TEST(Cli, ScanWithoutAnyScanExitsNonZero) {
  TempDir dir;
  const Outcome o = run_app({"scan", "--port", "/dev/null", "--seconds", "1"}, dir);
  EXPECT_EQ(o.code, 3) << o.output;
  EXPECT_NE(o.output.find("no scan was ever received"), std::string::npos) << o.output;
}

TEST(Cli, ListUsbSaysWhenItFoundNothing) {
  TempDir dir;
  const Outcome o = run_app({"scan", "--list-usb"}, dir);
  if (o.code == 0) {
    EXPECT_NE(o.output.find("/dev/"), std::string::npos) << "exit 0 must list an adapter:\n" << o.output;
  } else {
    EXPECT_EQ(o.code, 1) << o.output;
    EXPECT_NE(o.output.find("no USB serial adapter found"), std::string::npos) << o.output;
  }
}

TEST(Cli, OutputPathsAreCheckedBeforeTheWork) {
  TempDir dir;
  fs::create_directories(dir / "dataset");
  expect_usage_error(run_app({"reconstruct", (dir / "dataset").string(), "--out", "/nonexistent/x.ply"}, dir),
                     "--out: cannot write /nonexistent/x.ply: the folder /nonexistent does not exist");
  expect_usage_error(run_app({"reconstruct", (dir / "dataset").string(), "--out", dir.path().string()}, dir),
                     "is a folder, not a file");
  write_text(dir / "file", "x");
  expect_usage_error(run_app({"render", "--eye", "0,0,2", "--out", (dir / "file" / "frames").string()}, dir),
                     "is not a folder");
  expect_usage_error(run_app({"simulate-acquisition", "--out", (dir / "file" / "set").string()}, dir),
                     "is not a folder");
}

TEST(Cli, ProgressInALogFileIsPlainLines) {
  TempDir dir;
  const Outcome o = run_app({"simulate-acquisition", "--out", (dir / "set").string(), "--panoramas", "2", "--size",
                             "64", "--fraction", "0.02"},
                            dir);
  ASSERT_EQ(o.code, 0) << o.output;
  EXPECT_EQ(o.output.find('\r'), std::string::npos) << o.output;
  EXPECT_NE(o.output.find("simulate-acquisition ["), std::string::npos) << o.output;
}

std::string read_back(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string out;
  char buf[256];
  while (size_t n = std::fread(buf, 1, sizeof buf, f)) out.append(buf, n);
  return out;
}

TEST(Progress, PlainLinesOnAFileAtStageChangesAndTheEnd) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    // An interval no test run reaches: only stage changes and the end write lines.
    Progress p("job", {.out = f, .plain_interval_s = 1e9});
    for (int i = 0; i <= 50; ++i) p.update(i / 100.0, "first");
    for (int i = 50; i <= 100; ++i) p.update(i / 100.0, "second");
  }
  const std::string text = read_back(f);
  std::fclose(f);
  EXPECT_EQ(text.find('\r'), std::string::npos);
  EXPECT_EQ(text, Progress::format_line("job", 0.0, "first") + "\n" + Progress::format_line("job", 0.5, "second") +
                      "\n" + Progress::format_line("job", 1.0, "second") + "\n");
}

TEST(Progress, BarOnATerminalIsRedrawnAndEndsTheLine) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Progress p("job", {.out = f, .terminal = true});
  p.update(0.25, "a");
  p.update(0.25, "a");  // unchanged: not redrawn
  p.update(std::nan(""), "a");
  p.update(2.0, "a");
  p.finish();
  p.update(0.5, "after");  // after finish(): nothing
  const std::string text = read_back(f);
  std::fclose(f);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\r'), 3) << text;
  EXPECT_EQ(text.back(), '\n');
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 1);
  EXPECT_NE(text.find("100%"), std::string::npos);
  EXPECT_EQ(Progress::format_line("", 0.5, ""), "[" + std::string(20, '#') + std::string(20, ' ') + "]  50%");
}

}  // namespace
}  // namespace fog::test
