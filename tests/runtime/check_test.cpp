// fogscreen check (runtime/check.hpp): one test per problem of issue #15 in-process through
// check_site, that `run` and `render` (load_site with scenes) refuse the same files, the operator
// logs of devices that stay down, and one process test of the command's exit code and output.
#include "fog/runtime/check.hpp"

#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include "fog/core/log.hpp"
#include "fog/runtime/devices.hpp"
#include "fog/runtime/site.hpp"
#include "fog/test/support.hpp"
#include "fog/touch/lms200_source.hpp"
#include "fog/touch/touch_calibration.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {
namespace {

using fog::test::write_text;

constexpr const char* kCube =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n"
    "0 0 0\n0.1 0 0\n0 0.1 0\n";

// A small clean site: one output, one scene with one point cloud, no devices.
class SiteDir {
 public:
  SiteDir() {
    write_text(dir_ / "cube.ply", kCube);
    scene("scene.json", R"({"version": 1, "models": [{"path": "cube.ply"}]})");
    inst = Json::parse(R"({"version": 1, "screen": {"width_m": 2.0, "height_m": 1.5},
      "outputs": [{"name": "front", "view": "front", "size_px": [64, 48]}], "scene": "scene.json"})");
  }
  void scene(const std::string& name, const std::string& text) { write_text(dir_ / name, text); }
  void file(const std::string& name, const std::string& text) { write_text(dir_ / name, text); }
  fs::path write() {
    write_text(dir_ / "site.json", inst.dump(2));
    return dir_ / "site.json";
  }
  fs::path path(const std::string& name) const { return dir_ / name; }
  Json inst;

 private:
  fog::test::TempDir dir_;
};

CheckOptions offline() {
  CheckOptions o;
  o.devices = false;
  o.display = false;
  return o;
}

std::string all(const SiteReport& r) {
  std::string s;
  for (const auto& p : r.problems) s += format_problem(p) + "\n";
  return s;
}

// The problem with this field whose message contains `text`, else null.
const Problem* find(const SiteReport& r, const std::string& field, const std::string& text,
                    Severity severity = Severity::kError) {
  for (const auto& p : r.problems) {
    if (p.field == field && p.message.find(text) != std::string::npos && p.severity == severity) return &p;
  }
  return nullptr;
}

Json touch_section(const std::string& port = "/dev/null") {
  return Json::parse(R"({"scanner": {"port": ")" + port + R"("},
    "placement": {"position_m": [0.0, -0.85], "rotation_deg": 90}, "tuio": {"enabled": false}})");
}

TEST(Check, ACleanSiteHasNoProblems) {
  SiteDir s;
  const auto r = check_site(s.write());
  EXPECT_TRUE(r.problems.empty()) << all(r);
  EXPECT_TRUE(r.clean(true));
  EXPECT_EQ(r.scenes_checked, 1u);
  EXPECT_EQ(r.models_checked, 1u);
}

// Issue #15: render accepted fov_deg 190, a misspelt touch.placment and runtime.idle_rest_s.
TEST(Check, SectionErrorsAreReportedAllAtOnceWithTheirFields) {
  SiteDir s;
  s.inst["touch"] = Json::parse(R"({"scanner": {"port": "/dev/null", "fov_deg": 190},
    "placment": {"position_m": [0.0, -0.85], "rotation_deg": 90}})");
  s.inst["runtime"] = Json::parse(R"({"idle_rest_s": 3})");
  s.inst["scenes"] = Json::array({"nothere.json"});
  const fs::path file = s.write();
  const auto r = check_site(file, offline());
  const std::string text = all(r);
  EXPECT_NE(find(r, "touch.scanner.fov_deg", "190"), nullptr) << text;
  EXPECT_NE(find(r, "touch.placment", "did you mean \"placement\""), nullptr) << text;
  EXPECT_NE(find(r, "runtime.idle_rest_s", "did you mean \"idle_reset_s\""), nullptr) << text;
  // Not stopped by the installation's own errors: its scenes are checked too.
  EXPECT_NE(find(r, "scenes[0]", "nothere.json: no such file"), nullptr) << text;
  for (const auto& p : r.problems) {
    if (p.field != "scenes[0]") {
      EXPECT_EQ(p.file, file.string()) << format_problem(p);
    }
  }
  EXPECT_FALSE(r.clean());
}

