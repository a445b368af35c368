// The live runtime end to end, as the `fogscreen` app: the off-screen demo with its emulated
// scanner and viewer (video, PNG frames, the model visible, a scanner unplug shown and
// recovered), and `fogscreen run` in a preview window (skips without a display; ctest runs it
// again under xvfb-run): its screenshot shows both outputs, a broken scene on reload keeps the
// old one, SIGHUP reloads, SIGTERM stops it cleanly.
#include <gtest/gtest.h>

#include <regex>

#include <fcntl.h>
#include <stdlib.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include <opencv2/videoio.hpp>

#include "fog/core/file.hpp"
#include "fog/test/support.hpp"
#include "fog/viewer/image.hpp"
#include "app_process.hpp"

namespace fs = std::filesystem;

namespace fog::test {
namespace {

const fs::path kContent = FOG_CONTENT_DIR;

TEST(RuntimeDemo, OffscreenWritesAVideoAndFramesThatShowTheModel) {
  TempDir dir;
  const fs::path out = dir / "demo";
  AppProcess app({"demo", "--offscreen", "--duration", "3", "--out", out.string()}, dir / "demo.log");
  ASSERT_EQ(app.wait(std::chrono::seconds(240)), 0) << app.log_text();
  const std::string log = app.log_text();
  EXPECT_NE(log.find("frames per second"), std::string::npos) << log;
  EXPECT_NE(log.find("head sample age per frame: p50"), std::string::npos) << log;
  EXPECT_NE(log.find("demo: wrote " + out.string()), std::string::npos) << log;
  std::printf("%s", log.c_str());

  // The video: 3 s at 25 fps, the outputs side by side.
  cv::VideoCapture video((out / "fogscreen-demo.avi").string());
  ASSERT_TRUE(video.isOpened());
  EXPECT_EQ(video.get(cv::CAP_PROP_FRAME_COUNT), 75);
  cv::Mat frame;
  ASSERT_TRUE(video.read(frame));
  EXPECT_EQ(frame.cols, 960);
  EXPECT_GT(frame.rows, 300);

  // PNG frames of both outputs, each with the sculpture in the middle.
  int fronts = 0, backs = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".png" || name.find("projector") == std::string::npos) continue;
    auto image = viewer::read_png(e.path());
    ASSERT_TRUE(image.ok()) << image.error().message;
    EXPECT_EQ(image->width, 1024);
    EXPECT_EQ(image->height, 768);
    EXPECT_GT(centre_bright_fraction(*image, 0, 0, image->width, image->height), 0.2) << name;
    fronts += name.find("front-projector") != std::string::npos;
    backs += name.find("back-projector") != std::string::npos;
  }
  EXPECT_GE(fronts, 2);
  EXPECT_EQ(fronts, backs);
}

