#include "fog/runtime/demo_script.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>

#include "fog/runtime/devices.hpp"
#include "fog/runtime/site.hpp"
#include "fog/tracking/simulated.hpp"

namespace fs = std::filesystem;

namespace fog::runtime {

EyePath demo_visitor_path() {
  std::vector<EyeKey> keys{
      {0.0, {0.35, 0.10, 3.2}},  {3.0, {0.10, 0.10, 1.4}},    {5.0, {0.0, 0.12, 1.1}},
      {8.0, {-0.60, 0.10, 1.0}}, {10.5, {0.60, 0.10, 1.0}},   {12.0, {0.10, 0.10, 0.6}},
      {13.5, {0.0, 0.10, -0.5}}, {15.0, {-0.10, 0.10, -1.3}}, {kDemoCycleS, {0.30, 0.10, -1.6}},
  };
  return EyePath(std::move(keys), EyePath::Interpolation::kSpline, true);
}

std::vector<Stroke> demo_strokes() {
  return {
      // The room's sculpture: turned, then pinched with two fingers.
      {{5.0, -0.12, 0.05}, {5.3, -0.12, 0.05}, {7.0, 0.22, 0.10}, {7.3, 0.22, 0.10}},
      {{8.0, -0.12, 0.0}, {10.0, -0.12, 0.0}},
      {{8.1, 0.12, 0.0}, {8.4, 0.12, 0.0}, {9.6, 0.26, 0.0}, {10.0, 0.26, 0.0}},
      // A tap on empty fog: the acquired building, whose corridor the visitor walks through the
      // film into (a model around the viewer is never picked, so the next tap is on fog too). In the
      // corner, clear of the pinched sculpture.
      {{10.8, -0.92, -0.66}, {11.0, -0.92, -0.66}},
      // From the back: a tap back to the room, then the sculpture turned from behind.
      {{14.8, 0.60, 0.50}, {15.0, 0.60, 0.50}},
      {{16.2, 0.15, 0.05}, {16.5, 0.15, 0.05}, {17.8, -0.20, 0.05}, {18.1, -0.20, 0.05}},
  };
}

namespace {

// The two-visitor script. Visitor 0 walks up in front and comes close (a visitor who touches stands
// within an arm's reach); visitor 1 arrives behind and comes close too; from 5 to 7.3 s both turn
// the sculpture at the same time, each on their own side of its centre; visitor 1 steps back while
// visitor 0 pinches the sculpture and taps the corner fog into the acquired building; visitor 0
// walks through the film at 12-13.5 s into the back, which stays visitor 1's (the front falls back
// to its spectator eye); visitor 1 comes up again, taps back to the room and turns the sculpture
// from behind, then walks off.
DemoScript two_visitors() {
  DemoScript d;
  d.visitors.emplace_back(
      std::vector<EyeKey>{
          {0.0, {0.35, 0.10, 3.2}},
          {3.0, {0.15, 0.10, 1.2}},
          {4.0, {0.18, 0.11, 0.85}},
          {4.8, {0.20, 0.12, 0.68}},
          {7.4, {0.20, 0.12, 0.68}},
          {9.0, {0.0, 0.10, 0.75}},
          {10.4, {-0.50, 0.10, 0.70}},
          {12.0, {0.10, 0.10, 0.6}},
          {13.5, {0.0, 0.10, -0.5}},
          {15.0, {-0.20, 0.10, -1.4}},
          {kDemoCycleS, {0.30, 0.10, -1.8}},
      },
      EyePath::Interpolation::kSpline, true);
  d.visitors.emplace_back(
      std::vector<EyeKey>{
          {0.0, {-0.50, 0.05, -3.5}},
          {2.0, {-0.50, 0.05, -3.2}},
          {3.6, {-0.38, 0.05, -1.3}},
          {4.8, {-0.30, 0.05, -0.75}},
          {7.4, {-0.30, 0.05, -0.75}},
          {9.0, {-0.25, 0.05, -1.8}},
          {11.5, {-0.20, 0.05, -2.6}},
          {14.2, {0.50, 0.05, -0.80}},
          {15.4, {0.40, 0.05, -0.80}},
          {16.0, {0.12, 0.05, -0.75}},
          {18.3, {0.10, 0.05, -0.75}},
          {kDemoCycleS, {-0.50, 0.05, -3.5}},
      },
      EyePath::Interpolation::kSpline, true);
  d.strokes = {
      // At the same time from both sides: visitor 0 turns the sculpture from the front, visitor 1
      // from behind.
      {{5.0, 0.12, 0.05}, {5.3, 0.12, 0.05}, {7.0, 0.24, 0.10}, {7.3, 0.24, 0.10}},
      {{5.0, -0.15, -0.10}, {5.3, -0.15, -0.10}, {7.0, -0.28, -0.12}, {7.3, -0.28, -0.12}},
      // Visitor 0 pinches it with two fingers.
      {{8.0, -0.12, 0.0}, {10.0, -0.12, 0.0}},
      {{8.1, 0.12, 0.0}, {8.4, 0.12, 0.0}, {9.6, 0.26, 0.0}, {10.0, 0.26, 0.0}},
      // Visitor 0 taps the corner fog: the acquired building.
      {{10.8, -0.92, -0.66}, {11.0, -0.92, -0.66}},
      // Visitor 1, from behind: a tap back to the room, then the sculpture turned.
      {{14.8, 0.60, 0.50}, {15.0, 0.60, 0.50}},
      {{16.2, 0.15, 0.05}, {16.5, 0.15, 0.05}, {17.8, -0.20, 0.05}, {18.1, -0.20, 0.05}},
  };
  d.stroke_visitor = {0, 1, 0, 0, 0, 1, 1};
  return d;
}

}  // namespace

DemoScript demo_script(int visitors) {
  if (visitors >= 2) return two_visitors();
  DemoScript d;
  d.visitors.push_back(demo_visitor_path());
  d.strokes = demo_strokes();
  d.stroke_visitor.assign(d.strokes.size(), 0);
  return d;
}

void set_demo_visitors(const DemoScript& script, DeviceSetup& setup) {
  tracking::PathSourceOptions options;
  options.rate_hz = 60;
  options.loop = true;
  setup.viewers.reset();
  if (script.visitors.size() == 1) {
    setup.head_source = tracking::make_path_source(script.visitors.front(), options, "eye path");
    return;
  }
  std::vector<std::string> names;
  tracking::MultiHeadOptions viewers;
  viewers.max_viewers = static_cast<int>(script.visitors.size());
  for (size_t i = 0; i < script.visitors.size(); ++i) {
    names.push_back("visitor " + std::to_string(i));
    viewers.fixed_targets.push_back(static_cast<int>(i));
  }
  setup.head_source = tracking::make_paths_source(script.visitors, options, names);
  setup.viewers = std::move(viewers);
}

void SceneCycle::on_frame(ExhibitContext& context, const ExhibitFrame& frame) {
  if (every_s_ <= 0 || context.scene_count() < 2) return;
  if (next_s_ < 0) next_s_ = every_s_;
  if (frame.exhibit_s < next_s_) return;
  next_s_ += every_s_;
  ++asked_;
  context.switch_scene(context.scene_index() + 1, "--switch-every");
}

void DemoAttributionCheck::on_frame(ExhibitContext&, const ExhibitFrame& frame) { exhibit_s_ = frame.exhibit_s; }

bool DemoAttributionCheck::on_touch(ExhibitContext&, const ExhibitTouch& touch) {
  if (touch.phase != viewer::TouchPhase::kDown) return false;
  ++downs_;
  // A down comes a few scans after the finger arrives (debounce) and is handed to the next frame.
  const double t = std::fmod(exhibit_s_, kDemoCycleS);
  std::optional<size_t> best;
  double best_d = 0.1;  // metres: farther from every scripted finger is no scripted touch
  for (size_t i = 0; i < script_.strokes.size(); ++i) {
    const Stroke& s = script_.strokes[i];
    if (s.empty() || t < s.front().t_s - 0.2 || t > s.back().t_s + 0.5) continue;
    // The finger's position at t along the stroke's keys.
    Vec2 p(s.front().x_m, s.front().y_m);
    for (size_t k = 1; k < s.size(); ++k) {
      if (t < s[k - 1].t_s) break;
      const double u =
          s[k].t_s > s[k - 1].t_s ? std::clamp((t - s[k - 1].t_s) / (s[k].t_s - s[k - 1].t_s), 0.0, 1.0) : 1.0;
      p = Vec2(s[k - 1].x_m, s[k - 1].y_m) + (Vec2(s[k].x_m, s[k].y_m) - Vec2(s[k - 1].x_m, s[k - 1].y_m)) * u;
    }
    const double d = (p - touch.position_m).norm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  if (!best) {
    ++unmatched_;
    return false;
  }
  const auto& path = script_.visitors[size_t(script_.stroke_visitor[*best])];
  if (side_of_z(path.at(t).z()) != touch.side) ++errors_;
  return false;
}

std::string DemoAttributionCheck::summary() const {
  std::string s = "touch attribution: " + std::to_string(errors_) + " errors in " + std::to_string(downs_) + " downs";
  if (unmatched_ > 0) s += " (" + std::to_string(unmatched_) + " matched no scripted finger)";
  return s;
}

std::vector<touch::Finger> fingers_for(const std::vector<Stroke>& strokes, const touch::ScanToScreen& map, int cycle,
                                       double radius_m) {
  std::vector<touch::Finger> fingers;
  for (const auto& stroke : strokes) {
    touch::Finger f;
    f.radius_m = radius_m;
    for (const auto& k : stroke) {
      const Vec2 p = map.to_scanner(Vec2(k.x_m, k.y_m));
      f.keys.push_back({k.t_s + cycle * kDemoCycleS, {p.x(), p.y()}});
    }
    fingers.push_back(std::move(f));
  }
  return fingers;
}

touch::EmulatorWorld demo_world(const touch::ScanToScreen& map, const std::vector<Stroke>& strokes) {
  touch::EmulatorWorld world;
  std::vector<std::array<double, 2>> wall;
  for (const Vec2& s : {Vec2(-1.6, -1.0), Vec2(-1.6, 1.4), Vec2(1.6, 1.4), Vec2(1.6, -1.0)}) {
    const Vec2 p = map.to_scanner(s);
    wall.push_back({p.x(), p.y()});
  }
  world.walls.push_back(wall);
  world.fingers = fingers_for(strokes, map, 0);
  world.noise_m = 0.004;
  world.seed = 2006;
  return world;
}

PrivateDir::PrivateDir(const std::string& prefix) {
  std::error_code ec;
  const fs::path base = fs::temp_directory_path(ec);  // $TMPDIR or /tmp
  if (ec) {
    error_ = "temporary folder ($TMPDIR): " + ec.message();
    return;
  }
  std::string tmpl = (base / (prefix + "-XXXXXX")).string();
  if (::mkdtemp(tmpl.data())) {
    path_ = tmpl;
  } else {
    error_ = tmpl + ": " + std::strerror(errno);
  }
}

PrivateDir::~PrivateDir() {
  std::error_code ec;
  if (!path_.empty()) fs::remove_all(path_, ec);
}

Result<std::unique_ptr<EmulatedScanner>> EmulatedScanner::create(Site& site, std::vector<Stroke> strokes) {
  if (!site.touch || !site.touch->placement) {
    return Error(site.installation.file.string() + ": touch.placement: the emulated scanner needs the placement");
  }
  std::unique_ptr<EmulatedScanner> e(new EmulatedScanner());
  e->map_ = std::make_unique<touch::ScanToScreen>(touch::ScanToScreen::from_placement(*site.touch->placement));
  e->strokes_ = std::move(strokes);
  e->dir_ = std::make_unique<PrivateDir>();
  if (e->dir_->path().empty())
    return Error("cannot create a folder for the emulated scanner's link: " + e->dir_->error());
  touch::EmulatorOptions options;
  options.link_path = e->dir_->path() / "lms200";
  auto emulator = touch::Lms200Emulator::create(demo_world(*e->map_, e->strokes_), options);
  if (!emulator) return Error("LMS200 emulator: " + emulator.error().message);
  e->emulator_ = std::move(*emulator);
  e->link_ = e->emulator_->pty_path();
  site.touch->scanner.port = e->link_.string();
  site.touch->uinput.enabled = false;
  return e;
}

EmulatedScanner::~EmulatedScanner() { stop(); }

Status EmulatedScanner::start() {
  if (Status s = emulator_->start(); !s) return Error("LMS200 emulator: " + s.error().message);
  return {};
}

void EmulatedScanner::stop() {
  if (emulator_) emulator_->stop();
}

void EmulatedScanner::tick() {
  if (emulator_->world_time_s() > (scheduled_cycle_ + 1) * kDemoCycleS - 2.5) {
    ++scheduled_cycle_;
    emulator_->set_fingers(fingers_for(strokes_, *map_, scheduled_cycle_));
  }
}

std::shared_ptr<const scenes::Model> demo_load_cloud(size_t points) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::normal_distribution<float> g(0.0f, 0.2f);
  auto m = std::make_shared<scenes::Model>();
  m->positions.resize(points * 3);
  m->colors.resize(points * 4);
  for (size_t i = 0; i < points; ++i) {
    float x = 3 * u(rng), y = 1.5f * u(rng), z = 4 * u(rng);
    switch (i % 6) {
      case 0:
      case 1:
        x = g(rng), y = g(rng), z = g(rng);  // the blob
        break;
      case 2:
        x = i % 12 < 6 ? -3.0f : 3.0f;
        break;
      case 3:
        y = -1.5f;
        break;
      case 4:
        z = -4.0f;
        break;
      default:
        z = 4.0f;
        break;
    }
    m->positions[i * 3] = x, m->positions[i * 3 + 1] = y, m->positions[i * 3 + 2] = z;
    m->colors[i * 4] = static_cast<uint8_t>(128 + 40 * x);
    m->colors[i * 4 + 1] = static_cast<uint8_t>(128 + 80 * y);
    m->colors[i * 4 + 2] = static_cast<uint8_t>(128 + 30 * z);
    m->colors[i * 4 + 3] = 255;
  }
  m->recompute_bounds();
  return m;
}

void AddModelToEveryScene::on_scene(ExhibitContext& context) {
  auto added = context.add_model("load", model_, Eigen::Affine3d::Identity());
  if (!added) error_ = added.error().message;
}

}  // namespace fog::runtime
