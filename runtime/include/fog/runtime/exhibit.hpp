// The exhibit API: what a program built on fog::runtime sees and may do. An Exhibit is a set of
// callbacks the runtime calls on its frame loop's thread — once at start, after every scene is
// shown, once per frame, for every touch (with its side, the model under the finger and the hit
// point) and every key. Through the ExhibitContext it moves, hides, adds or replaces models, shows
// text and images on one side's view or at a point of the scene, switches scenes and keeps its own
// state in its own members. `fogscreen run`'s rotate/pinch/scale is one such exhibit
// (DirectManipulation). Walk-through: docs/exhibit-api.md.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/side.hpp"
#include "fog/core/time.hpp"
#include "fog/scenes/model.hpp"
#include "fog/viewer/image.hpp"
#include "fog/viewer/interaction.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fog::runtime {

// One touch on the film, as an exhibit sees it.
struct ExhibitTouch {
  // Stable from down to up and unique over every film's scanner: scanner id s of film f is
  // (s - 1) * film count + f + 1 (exhibit_touch_id); one film: the scanner's id.
  uint32_t id = 0;
  viewer::TouchPhase phase = viewer::TouchPhase::kDown;
  Vec2 position_m = Vec2::Zero();  // on the film, in its S (several films: S_i of `film`)
  size_t film = 0;                 // which film's scanner saw it (Installation::films); one film: 0
  // The face it came from, kept from down to up: with a visitor on each side, the side whose
  // owner's head is nearest the touch point; with one tracked visitor, theirs; else the scanner's.
  Side side = Side::kFront;
  int viewer = -1;            // the tracked viewer it is attributed to (that side's owner); -1: nobody
  Vec3 eye_m = Vec3::Zero();  // that side's eye this frame (the ray's origin), in the film's S
  Time stamp{};
  std::optional<size_t> model;    // the visible model the ray from eye_m through the finger enters first
  Vec3 hit_m = Vec3::Zero();      // where it enters that model's bounds, in S (several films: R)
  Vec3 hit_model = Vec3::Zero();  // the same point in the model's own (file) frame
};

// One frame, as an exhibit sees it.
struct ExhibitFrame {
  Time t{};                                // the frame's time (steady clock, or the simulated/fixed-step clock)
  double exhibit_s = 0;                    // seconds since the runtime's first frame
  uint64_t index = 0;                      // frames since start
  const viewer::ViewPlan* plan = nullptr;  // the (first) film's plan
  const std::vector<viewer::ViewPlan>* plans = nullptr;  // every film's, each in its S_i
  std::optional<Side> tracked_side;                      // the side someone is tracked on (viewer.tracking_timeout_s)
  const Vec3& eye(Side side) const { return plan->view(side).eye_m; }
  bool tracked() const { return tracked_side.has_value(); }
};

// Where an overlay goes on one side's view: the top-left corner as fractions 0..1 of the view image.
using ViewPosition = std::array<double, 2>;

// What an exhibit may do. Main thread, inside the callbacks only. Model indices are those of the
// scene on show (its file's order, then added models); they are valid until the next on_scene.
class ExhibitContext {
 public:
  virtual ~ExhibitContext() = default;

  virtual size_t model_count() const = 0;
  virtual const std::string& model_name(size_t model) const = 0;
  virtual std::optional<size_t> find_model(std::string_view name) const = 0;
  virtual scenes::Bounds model_bounds(size_t model) const = 0;       // in the model's own frame
  virtual Eigen::Affine3d model_pose(size_t model) const = 0;        // model -> S, now
  virtual Eigen::Affine3d model_scene_pose(size_t model) const = 0;  // as the scene file placed it
  virtual void set_model_pose(size_t model, const Eigen::Affine3d& model_to_screen) = 0;
  // The installation's films and film `film`'s frame S_i in the room frame R, where models are
  // posed (T_R_from_S; identity out of range, and for the one film of a single-film site, S = R).
  // A touch's position_m and eye_m are in its film's S_i: this carries them to the models.
  virtual size_t film_count() const = 0;
  virtual Isometry3 film_to_room(size_t film) const = 0;
  virtual bool model_visible(size_t model) const = 0;
  virtual void set_model_visible(size_t model, bool visible) = 0;
  // Adds a model to the scene on show (gone at the next scene switch) and returns its index, or
  // replaces one's data; both re-upload the scene, so they cost what a scene load's upload costs.
  virtual Result<size_t> add_model(std::string name, std::shared_ptr<const scenes::Model> model,
                                   const Eigen::Affine3d& model_to_screen) = 0;
  virtual Status replace_model(size_t model, std::shared_ptr<const scenes::Model> data) = 0;

