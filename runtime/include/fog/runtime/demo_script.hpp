// The bundled demo's script: a simulated visitor who walks up to the film, moves side to side,
// walks through it and looks back, and a scripted finger that turns and pinches the sculpture,
// taps the fog to walk through the acquired building, taps back and turns the sculpture from
// behind, in a booth the emulated LMS200 measures; with two visitors (the default of `fogscreen
// demo`) a second one arrives behind, both turn the sculpture at the same time from their own
// sides, and the first walks through the film into the side the second owns. The script repeats
// every kDemoCycleS. Used by `fogscreen demo`, the examples and the runtime's tests.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "fog/core/result.hpp"
#include "fog/runtime/exhibit.hpp"
#include "fog/scenes/model.hpp"

#include "fog/core/eye_path.hpp"
#include "fog/touch/lms200_emulator.hpp"
#include "fog/touch/placement.hpp"

namespace fog::runtime {

inline constexpr double kDemoCycleS = 20.0;

// The visitor's eye path in S (loops every kDemoCycleS).
EyePath demo_visitor_path();

// A stroke of one finger on the film: (t in seconds of a cycle, x, y in S).
struct StrokeKey {
  double t_s;
  double x_m, y_m;
};
using Stroke = std::vector<StrokeKey>;
// The demo's strokes: a drag that turns the room's sculpture, a two-finger pinch, a tap on empty
// fog (the acquired building, walked through), a tap from the back (the room again) and a drag
// that turns the sculpture from the back.
std::vector<Stroke> demo_strokes();
// The demo with `visitors` simulated visitors (1 or 2; more are clamped to 2): their eye paths
// (path i is viewer i: one VRPN sensor or marker each), the strokes, and whose finger each
// stroke is. One visitor: demo_visitor_path() and demo_strokes().
struct DemoScript {
  std::vector<EyePath> visitors;
  std::vector<Stroke> strokes;
  std::vector<int> stroke_visitor;  // per stroke: the index of the visitor whose finger it is
};
DemoScript demo_script(int visitors);
struct DeviceSetup;
// The script's visitors as the head source of `setup` (an eye path each at 60 Hz, looping) and,
// with several, setup.viewers so that path i is viewer i (as two VRPN sensors would be).
void set_demo_visitors(const DemoScript& script, DeviceSetup& setup);

// Counts touches the runtime attributes to another side than the scripted visitor's (the
// attribution errors of a scripted run): each down is matched to the stroke whose finger is
// nearest at that time of the cycle, and its expected side is the side that stroke's visitor is
// on. summary(): "touch attribution: E errors in N downs".
class DemoAttributionCheck final : public Exhibit {
 public:
  explicit DemoAttributionCheck(DemoScript script) : script_(std::move(script)) {}
  void on_frame(ExhibitContext& context, const ExhibitFrame& frame) override;
  bool on_touch(ExhibitContext& context, const ExhibitTouch& touch) override;
  std::string summary() const override;
  uint64_t downs() const { return downs_; }
  uint64_t errors() const { return errors_; }
  uint64_t unmatched() const { return unmatched_; }

 private:
  DemoScript script_;
  double exhibit_s_ = 0;
  uint64_t downs_ = 0, errors_ = 0, unmatched_ = 0;
};

// Strokes as emulator fingers in the scanner's frame, shifted to script cycle `cycle`.
std::vector<touch::Finger> fingers_for(const std::vector<Stroke>& strokes, const touch::ScanToScreen& map,
                                       int cycle = 0, double radius_m = 0.012);
// The booth around the film as the scan plane cuts it (the fog unit's pillars and top), with the
// strokes' fingers of cycle 0.
touch::EmulatorWorld demo_world(const touch::ScanToScreen& map, const std::vector<Stroke>& strokes);

// A synthetic load for the frame deadline (`demo --load-points N`): `points` coloured points, a
// third in a blob around the film's centre and the rest on the walls of a 6 x 3 x 8 m room around
// it (fixed seed: the same cloud every run), in S.
std::shared_ptr<const scenes::Model> demo_load_cloud(size_t points);
// Adds `model` to every scene shown (as "load"), so a scene switch keeps the load.
class AddModelToEveryScene final : public Exhibit {
 public:
  explicit AddModelToEveryScene(std::shared_ptr<const scenes::Model> model) : model_(std::move(model)) {}
  void on_scene(ExhibitContext& context) override;
  std::string summary() const override { return error_.empty() ? std::string() : "load model: " + error_; }

 private:
  std::shared_ptr<const scenes::Model> model_;
  std::string error_;
};

// Switches to the next scene every `every_s` seconds of exhibit time (the demo's --switch-every:
// scene switches for soak and cluster runs).
class SceneCycle final : public Exhibit {
 public:
  explicit SceneCycle(double every_s) : every_s_(every_s) {}
  void on_frame(ExhibitContext& context, const ExhibitFrame& frame) override;
  std::string summary() const override { return std::to_string(asked_) + " scene switches asked for"; }

 private:
  double every_s_;
  double next_s_ = -1;
  uint64_t asked_ = 0;
};

// A private folder (mkdtemp under $TMPDIR) removed with everything in it on destruction: where the
// emulated scanner's stable link lives (what /dev/serial/by-id is on site; pty numbers are shared
// by every process, so a driver must never be handed /dev/pts/N).
class PrivateDir {
 public:
  explicit PrivateDir(const std::string& prefix = "fogscreen-demo");
  ~PrivateDir();
  PrivateDir(const PrivateDir&) = delete;
  PrivateDir& operator=(const PrivateDir&) = delete;
  const std::filesystem::path& path() const { return path_; }  // empty when it could not be made
  const std::string& error() const { return error_; }          // why not

 private:
  std::filesystem::path path_;
  std::string error_;
};

struct Site;

// An LMS200 emulator on a pseudo-terminal behind a stable link in a private folder, measuring the
// demo booth with scripted fingers; create() points the site's touch section at it (and turns
// uinput off). The strokes repeat every kDemoCycleS when tick() is called once per frame.
class EmulatedScanner {
 public:
  // Needs the site's touch.placement (the fingers are placed through it).
  static Result<std::unique_ptr<EmulatedScanner>> create(Site& site, std::vector<Stroke> strokes);
  ~EmulatedScanner();
  Status start();
  void stop();
  // Schedules the next cycle's fingers once this cycle's are done (call every frame).
  void tick();
  touch::Lms200Emulator& emulator() { return *emulator_; }
  const std::filesystem::path& link() const { return link_; }

 private:
  EmulatedScanner() = default;
  std::unique_ptr<PrivateDir> dir_;
  std::filesystem::path link_;
  std::unique_ptr<touch::Lms200Emulator> emulator_;
  std::vector<Stroke> strokes_;
  std::unique_ptr<touch::ScanToScreen> map_;
  int scheduled_cycle_ = 0;
};

}  // namespace fog::runtime
