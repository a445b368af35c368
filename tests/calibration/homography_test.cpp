#include "fog/calibration/homography.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "fog/core/units.hpp"

namespace fog::calibration {
namespace {

// A scanner at the film's top-left corner, a little in front of it, rotated by a few degrees, with
// its scan plane slightly tilted (the perspective part of the homography).
Mat3 true_homography() {
  const double th = deg_to_rad(-93.0);
  Mat3 h;
  h << std::cos(th), -std::sin(th), -1.05, std::sin(th), std::cos(th), 0.78, 0.01, -0.02, 1.0;
  return h;
}

// 3x3 grid of film targets on a 2.0 x 1.5 m film (S coordinates, metres).
std::vector<Vec2> film_targets() {
  std::vector<Vec2> out;
  for (double v : {0.1, 0.5, 0.9})
    for (double u : {0.1, 0.5, 0.9}) out.emplace_back((u - 0.5) * 2.0, (0.5 - v) * 1.5);
  return out;
}

std::vector<Vec2> scan_points(const Mat3& h, const std::vector<Vec2>& film, double noise_m, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise_m);
  const Mat3 inv = h.inverse();
  std::vector<Vec2> out;
  for (const auto& f : film) out.push_back(apply_homography(inv, f) + Vec2(n(rng), n(rng)));
  return out;
}

TEST(Homography, ExactDataRecoversTheMapping) {
  const Mat3 h = true_homography();
  const auto film = film_targets();
  const auto scan = scan_points(h, film, 0.0, 1);
  auto fit = fit_homography(scan, film);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_LT(fit->rms_m, 1e-9);
  EXPECT_TRUE(fit->rejected.empty());
  for (double x : {-0.9, 0.0, 0.9})
    for (double y : {-0.7, 0.0, 0.7})
      EXPECT_LT((apply_homography(fit->h, apply_homography(h.inverse(), Vec2(x, y))) - Vec2(x, y)).norm(), 1e-9);
}

TEST(Homography, StatisticalNoiseGivesMillimetreResiduals) {
  const Mat3 h = true_homography();
  const auto film = film_targets();
  double worst_rms = 0, worst_err = 0;
  for (uint32_t seed = 1; seed <= 20; ++seed) {
    const auto scan = scan_points(h, film, 0.005, seed);  // LMS200: ~5 mm statistical
    auto fit = fit_homography(scan, film);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    EXPECT_TRUE(fit->rejected.empty()) << "seed " << seed;
    worst_rms = std::max(worst_rms, fit->rms_m);
    // Mapping error against the truth across the film (not only at the targets).
    for (double x = -0.9; x <= 0.9; x += 0.3)
      for (double y = -0.7; y <= 0.7; y += 0.35) {
        const Vec2 scan_pt = apply_homography(h.inverse(), Vec2(x, y));
        worst_err = std::max(worst_err, (apply_homography(fit->h, scan_pt) - Vec2(x, y)).norm());
      }
  }
  EXPECT_LT(worst_rms, 0.010);
  EXPECT_LT(worst_err, 0.020);
}

TEST(Homography, SystematicErrorIsAbsorbedAndOutlierRejected) {
  const Mat3 h = true_homography();
  const auto film = film_targets();
  auto scan = scan_points(h, film, 0.005, 7);
  // A few cm of smooth systematic range error: a scale error of 1.5 % plus a 2 cm offset.
  for (auto& p : scan) p = p * 1.015 + Vec2(0.02, -0.01);
  scan[4] += Vec2(0.25, 0.1);  // the operator touched the wrong place for the centre target
  auto fit = fit_homography(scan, film);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  ASSERT_EQ(fit->rejected.size(), 1u);
  EXPECT_EQ(fit->rejected[0], 4u);
  EXPECT_FALSE(fit->inlier[4]);
  EXPECT_GT(fit->residual_m[4], 0.1);
  EXPECT_LT(fit->rms_m, 0.012);
}

TEST(Homography, FourPointsAreEnough) {
  const Mat3 h = true_homography();
  std::vector<Vec2> film{{-0.9, 0.6}, {0.9, 0.6}, {0.9, -0.6}, {-0.9, -0.6}};
  auto fit = fit_homography(scan_points(h, film, 0.0, 1), film);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_LT(fit->rms_m, 1e-9);
}

TEST(Homography, RefusesTooFewPoints) {
  std::vector<Vec2> a{{0, 0}, {1, 0}, {0, 1}};
  auto fit = fit_homography(a, a);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.error().message.find("at least 4 points, got 3"), std::string::npos) << fit.error().message;
}

TEST(Homography, RefusesCollinearTargets) {
  std::vector<Vec2> a{{0, 0}, {0.5, 0.001}, {1, 0}, {1.5, 0.0}, {2, 0.002}};
  std::vector<Vec2> b{{0, 0}, {0.5, 0.5}, {1, 0}, {1.5, 1.0}, {2, 0.0}};
  auto fit = fit_homography(a, b);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.error().message.find("collinear"), std::string::npos) << fit.error().message;
  EXPECT_NE(fit.error().message.find("scan-plane"), std::string::npos) << fit.error().message;
}

TEST(Homography, RefusesCoincidentTargets) {
  std::vector<Vec2> a{{0, 0}, {1, 0}, {0, 1}, {1, 1}, {1.002, 1.001}};
  std::vector<Vec2> b{{0, 0}, {1, 0}, {0, 1}, {1, 1}, {0.5, 0.5}};
  auto fit = fit_homography(a, b);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.error().message.find("points 3 and 4 coincide"), std::string::npos) << fit.error().message;
}

TEST(Homography, RefusesSizeMismatchAndNonFinite) {
  std::vector<Vec2> a{{0, 0}, {1, 0}, {0, 1}, {1, 1}};
  std::vector<Vec2> b{{0, 0}, {1, 0}, {0, 1}};
  EXPECT_FALSE(fit_homography(a, b).ok());
  auto c = a;
  c[2].x() = std::nan("");
  auto fit = fit_homography(c, a);
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.error().message.find("not finite"), std::string::npos);
}

TEST(Homography, ReportsWhenNoConsistentSetExists) {
  // Random points: no four-point model explains more than its own set within 1 mm.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec2> a, b;
  for (int i = 0; i < 9; ++i) {
    a.emplace_back(u(rng), u(rng));
    b.emplace_back(u(rng), u(rng));
  }
  HomographyOptions opt;
  opt.inlier_threshold_m = 0.001;
  auto fit = fit_homography(a, b, opt);
  // Any 4 points define an exact homography, so RANSAC finds one; the remaining five must be
  // rejected, and the fit must say so rather than pretend.
  if (fit.ok()) {
    EXPECT_GE(fit->rejected.size(), 4u);
  } else {
    EXPECT_NE(fit.error().message.find("agree"), std::string::npos) << fit.error().message;
  }
}

TEST(Homography, RandomSamplingBeyondEnumerationLimit) {
  const Mat3 h = true_homography();
  std::vector<Vec2> film;
  for (int i = 0; i < 40; ++i) film.emplace_back(-0.9 + 0.045 * i, 0.7 * std::sin(i * 0.7));
  auto scan = scan_points(h, film, 0.003, 5);
  scan[3] += Vec2(0.3, 0);
  scan[17] += Vec2(0, -0.2);
  HomographyOptions opt;
  opt.max_enumerated_sets = 10;
  auto fit = fit_homography(scan, film, opt);
  ASSERT_TRUE(fit.ok()) << fit.error().message;
  EXPECT_EQ(fit->rejected, (std::vector<size_t>{3, 17}));
}

}  // namespace
}  // namespace fog::calibration