  virtual size_t scene_count() const = 0;
  virtual size_t scene_index() const = 0;
  virtual const std::string& scene_name() const = 0;
  // Loads scene `index` (modulo the count) in the background; on_scene follows once it is shown.
  virtual void switch_scene(size_t index, std::string why) = 0;

  // Text (the HUD's font, light on a dark box) or an image on one side's view, for `seconds`
  // (0 = until cleared); `tag` names it for clear_overlays. show_text_at anchors the text above a
  // point of the scene (S), on one side's view or both (nullopt).
  virtual void show_text(Side side, std::string text, ViewPosition position, double seconds = 0,
                         std::string tag = {}) = 0;
  virtual void show_text_at(const Vec3& point_m, std::string text, std::optional<Side> side, double seconds = 0,
                            std::string tag = {}) = 0;
  virtual void show_image(Side side, viewer::Image image, ViewPosition position, double seconds = 0,
                          std::string tag = {}) = 0;
  virtual void clear_overlays(std::string_view tag = {}) = 0;  // "" = all

  virtual bool hud_visible() const = 0;
  virtual void set_hud_visible(bool visible) = 0;
  virtual void note(std::string message) = 0;  // a line in the HUD for a while, and in the log
  virtual void request_quit() = 0;
  virtual Time now() const = 0;  // the current frame's time
};

class Exhibit {
 public:
  virtual ~Exhibit() = default;
  virtual void on_start(ExhibitContext& /*context*/) {}
  // A scene was shown (the first one too): poses are the scene file's, overlays cleared.
  virtual void on_scene(ExhibitContext& /*context*/) {}
  // Once per frame, before it is drawn.
  virtual void on_frame(ExhibitContext& /*context*/, const ExhibitFrame& /*frame*/) {}
  // Every touch event. Return true to consume it: exhibits added later do not see it.
  virtual bool on_touch(ExhibitContext& /*context*/, const ExhibitTouch& /*touch*/) { return false; }
  // Keys the runtime does not keep for itself (it keeps H, Tab and Esc). `side`: the tracked side.
  virtual bool on_key(ExhibitContext& /*context*/, viewer::KeyAction /*key*/, Side /*side*/) { return false; }
  // Extra words for the run's summary line ("1 taps on fog, 0 idle resets"); empty = none.
  virtual std::string summary() const { return {}; }
};

// The interaction `fogscreen run` has always had, as an exhibit: a finger on a model turns it, two
// fingers scale and move it, a tap on empty fog asks for the next scene, the arrows and +/- turn
// and scale the last touched model, R resets, and after an idle time every model eases back.
class DirectManipulation final : public Exhibit {
 public:
  explicit DirectManipulation(viewer::InteractionOptions options = {});
  void on_scene(ExhibitContext& context) override;
  void on_frame(ExhibitContext& context, const ExhibitFrame& frame) override;
  bool on_touch(ExhibitContext& context, const ExhibitTouch& touch) override;
  bool on_key(ExhibitContext& context, viewer::KeyAction key, Side side) override;
  std::string summary() const override;
  const viewer::Interaction& interaction() const { return interaction_; }

 private:
  void sync(ExhibitContext& context);
  viewer::Interaction interaction_;
  size_t models_ = 0;  // models interaction knows (the scene file's); added ones are left alone
  Time last_t_{};
};

}  // namespace fog::runtime