TEST(Check, RenderRefusesWhatRunRefuses) {
  // `run`, `render` and `demo` read with load_site_with_scenes; `touch` and `track` with load_site.
  auto refused = [](const fs::path& f, const std::string& text) {
    auto shown = load_site_with_scenes(f);
    ASSERT_FALSE(shown.ok()) << f;
    EXPECT_NE(shown.error().message.find(text), std::string::npos) << shown.error().message;
  };
  {
    SiteDir s;
    s.inst["touch"] = Json::parse(R"({"scanner": {"port": "/dev/null", "fov_deg": 190},
      "placement": {"position_m": [0.0, -0.85], "rotation_deg": 90}})");
    refused(s.write(), "touch.scanner.fov_deg");
  }
  {
    SiteDir s;
    s.inst["runtime"] = Json::parse(R"({"idle_rest_s": 3})");
    refused(s.write(), "runtime.idle_rest_s");
  }
  {
    SiteDir s;
    s.inst["scenes"] = Json::array({"nothere.json"});
    const fs::path f = s.write();
    refused(f, "site.json: scenes[0]: " + s.path("nothere.json").string() + ": no such file");
    EXPECT_TRUE(load_site(f).ok());  // the touch daemon shows no scene
  }
  {
    SiteDir s;
    s.scene("scene.json", R"({"models": [{"path": "gone.ply"}]})");
    refused(s.write(), "scene.json: models[0].path: " + s.path("gone.ply").string() + ": no such file");
  }
  {
    SiteDir s;
    EXPECT_TRUE(load_site_with_scenes(s.write()).ok());
  }
}

TEST(Check, VersionErrorsSayWhichVersionsAreKnown) {
  SiteDir s;
  s.inst["version"] = 2;
  s.scene("other.json", R"({"version": 3, "models": [{"path": "cube.ply"}]})");
  s.inst["scenes"] = Json::array({"other.json"});
  const auto r = check_site(s.write(), offline());
  EXPECT_NE(find(r, "version", "2 is not a version this build knows (it reads 1)"), nullptr) << all(r);
  const Problem* scene = find(r, "version", "3 is not a version this build knows (it reads 1)");
  ASSERT_NE(scene, nullptr) << all(r);
  EXPECT_EQ(scene->file, s.path("other.json").string());
}

TEST(Check, AMissingSceneFileIsReportedAtItsField) {
  SiteDir s;
  s.inst["scene"] = "gone.json";
  s.inst["scenes"] = Json::array({"scene.json", "also_gone.json"});
  const fs::path file = s.write();
  const auto r = check_site(file, offline());
  const Problem* first = find(r, "scene", "gone.json: no such file");
  ASSERT_NE(first, nullptr) << all(r);
  EXPECT_EQ(first->file, file.string());
  EXPECT_NE(find(r, "scenes[1]", "also_gone.json: no such file"), nullptr) << all(r);
  EXPECT_EQ(r.errors(), 2u) << all(r);
  EXPECT_EQ(r.scenes_checked, 1u);
}

TEST(Check, ABrokenSceneFileNamesItsField) {
  SiteDir s;
  s.scene("scene.json", R"({"modles": [{"path": "cube.ply"}]})");
  const auto r = check_site(s.write(), offline());
  const Problem* p = find(r, "modles", "did you mean \"models\"");
  ASSERT_NE(p, nullptr) << all(r);
  EXPECT_EQ(p->file, s.path("scene.json").string());
}

TEST(Check, AMissingModelFileIsReportedInItsScene) {
  SiteDir s;
  s.scene("scene.json", R"({"models": [{"path": "cube.ply"}, {"path": "gone.obj"}]})");
  const auto r = check_site(s.write(), offline());
  const Problem* p = find(r, "models[1].path", "gone.obj: no such file");
  ASSERT_NE(p, nullptr) << all(r);
  EXPECT_EQ(p->file, s.path("scene.json").string());
  EXPECT_EQ(r.models_checked, 1u);
}

