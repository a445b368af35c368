#include "fog/runtime/exhibit.hpp"

#include <fmt/format.h>

namespace fog::runtime {

DirectManipulation::DirectManipulation(viewer::InteractionOptions options) : interaction_(options) {}

void DirectManipulation::on_scene(ExhibitContext& c) {
  std::vector<viewer::InteractiveModel> models;
  for (size_t i = 0; i < c.model_count(); ++i) {
    viewer::InteractiveModel m;
    m.name = c.model_name(i);
    m.model_to_screen = c.model_scene_pose(i);
    const auto b = c.model_bounds(i);
    m.bounds_min = Vec3(b.min[0], b.min[1], b.min[2]);
    m.bounds_max = Vec3(b.max[0], b.max[1], b.max[2]);
    models.push_back(m);
  }
  models_ = models.size();
  interaction_.set_models(std::move(models), c.scene_count());
}

bool DirectManipulation::on_touch(ExhibitContext& c, const ExhibitTouch& t) {
  // The touch in its film's S_i with that film's pose: the interaction picks along the ray carried
  // into R and turns the model about S_i's axes, as a drag on a single film would.
  interaction_.touch({t.phase, t.id, t.position_m, t.side, t.stamp, t.film, c.film_to_room(t.film)}, t.eye_m);
  return false;
}

bool DirectManipulation::on_key(ExhibitContext& c, viewer::KeyAction key, Side side) {
  interaction_.key(key, side, c.now());
  return false;
}

void DirectManipulation::on_frame(ExhibitContext& c, const ExhibitFrame& f) {
  interaction_.update(f.t);
  if (const int steps = interaction_.take_scene_steps()) {
    c.switch_scene(c.scene_index() + static_cast<size_t>(steps), "next scene");
  }
  sync(c);
  last_t_ = f.t;
}

void DirectManipulation::sync(ExhibitContext& c) {
  for (size_t i = 0; i < models_ && i < c.model_count(); ++i) c.set_model_pose(i, interaction_.model_to_screen(i));
}

std::string DirectManipulation::summary() const {
  const auto& s = interaction_.stats();
  return fmt::format("{} taps on fog, {} idle resets", s.taps_on_fog, s.idle_resets);
}

}  // namespace fog::runtime
