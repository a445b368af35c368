// Several films in one room (issue #18): the three-film site rendered off-screen through OSMesa.
// Markers placed in the room frame R land, on every output of every film, where the projection
// predicts: the eye carried into that film's S_i, the model moved R -> S_i, from eyes in front
// of, between and behind the films. Also the films' geometry helpers without GL.
#include <gtest/gtest.h>

#include "fog/scenes/installation.hpp"
#include "fog/viewer/films.hpp"
#include "fog/viewer/projection.hpp"
#include "fog/viewer/renderer.hpp"
#include "render_fixtures.hpp"
#include "three_film_site.hpp"

namespace fog::viewer {
namespace {

scenes::Installation site() {
  auto r = scenes::parse_installation(testing::kThreeFilmSite, "/test/three_films.json");
  EXPECT_TRUE(r.ok()) << r.error().message;
  return r.ok() ? *r : scenes::Installation{};
}

TEST(Films, AViewerBetweenTwoFilmsSeesTheBackOfOneAndTheFrontOfTheOther) {
  const auto inst = site();
  const auto films = film_geometry(inst);
  ASSERT_EQ(films.size(), 3u);
  const auto between = eyes_in_films(films, testing::kSiteEyes[1].eye_m);
  EXPECT_EQ(between[1].side, Side::kBack);   // behind the right film
  EXPECT_EQ(between[2].side, Side::kFront);  // in front of the side film
  EXPECT_TRUE(between[2].facing);
  const auto front = eyes_in_films(films, testing::kSiteEyes[0].eye_m);
  EXPECT_EQ(front[0].side, Side::kFront);
  EXPECT_EQ(front[1].side, Side::kFront);
  EXPECT_FALSE(front[0].facing);  // x = 0.2 in R is 1.2 right of the left film's centre: beside it
  EXPECT_TRUE(front[1].facing);
  EXPECT_EQ(eyes_in_films(films, testing::kSiteEyes[3].eye_m)[2].side, Side::kBack);
  // Samples and models move with the same transform.
  std::vector<ViewerSample> samples{{7, {}, testing::kSiteEyes[1].eye_m, 0.06}};
  const auto in_side = samples_in_film(films[2], samples);
  EXPECT_TRUE(in_side[0].eye_m.isApprox(between[2].eye_m, 1e-12));
  EXPECT_EQ(in_side[0].id, 7);
  const Eigen::Affine3d m = model_to_film(films[2], Eigen::Affine3d(Eigen::Translation3d(2.6, 0, -1.0)));
  EXPECT_LT(m.translation().norm(), 1e-12);  // the side film's centre is its S origin
  // The view spec takes the output's film size.
  PlannedView planned;
  planned.eye_m = Vec3(0, 0, 2);
  const ViewSpec v = make_film_view_spec(inst, inst.outputs[4], planned);
  EXPECT_DOUBLE_EQ(v.screen_width_m, 1.6);
}

class FilmsRenderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    context_ = testing::offscreen(&why);
    if (!context_) GTEST_SKIP() << "no OSMesa context: " << why;
    auto r = Renderer::create(*context_);
    ASSERT_TRUE(r.ok()) << r.error().message;
    renderer_ = std::move(*r);
  }
  GlContext* context_ = nullptr;
  std::unique_ptr<Renderer> renderer_;
};

TEST_F(FilmsRenderTest, MarkersInTheRoomLandWhereTheProjectionPredictsOnEveryOutput) {
  const auto inst = site();
  const auto films = film_geometry(inst);
  std::vector<Isometry3> poses;
  for (const auto& f : films) poses.push_back(f.T_R_from_S);
  const auto markers = testing::site_markers(poses);
  SceneContent content;
  content.models.push_back(testing::place(testing::marker_cloud(markers), 3));
  ASSERT_TRUE(renderer_->set_scene(content).ok());
  std::vector<int> checked_per_output(inst.outputs.size(), 0);
  for (const auto& eye : testing::kSiteEyes) {
    for (size_t oi = 0; oi < inst.outputs.size(); ++oi) {
      const auto& output = inst.outputs[oi];
      const FilmGeometry& film = films[output.film_index];
      ASSERT_TRUE(place_scene_for_film(*renderer_, content.models, film).ok());
      // The eye on this output's side, else its mirror image through the film (other_side = mirror).
      FilmEye e = eye_in_film(film, eye.eye_m);
      PlannedView planned;
      planned.eye_m = e.side == output.view ? e.eye_m : Vec3(e.eye_m.x(), e.eye_m.y(), -e.eye_m.z());
      const ViewSpec spec = make_film_view_spec(inst, output, planned);
      auto view = renderer_->render_view(spec);
      ASSERT_TRUE(view.ok()) << view.error().message;
      auto image = renderer_->render_output_image(*view, output);
      ASSERT_TRUE(image.ok()) << image.error().message;
      const auto frustum = renderer_->frustum(*view);
      ASSERT_TRUE(frustum);
      const int w = output.size_px[0], h = output.size_px[1];
      const OutputMapping mapping(w, h, output.mirror_x, output.warp_corners_px);
      const std::string what = std::string(eye.name) + ", " + output.name;
      std::vector<std::optional<Vec2>> predicted;
      for (const auto& m : markers) {
        auto p = project_to_pixel(*frustum, film.T_S_from_R() * m.position_m, w, h);
        if (p && (p->x() < 4 || p->y() < 4 || p->x() > w - 4 || p->y() > h - 4)) p.reset();
        if (p) *p = mapping.view_to_output(*p);
        predicted.push_back(p);
      }
      int checked = 0;
      for (size_t i = 0; i < markers.size(); ++i) {
        if (!predicted[i]) continue;
        bool crowded = false;
        for (size_t j = 0; j < markers.size(); ++j) {
          if (j != i && predicted[j] && (*predicted[j] - *predicted[i]).norm() < 8) crowded = true;
        }
        if (crowded) continue;
        const auto found = testing::find_colour(*image, markers[i].rgb, 60);
        EXPECT_TRUE(found.has_value()) << what << ": marker " << i << " not found near " << predicted[i]->transpose();
        if (!found) continue;
        EXPECT_LT((*found - *predicted[i]).norm(), 1.0)
            << what << ": marker " << i << " at " << found->transpose() << ", predicted " << predicted[i]->transpose();
        ++checked;
      }
      // An eye that faces the film (its foot inside the film rectangle) sees that film's markers;
      // one far beside it may see it too obliquely for any.
      if (e.facing) {
        EXPECT_GE(checked, 2) << what;
      }
      checked_per_output[oi] += checked;
    }
  }
  for (size_t oi = 0; oi < inst.outputs.size(); ++oi) {
    EXPECT_GE(checked_per_output[oi], 6) << inst.outputs[oi].name << ": too few markers checked over the eyes";
  }
}

}  // namespace
}  // namespace fog::viewer