TEST(Check, ACorruptModelIsAnErrorNamingTheModel) {
  SiteDir s;
  s.file("broken.ply",
         "ply\nformat ascii 1.0\nelement vertex 10\nproperty float x\nproperty float y\nproperty float z\n"
         "end_header\n0 0 0\n");
  s.scene("scene.json", R"({"models": [{"path": "broken.ply"}]})");
  const auto r = check_site(s.write(), offline());
  ASSERT_EQ(r.errors(), 1u) << all(r);
  EXPECT_EQ(r.problems[0].file, s.path("broken.ply").string()) << all(r);
}

TEST(Check, AMissingMtllibIsAWarningAndWarningsFailOnlyStrict) {
  SiteDir s;
  s.file("mesh.obj", "mtllib nothere.mtl\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  s.scene("scene.json", R"({"models": [{"path": "mesh.obj"}]})");
  const auto r = check_site(s.write(), offline());
  ASSERT_FALSE(r.problems.empty());
  EXPECT_EQ(r.errors(), 0u) << all(r);
  EXPECT_EQ(r.problems[0].severity, Severity::kWarning);
  EXPECT_EQ(r.problems[0].file, s.path("mesh.obj").string());
  EXPECT_NE(r.problems[0].message.find("nothere.mtl"), std::string::npos) << all(r);
  EXPECT_TRUE(r.clean());
  EXPECT_FALSE(r.clean(/*strict=*/true));
}

TEST(Check, MissingAndCorruptTexturesAreWarnings) {
  SiteDir s;
  s.file("m.mtl", "newmtl a\nKd 1 1 1\nmap_Kd nothere.png\nnewmtl b\nKd 1 1 1\nmap_Kd corrupt.png\n");
  s.file("corrupt.png", "\x89PNG\r\n\x1a\n this is not an image");
  s.file("mesh.obj",
         "mtllib m.mtl\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3\n"
         "usemtl b\nf 1/1 3/3 2/2\n");
  s.scene("scene.json", R"({"models": [{"path": "mesh.obj"}]})");
  const auto r = check_site(s.write(), offline());
  EXPECT_EQ(r.errors(), 0u) << all(r);
  EXPECT_NE(find(r, "", "nothere.png", Severity::kWarning), nullptr) << all(r);
  EXPECT_NE(find(r, "", "corrupt.png", Severity::kWarning), nullptr) << all(r);
}

TEST(Check, AMissingDataSetIsAnError) {
  SiteDir s;
  s.scene("scene.json", R"({"models": [{"dataset": "acquisition"}]})");
  const auto r = check_site(s.write(), offline());
  EXPECT_NE(find(r, "models[0].dataset", "no such folder"), nullptr) << all(r);
}

TEST(Check, ACalibrationMadeForAnotherScannerIsAWarning) {
  SiteDir s;
  touch::TouchCalibration cal;
  cal.scanner = "/dev/ttyOTHER";
  cal.film_size_m = {2.0, 1.5};
  ASSERT_TRUE(touch::save_touch_calibration(cal, s.path("touch.cal.json")).ok());
  s.inst["touch"] = touch_section();
  s.inst["touch"]["calibration_file"] = "touch.cal.json";
  const auto r = check_site(s.write(), offline());
  const Problem* p = find(r, "", "made for scanner '/dev/ttyOTHER'", Severity::kWarning);
  ASSERT_NE(p, nullptr) << all(r);
  EXPECT_EQ(p->file, s.path("touch.cal.json").string());
  EXPECT_EQ(r.errors(), 0u) << all(r);
}

TEST(Check, AnUnreadableCalibrationFileIsAnErrorOnce) {
  SiteDir s;
  s.file("touch.cal.json", R"({"version": 9})");
  s.inst["touch"] = touch_section();
  s.inst["touch"]["calibration_file"] = "touch.cal.json";
  const auto r = check_site(s.write(), offline());
  EXPECT_NE(find(r, "version", "9 is not a version this build knows"), nullptr) << all(r);
  EXPECT_EQ(r.warnings(), 0u) << all(r);  // the calibration check's warning on the same file is not repeated
}

TEST(Check, AMissingScannerPortIsAnError) {
  SiteDir s;
  s.inst["touch"] = touch_section("/dev/ttyUSB-not-here");
  auto r = check_site(s.write());
  EXPECT_NE(find(r, "touch.scanner.port", "No such file"), nullptr) << all(r);

  s.file("plain", "");
  s.inst["touch"] = touch_section(s.path("plain").string());
  r = check_site(s.write());
  EXPECT_NE(find(r, "touch.scanner.port", "not a serial device"), nullptr) << all(r);

  s.inst["touch"] = touch_section("usb:f00d:beef");  // no adapter has these ids
  r = check_site(s.write());
  const Problem* usb = find(r, "touch.scanner.port", "fogscreen scan --list-usb");
  ASSERT_NE(usb, nullptr) << all(r);
}

TEST(Check, AnUnwritableUinputDeviceIsAnError) {
  SiteDir s;
  s.inst["touch"] = touch_section();
  s.inst["touch"]["uinput"] = {{"enabled", true}, {"device_path", s.path("no-uinput").string()}};
  const auto r = check_site(s.write());
  EXPECT_NE(find(r, "touch.uinput", "no-uinput"), nullptr) << all(r);
}

TEST(Check, TuioHostsThatDoNotResolveAndPortsInUseAreErrors) {
  SiteDir s;
  s.inst["touch"] = touch_section();
  s.inst["touch"]["tuio"] = {{"enabled", true}, {"host", "no-such-host.invalid"}, {"port", 3333}};
  auto r = check_site(s.write());
  EXPECT_NE(find(r, "touch.tuio.host", "no-such-host.invalid: cannot resolve"), nullptr) << all(r);

  // A TCP listener already on the port: `touch --tcp` could not listen there.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(listen(fd, 1), 0);
  socklen_t len = sizeof addr;
  ASSERT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len), 0);
  const int port = ntohs(addr.sin_port);
  s.inst["touch"]["tuio"] = {{"enabled", true}, {"host", "127.0.0.1"}, {"port", port}, {"tcp", true}};
  r = check_site(s.write());
  close(fd);
  EXPECT_NE(find(r, "touch.tuio.port", "cannot listen there"), nullptr) << all(r);
}

