#include "fog/calibration/rigid.hpp"

#include <random>

#include <gtest/gtest.h>

#include "fog/core/units.hpp"

namespace fog::calibration {
namespace {

std::vector<Vec3> screen_points() {
  // Film corners and centre at 1 m in front, and the centre at 2 m (S, metres).
  return {{-1, 0.75, 1}, {1, 0.75, 1}, {1, -0.75, 1}, {-1, -0.75, 1}, {0, 0, 1}, {0, 0, 2}};
}

TEST(Rigid, RecoversTransformUnderNoise) {
  const Isometry3 truth = make_transform(Vec3(0.1, 1.9, 0.4), Vec3(-12, 178, 3));  // tracker -> S
  const auto dst = screen_points();
  std::vector<Vec3> src;
  std::mt19937 rng(4);
  std::normal_distribution<double> n(0, 0.005);
  for (const auto& p : dst) src.push_back(truth.inverse() * p + Vec3(n(rng), n(rng), n(rng)));
  auto fit = fit_rigid(src, dst);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_DOUBLE_EQ(fit->scale, 1.0);
  EXPECT_LT(fit->rms_m, 0.012);
  EXPECT_EQ(fit->residual_m.size(), dst.size());
  EXPECT_LT((fit->transform.translation() - truth.translation()).norm(), 0.02);
  const Eigen::AngleAxisd err(fit->transform.linear() * truth.linear().transpose());
  EXPECT_LT(rad_to_deg(err.angle()), 1.0);
}

TEST(Rigid, SimilarityRecoversScale) {
  // A tracker that reports millimetre-ish units scaled by 0.8 (e.g. a wrong face-size prior).
  const Isometry3 truth = make_transform(Vec3(0.0, 0.5, 0.2), Vec3(5, -3, 90));
  const auto dst = screen_points();
  std::vector<Vec3> src;
  for (const auto& p : dst) src.push_back((truth.inverse() * p) / 0.8);
  RigidOptions opt;
  opt.with_scale = true;
  auto fit = fit_rigid(src, dst, opt);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_NEAR(fit->scale, 0.8, 1e-9);
  EXPECT_LT(fit->rms_m, 1e-9);
  for (size_t i = 0; i < src.size(); ++i) {
    const Eigen::Vector4d q = fit->matrix() * src[i].homogeneous();
    EXPECT_LT((q.head<3>() - dst[i]).norm(), 1e-9);
  }
}

TEST(Rigid, RefusesDegenerateInput) {
  std::vector<Vec3> two{{0, 0, 0}, {1, 0, 0}};
  auto few = fit_rigid(two, two);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.error().message.find("at least 3 points, got 2"), std::string::npos);

  std::vector<Vec3> line{{0, 0, 0}, {1, 0, 0}, {2, 0.001, 0}, {3, 0, 0}};
  auto col = fit_rigid(line, line);
  ASSERT_FALSE(col.ok());
  EXPECT_NE(col.error().message.find("collinear"), std::string::npos);

  std::vector<Vec3> dup{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.001, 1, 0}};
  auto same = fit_rigid(dup, dup);
  ASSERT_FALSE(same.ok());
  EXPECT_NE(same.error().message.find("points 2 and 3 coincide"), std::string::npos);

  std::vector<Vec3> three{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  EXPECT_FALSE(fit_rigid(three, two).ok());
}

}  // namespace
}  // namespace fog::calibration
