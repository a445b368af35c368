// Several films in one room: the geometry that turns a viewer in the room frame R into each
// film's views. Every film i has its own screen frame S_i (DESIGN.md's S) posed in R by
// T_R_from_S; the single-film projection, planner and renderer work unchanged in S_i, and this
// file maps R to them: eyes and viewer samples into S_i, the side of each film an eye is on, model
// transforms R -> S_i, and the ViewSpec of an output of film i. Pure functions on values except
// place_scene_for_film (which calls the renderer, on its GL thread). docs/cluster.md, "Films".
#pragma once

#include <span>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "fog/core/geometry.hpp"
#include "fog/core/result.hpp"
#include "fog/core/side.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/viewer/renderer.hpp"
#include "fog/viewer/view_planner.hpp"

namespace fog::viewer {

struct FilmGeometry {
  std::string name;
  double width_m = 2.0, height_m = 1.5;
  Isometry3 T_R_from_S = Isometry3::Identity();  // S_i -> R
  Isometry3 T_S_from_R() const { return T_R_from_S.inverse(); }
};
// Every film of the installation, in its order (index = OutputConfig::film_index).
std::vector<FilmGeometry> film_geometry(const scenes::Installation& installation);

// An eye in R as film i sees it.
struct FilmEye {
  Vec3 eye_m = Vec3::Zero();  // in S_i
  Side side = Side::kFront;   // the side of film i the eye is on (z >= 0: front), fog::side_of_z
  // Whether the eye's foot on the film's plane lies inside the film rectangle (the viewer stands
  // in front of or behind the film itself, not beside it).
  bool facing = false;
};
FilmEye eye_in_film(const FilmGeometry& film, const Vec3& eye_in_room_m);
// The same for every film: a viewer between two films is on the back of one and the front of
// the other.
std::vector<FilmEye> eyes_in_films(std::span<const FilmGeometry> films, const Vec3& eye_in_room_m);

// Viewer samples in R -> the same samples in S_i, for film i's own ViewPlanner (one planner per
// film, each planning that film's two sides; viewers beside the film are planned like any other).
std::vector<ViewerSample> samples_in_film(const FilmGeometry& film, std::span<const ViewerSample> samples_in_room);

// The view output `output` of film output.film_index shows, from that film's plan: as
// make_view_spec, with that film's size. An output whose film index is out of range gets film 0.
ViewSpec make_film_view_spec(const scenes::Installation& installation, const scenes::OutputConfig& output,
                             const PlannedView& planned);

// A model placed in R, as film i's renderer wants it: model -> S_i = T_S_from_R * model -> R.
Eigen::Affine3d model_to_film(const FilmGeometry& film, const Eigen::Affine3d& model_to_room);
// Moves every model of `renderer`'s scene from its pose in R (`models_in_room`, in scene order:
// the SceneContent given to set_scene with poses in R) into film i's S_i, before that film's
// views are rendered. One set_model_transform per model, nothing uploaded; an error when the
// counts differ. The scene's light_dir is not turned: it stays a direction of each film's S_i.
Status place_scene_for_film(Renderer& renderer, std::span<const SceneModel> models_in_room, const FilmGeometry& film);

}  // namespace fog::viewer