TEST(Check, ATrackerHostThatDoesNotResolveIsAnError) {
  SiteDir s;
  s.inst["tracking"] = {{"source", "vrpn"}, {"vrpn", {{"host", "no-such-tracker.invalid"}}}};
  const auto r = check_site(s.write());
  EXPECT_NE(find(r, "tracking.vrpn.host", "cannot resolve"), nullptr) << all(r);
}

TEST(Check, MonitorsOutputsNameMustExistWhenADisplayIsThere) {
  SiteDir s;
  s.inst["outputs"] = Json::parse(R"([{"name": "a", "view": "front", "size_px": [64, 48], "monitor": "HDMI-2"},
                                      {"name": "b", "view": "back", "size_px": [64, 48], "monitor": 0}])");
  CheckOptions o = offline();
  o.display = true;
  o.list_monitors = [] { return Result<std::vector<std::string>>(std::vector<std::string>{"DP-1"}); };
  auto r = check_site(s.write(), o);
  EXPECT_NE(find(r, "outputs[0].monitor", "no monitor \"HDMI-2\" (the display has 0 \"DP-1\")"), nullptr) << all(r);
  EXPECT_EQ(r.errors(), 1u) << all(r);
  // No display: nothing to say (the exhibit's machine is checked there).
  o.list_monitors = [] { return Result<std::vector<std::string>>(Error("no display")); };
  r = check_site(s.write(), o);
  EXPECT_TRUE(r.problems.empty()) << all(r);
}

