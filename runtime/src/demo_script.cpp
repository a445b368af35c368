#include "fog/runtime/demo_script.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <random>

#include "fog/runtime/site.hpp"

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
