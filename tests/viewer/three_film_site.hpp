// The three-film test site of issue #18: two films side by side facing +z of the room frame R,
// and a third at 90 degrees to them (its front facing -x, towards the space behind the pair), with
// markers placed in R around every film, and eyes in front of, between and behind the films.
// Shared by tests/viewer/films_render_test.cpp and the cluster render test.
#pragma once

#include <array>
#include <vector>

#include "fog/core/geometry.hpp"
#include "render_fixtures.hpp"

namespace fog::viewer::testing {

inline constexpr const char* kThreeFilmSite = R"({
  "version": 1,
  "name": "three films",
  "films": [
    {"name": "left", "width_m": 2.0, "height_m": 1.5, "position_m": [-1.0, 0, 0]},
    {"name": "right", "width_m": 2.0, "height_m": 1.5, "position_m": [1.0, 0, 0]},
    {"name": "side", "width_m": 1.6, "height_m": 1.5, "position_m": [2.6, 0, -1.0], "rotation_deg": [0, -90, 0]}
  ],
  "viewer": {"near_m": 0.02},
  "outputs": [
    {"name": "left-front", "film": "left", "view": "front", "size_px": [160, 120]},
    {"name": "left-back", "film": "left", "view": "back", "size_px": [160, 120], "mirror_x": true},
    {"name": "right-front", "film": "right", "view": "front", "size_px": [160, 120]},
    {"name": "right-back", "film": "right", "view": "back", "size_px": [160, 120], "mirror_x": true},
    {"name": "side-front", "film": "side", "view": "front", "size_px": [128, 120]},
    {"name": "side-back", "film": "side", "view": "back", "size_px": [128, 120], "mirror_x": true}
  ],
  "cluster": {"ranks": [{"films": ["left"]}, {"films": ["right"]}, {"films": ["side"]}]},
  "scene": "scene.json"
})";

struct SiteEye {
  Vec3 eye_m;  // in R
  const char* name;
};
inline const std::array<SiteEye, 4> kSiteEyes{{
    {{0.2, 0.1, 2.4}, "in front of the pair"},
    {{1.6, -0.1, -0.9}, "between the right film and the side film"},
    {{-0.6, 0.2, -2.3}, "behind the pair"},
    {{4.2, 0.1, -1.1}, "behind the side film"},
}};

// Markers in R: four around each film (placed in that film's S and carried to R), each colour
// from {0, 128, 255}^3 so that no two are within find_colour's tolerance.
inline std::vector<Marker> site_markers(const std::vector<Isometry3>& films_T_R_from_S) {
  const std::array<Vec3, 4> in_film{Vec3(-0.5, 0.35, 0.3), Vec3(0.45, -0.3, -0.35), Vec3(0.1, 0.4, -0.8),
                                    Vec3(-0.3, -0.45, 0.6)};
  std::vector<Marker> out;
  int colour = 1;
  for (const auto& t : films_T_R_from_S) {
    for (const auto& p : in_film) {
      std::array<uint8_t, 3> rgb{};
      int c = colour++;
      for (int k = 0; k < 3; ++k, c /= 3) rgb[size_t(k)] = uint8_t(c % 3 == 0 ? 0 : c % 3 == 1 ? 128 : 255);
      out.push_back({t * p, rgb});
    }
  }
  return out;
}

}  // namespace fog::viewer::testing
