#include "fog/viewer/films.hpp"

#include <cmath>
#include <string>

namespace fog::viewer {

std::vector<FilmGeometry> film_geometry(const scenes::Installation& installation) {
  std::vector<FilmGeometry> out;
  for (const auto& f : installation.films) out.push_back({f.name, f.width_m, f.height_m, f.T_R_from_S()});
  if (out.empty()) out.push_back({"screen", installation.screen_width_m, installation.screen_height_m, {}});
  return out;
}

FilmEye eye_in_film(const FilmGeometry& film, const Vec3& eye_in_room_m) {
  FilmEye e;
  e.eye_m = film.T_S_from_R() * eye_in_room_m;
  e.side = side_of_z(e.eye_m.z());
  e.facing = std::abs(e.eye_m.x()) <= 0.5 * film.width_m && std::abs(e.eye_m.y()) <= 0.5 * film.height_m;
  return e;
}

std::vector<FilmEye> eyes_in_films(std::span<const FilmGeometry> films, const Vec3& eye_in_room_m) {
  std::vector<FilmEye> out;
  out.reserve(films.size());
  for (const auto& f : films) out.push_back(eye_in_film(f, eye_in_room_m));
  return out;
}

std::vector<ViewerSample> samples_in_film(const FilmGeometry& film, std::span<const ViewerSample> samples_in_room) {
  const Isometry3 to_s = film.T_S_from_R();
  std::vector<ViewerSample> out(samples_in_room.begin(), samples_in_room.end());
  for (auto& s : out) s.eye_m = to_s * s.eye_m;
  return out;
}

ViewSpec make_film_view_spec(const scenes::Installation& installation, const scenes::OutputConfig& output,
                             const PlannedView& planned) {
  ViewSpec v = make_view_spec(installation, output, planned);
  const size_t i = output.film_index < installation.films.size() ? output.film_index : 0;
  if (i < installation.films.size()) {
    v.screen_width_m = installation.films[i].width_m;
    v.screen_height_m = installation.films[i].height_m;
  }
  return v;
}

Eigen::Affine3d model_to_film(const FilmGeometry& film, const Eigen::Affine3d& model_to_room) {
  return Eigen::Affine3d(film.T_S_from_R().matrix()) * model_to_room;
}

Status place_scene_for_film(Renderer& renderer, std::span<const SceneModel> models_in_room, const FilmGeometry& film) {
  if (models_in_room.size() != renderer.scene().models.size()) {
    return Error("film \"" + film.name + "\": " + std::to_string(models_in_room.size()) +
                 " model poses for a scene of " + std::to_string(renderer.scene().models.size()) + " models");
  }
  for (size_t i = 0; i < models_in_room.size(); ++i) {
    if (auto s = renderer.set_model_transform(i, model_to_film(film, models_in_room[i].model_to_screen)); !s) {
      return s;
    }
  }
  return {};
}

}  // namespace fog::viewer