TEST(Check, LibraryErrorsSplitIntoFileFieldAndMessage) {
  auto p = problems_from_error(
      "a.json: outputs[1].size_px: expected 2\na.json:12:5: invalid JSON (x)\n"
      "/m/b.ply: line 4: bad vertex\nsomething without a file",
      "a.json");
  ASSERT_EQ(p.size(), 4u);
  EXPECT_EQ(p[0].field, "outputs[1].size_px");
  EXPECT_EQ(p[0].message, "expected 2");
  EXPECT_EQ(p[1].field, "12:5");
  EXPECT_EQ(p[1].message, "invalid JSON (x)");
  EXPECT_EQ(p[2].file, "/m/b.ply");
  EXPECT_EQ(p[2].field, "line 4");
  EXPECT_EQ(p[3].file, "a.json");
  EXPECT_EQ(p[3].message, "something without a file");
}

// --- operator logs ---------------------------------------------------------------------------

// Captures the process logger's lines for one test.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(4096)) {
    log().sinks().push_back(sink_);
    old_level_ = log().level();
    log().set_level(spdlog::level::info);
  }
  ~LogCapture() {
    auto& sinks = log().sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), sink_), sinks.end());
    log().set_level(old_level_);
  }
  size_t count(const std::string& text) const {
    size_t n = 0;
    for (const auto& line : sink_->last_formatted()) n += line.find(text) != std::string::npos;
    return n;
  }
  std::string text() const {
    std::string s;
    for (const auto& line : sink_->last_formatted()) s += line;
    return s;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  spdlog::level::level_enum old_level_;
};

// A scanner that never connects; `connected` switches it.
class DownScanner final : public touch::ScanSource {
 public:
  explicit DownScanner(std::shared_ptr<std::atomic<bool>> connected) : connected_(std::move(connected)) {}
  Status start(Callback) override { return {}; }
  void stop() override {}
  touch::ScanStats stats() const override {
    touch::ScanStats s;
    s.connected = *connected_;
    s.state = *connected_ ? "streaming" : "reconnecting (/dev/ttyUSB0: No such file or directory)";
    return s;
  }
  std::string describe() const override { return "down scanner"; }

 private:
  std::shared_ptr<std::atomic<bool>> connected_;
};

TEST(OperatorLogs, ADeviceThatStaysDownIsLoggedOnceThenRemindedEveryFiveMinutes) {
  SiteDir s;
  s.inst["touch"] = touch_section();
  auto site = load_site(s.write());
  ASSERT_TRUE(site.ok()) << site.error().message;
  auto connected = std::make_shared<std::atomic<bool>>(true);
  DeviceSetup setup;
  setup.touch = site->touch;
  setup.scan_source = std::make_unique<DownScanner>(connected);
  auto devices = Devices::create(std::move(setup));
  ASSERT_TRUE(devices.ok());
  LogCapture logs;
  const Time t0 = Time(from_seconds(1000.0));
  (*devices)->status(t0, false);
  *connected = false;
  std::vector<viewer::HudDevice> hud;
  // A frame every 20 ms of simulated time for ten minutes and a bit.
  for (int frame = 1; frame <= 610 * 50; ++frame) hud = (*devices)->status(t0 + from_seconds(frame * 0.02), false);
  EXPECT_EQ(logs.count("touch: down:"), 1u) << logs.text();
  EXPECT_EQ(logs.count("touch: still down:"), 2u) << logs.text();  // at 300 s and 600 s
  ASSERT_EQ(hud.size(), 2u);
  EXPECT_FALSE(hud[1].ok);
  EXPECT_NE(hud[1].status.find("No such file"), std::string::npos) << hud[1].status;  // the reason on the HUD
  *connected = true;
  (*devices)->status(t0 + from_seconds(611), false);
  EXPECT_EQ(logs.count("touch: back:"), 1u) << logs.text();
}

