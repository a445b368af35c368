// View geometry of placed models: the clip planes that fit a scene, whether each model can be seen
// from the installation's default eyes, and the size at which a model fits the film. Plain
// functions over bounding boxes (no GL): the renderer, `fogscreen render`, `run` and `info` call
// them. Every function is pure and may run on any thread. Metres in S.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fog/core/geometry.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/viewer/projection.hpp"
#include "fog/viewer/renderer.hpp"

namespace fog::viewer {

// An axis-aligned box in S.
struct BoxS {
  Vec3 min_m{0, 0, 0};
  Vec3 max_m{0, 0, 0};
};
// The S box around `model`'s bounds placed by its model_to_screen; nullopt for an empty model.
std::optional<BoxS> screen_bounds(const SceneModel& model);

struct ClipRange {
  double near_m = 0.05;
  double far_m = 200.0;
};
// Clip distances along the view normal for a view of `corners` from `eye_m` that enclose the
// visible models' boxes and the film, kept within [near_limit_m, far_limit_m] (the installation's
// viewer.near_m / far_m): near is half the nearest depth, far 1 % past the farthest. A model around
// or behind the eye leaves near at the limit; an empty scene gives the limits.
ClipRange fit_clip_range(const SceneContent& content, const ScreenCorners& corners, const Vec3& eye_m,
                         double near_limit_m, double far_limit_m);

// One line per model that is placed badly for the installation's default eyes
// (viewer.default_eye_front / default_eye_back, the film and viewer.near_m / far_m), judged on
// its bounding box: it lies outside every view (behind the viewer, beside the film), beyond the far
// plane (wholly or in part), or a default eye is inside its bounds (unless the box holds both
// eyes and the whole film: a room around the installation is meant). Each line starts with
// `model "NAME": ` and says what to change; an empty result means every model can be seen.
std::vector<std::string> placement_warnings(const SceneContent& content, const scenes::Installation& installation);

// The loaders' warnings of every model (Model::warnings: one line per kind with its count), each
// as `model "NAME": kind: detail (N times)`, for the HUD and logs that do not name files.
std::vector<std::string> model_load_warnings(const SceneContent& content);

}  // namespace fog::viewer