TEST(RuntimeDemo, AnUnpluggedScannerShowsAsDownAndComesBack) {
  TempDir dir;
  AppProcess app({"demo", "--offscreen", "--no-video", "--fps", "5", "--duration", "10", "--unplug-at", "2.5", "--out",
                  (dir / "demo").string()},
                 dir / "demo.log");
  // While the scanner is unplugged, other programs take the freed pty numbers (as ctest -j2 and
  // any terminal do): the replugged scanner comes back under another /dev/pts/N, and a driver that
  // was given the old number would talk to one of these. The demo's stable link must follow it.
  ASSERT_TRUE(app.wait_for_log("cannot open", std::chrono::seconds(240))) << app.log_text();
  std::vector<int> others;
  for (int k = 0; k < 4; ++k) {
    const int fd = posix_openpt(O_RDWR | O_NOCTTY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(grantpt(fd), 0);
    ASSERT_EQ(unlockpt(fd), 0);
    others.push_back(fd);
  }
  const int rc = app.wait(std::chrono::seconds(240));
  for (int fd : others) close(fd);
  ASSERT_EQ(rc, 0) << app.log_text();
  const std::string log = app.log_text();
  const size_t unplug = log.find("unplugging the emulated scanner");
  ASSERT_NE(unplug, std::string::npos) << log;
  const size_t down = log.find("touch: down:", unplug);
  ASSERT_NE(down, std::string::npos) << log;
  EXPECT_NE(log.find("rendering goes on without touch", down), std::string::npos) << log;
  EXPECT_NE(log.find("touch: back: streaming", down), std::string::npos) << log;
}

bool have_display() { return std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY"); }

TEST(RuntimeRun, PreviewWindowShowsBothOutputs) {
  if (!have_display()) GTEST_SKIP() << "no display (DISPLAY unset); ctest runs this again under xvfb-run";
  TempDir dir;
  const fs::path shot = dir / "screenshot.png";
  AppProcess app({"run", (kContent / "default" / "installation.json").string(), "--preview", "--duration", "3", "--hud",
                  "--screenshot", shot.string()},
                 dir / "run.log");
  ASSERT_EQ(app.wait(std::chrono::seconds(180)), 0) << app.log_text();
  auto image = viewer::read_png(shot);
  ASSERT_TRUE(image.ok()) << image.error().message << "\n" << app.log_text();
  // Two 4:3 outputs side by side under a label bar.
  EXPECT_GT(image->width, image->height * 2);
  const int half = image->width / 2, top = 20, h = image->height - top;
  EXPECT_GT(centre_bright_fraction(*image, 0, top, half, h), 0.2);
  EXPECT_GT(centre_bright_fraction(*image, half, top, half, h), 0.2);
  // The labels and the HUD are drawn in (bright text at the top-left of each half).
  EXPECT_GT(bright_fraction(*image, 0, 0, 200, top, 150), 0.05);
  EXPECT_GT(bright_fraction(*image, half, 0, 200, top, 150), 0.05);
  const std::string log = app.log_text();
  // The presenter names its GL renderer (the runtime reads it to keep `auto` re-projection off on
  // software GL).
  EXPECT_TRUE(std::regex_search(log, std::regex("one preview window on GLFW: .*for 2 outputs"))) << log;
  // No scanner here: touch shows as not connected, rendering carries on.
  EXPECT_NE(log.find("touch: "), std::string::npos) << log;
}

TEST(RuntimeRun, ReloadsTheSceneKeepsTheOldOneOnABadFileAndStopsOnSigterm) {
  if (!have_display()) GTEST_SKIP() << "no display (DISPLAY unset); ctest runs this again under xvfb-run";
  TempDir dir;
  const fs::path site = dir / "site";
  fs::create_directories(site);
  for (const char* f :
       {"installation.json", "scene.json", "room.ply", "sculpture.obj", "sculpture.mtl", "sculpture.png"}) {
    fs::copy_file(kContent / "default" / f, site / f);
  }
  // Only the first scene: `run` refuses a site whose scenes[] names a file that is not there.
  std::string inst = *read_file(site / "installation.json");
  inst.replace(inst.find(R"("scenes": ["building.json"],)"), std::string(R"("scenes": ["building.json"],)").size(), "");
  write_text(site / "installation.json", inst);
  const std::string good = R"({"version": 1, "name": "NAME", "models": [{"path": "sculpture.obj"}]})";
  auto scene = [&](const std::string& name) {
    std::string text = good;
    text.replace(text.find("NAME"), 4, name);
    write_text(site / "scene.json", text);
    // File times have a coarse resolution on some file systems: make the change visible.
    fs::last_write_time(site / "scene.json", fs::file_time_type::clock::now());
  };
  scene("first");
  // --screenshot is written on the way out, also when SIGTERM ends the run (#20).
  AppProcess app({"run", (site / "installation.json").string(), "--preview", "--duration", "120", "--screenshot",
                  (dir / "last.png").string()},
                 dir / "run.log");
  ASSERT_TRUE(app.wait_for_log("scene: showing \"first\"", std::chrono::seconds(60))) << app.log_text();
  ASSERT_TRUE(app.wait_for_log("runtime: ", std::chrono::seconds(60))) << app.log_text();

  write_text(site / "scene.json", R"({"version": 1, "models": [{"path": "sculpture.obj"}, )");
  fs::last_write_time(site / "scene.json", fs::file_time_type::clock::now() + std::chrono::seconds(1));
  ASSERT_TRUE(app.wait_for_log("reload failed (scene files changed)", std::chrono::seconds(30))) << app.log_text();
  EXPECT_NE(app.log_text().find("keeping \"first\""), std::string::npos) << app.log_text();

  scene("second");
  fs::last_write_time(site / "scene.json", fs::file_time_type::clock::now() + std::chrono::seconds(2));
  ASSERT_TRUE(app.wait_for_log("scene: showing \"second\"", std::chrono::seconds(30))) << app.log_text();

  app.signal(SIGHUP);
  ASSERT_TRUE(app.wait_for_log("(SIGHUP)", std::chrono::seconds(30))) << app.log_text();
  ASSERT_TRUE(app.wait_for_log("scene: showing \"second\"", std::chrono::seconds(30), 2)) << app.log_text();

  app.signal(SIGTERM);
  EXPECT_EQ(app.wait(std::chrono::seconds(30)), 0) << app.log_text();
  EXPECT_NE(app.log_text().find("run: stopping (signal)"), std::string::npos) << app.log_text();
  EXPECT_NE(app.log_text().find("run: frames: "), std::string::npos) << app.log_text();
  EXPECT_TRUE(fs::exists(dir / "last.png")) << "the screenshot after SIGTERM\n" << app.log_text();
}

}  // namespace
}  // namespace fog::test