TEST(OperatorLogs, TheDriverLogsAMissingPortOnceNotEveryRetry) {
  LogCapture logs;
  touch::Lms200Options o;
  o.port = "/dev/ttyUSB-not-here";
  o.backoff_initial_s = 0.01;
  o.backoff_max_s = 0.01;
  auto source = touch::make_lms200_source(o);
  ASSERT_TRUE(source->start([](const touch::Scan&) {}).ok());
  // Bounded wait for a few retries (no wall-clock threshold on the result); the state between two
  // tries carries the reason the HUD shows.
  std::string reason_state;
  for (int i = 0; i < 2000 && (source->stats().reconnects < 5 || reason_state.empty()); ++i) {
    const auto st = source->stats();
    if (st.state.find("reconnecting (") == 0) reason_state = st.state;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const auto stats = source->stats();
  source->stop();
  ASSERT_GE(stats.reconnects, 5u);
  EXPECT_EQ(logs.count("LMS200:"), 1u) << logs.text();
  EXPECT_NE(reason_state.find("/dev/ttyUSB-not-here"), std::string::npos) << reason_state;
}

TEST(OperatorLogs, TheTouchStartLineNamesEveryOutput) {
  SiteDir s;
  s.inst["touch"] = touch_section();
  s.inst["touch"]["tuio"] = {{"enabled", true}, {"host", "127.0.0.1"}, {"port", 3334}};
  s.inst["touch"]["uinput"] = {{"enabled", true}, {"device_path", s.path("no-uinput").string()}};
  auto site = load_site(s.write());
  ASSERT_TRUE(site.ok()) << site.error().message;
  auto connected = std::make_shared<std::atomic<bool>>(false);
  auto rt = touch::TouchRuntime::create(*site->touch, std::make_unique<DownScanner>(connected), {});
  ASSERT_TRUE(rt.ok()) << rt.error().message;
  const std::string line = touch::describe_outputs(*site->touch, **rt);
  EXPECT_NE(line.find("TUIO udp 127.0.0.1:3334"), std::string::npos) << line;
  EXPECT_NE(line.find("uinput multitouch not open"), std::string::npos) << line;
}

// --- the command --------------------------------------------------------------------------------

struct Run {
  int rc = -1;
  std::string out;
};

Run run_check(const std::vector<std::string>& args) {
  fog::test::TempDir tmp;
  const fs::path log = tmp / "out.txt";
  std::string cmd = std::string("'") + FOG_APP + "' check";
  for (const auto& a : args) cmd += " '" + a + "'";
  cmd += " > '" + log.string() + "' 2>&1";
  Run r;
  const int status = std::system(cmd.c_str());
  r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.out = ss.str();
  return r;
}

TEST(CheckCommand, PrintsOneLinePerProblemAndExitsZeroOnlyWhenClean) {
  SiteDir s;
  const fs::path clean = s.write();
  auto r = run_check({clean.string()});
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("0 errors, 0 warnings (1 scene, 1 model checked): the site would start cleanly"),
            std::string::npos)
      << r.out;

  s.inst["touch"] = Json::parse(R"({"scanner": {"port": "/dev/null", "fov_deg": 190},
    "placment": {"position_m": [0.0, -0.85], "rotation_deg": 90}})");
  s.inst["scenes"] = Json::array({"nothere.json"});
  const fs::path bad = s.write();
  r = run_check({bad.string(), "--no-devices"});
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_NE(r.out.find(bad.string() + ": touch.scanner.fov_deg: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(bad.string() + ": touch.placment: unknown field"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find(bad.string() + ": scenes[0]: "), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("the site would not start cleanly"), std::string::npos) << r.out;

  r = run_check({bad.string(), "--no-devices", "--json"});
  EXPECT_EQ(r.rc, 1) << r.out;
  auto j = Json::parse(r.out, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.out;
  EXPECT_FALSE(j["ok"].get<bool>());
  EXPECT_GE(j["errors"].get<int>(), 3);
  EXPECT_EQ(j["problems"][0]["severity"], "error");

  // Warnings alone pass, and fail with --strict.
  SiteDir w;
  w.file("mesh.obj", "mtllib nothere.mtl\nv 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n");
  w.scene("scene.json", R"({"models": [{"path": "mesh.obj"}]})");
  const fs::path warn = w.write();
  r = run_check({warn.string()});
  EXPECT_EQ(r.rc, 0) << r.out;
  EXPECT_NE(r.out.find("mesh.obj: warning: "), std::string::npos) << r.out;
  r = run_check({warn.string(), "--strict"});
  EXPECT_EQ(r.rc, 1) << r.out;
}

}  // namespace
}  // namespace fog::runtime
