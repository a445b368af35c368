// The LOD tree: a permutation of the cloud, nested cells, budgets, culling against the off-axis
// frustum, nearest/largest first, and the cache file (round trip and corrupt files).
#include "fog/viewer/lod.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "fog/core/file.hpp"
#include "fog/test/support.hpp"

namespace fog::viewer {
namespace {

std::vector<float> random_cloud(size_t n, Vec3 lo, Vec3 hi, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<float> p(n * 3);
  for (size_t i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) p[i * 3 + a] = std::uniform_real_distribution<float>(float(lo[a]), float(hi[a]))(rng);
  }
  return p;
}

LodOptions small_nodes() {
  LodOptions o;
  o.points_per_node = 256;
  return o;
}

TEST(PointLod, OrderIsAPermutationAndNodesTileTheBuffer) {
  const auto cloud = random_cloud(50000, Vec3(-1, -1, -1), Vec3(1, 1, 1), 1);
  int progress_calls = 0;
  double last = 0;
  const auto lod = PointLod::build(cloud, small_nodes(), [&](double f) {
    EXPECT_GE(f, last);
    last = f;
    ++progress_calls;
  });
  EXPECT_EQ(last, 1.0);
  EXPECT_LE(progress_calls, 110);
  ASSERT_EQ(lod.point_count(), 50000u);
  std::vector<int> seen(50000, 0);
  for (uint32_t i : lod.order()) seen[i]++;
  for (int s : seen) ASSERT_EQ(s, 1);
  // Every vertex belongs to exactly one node, and a node's points lie in its cell.
  std::vector<int> covered(50000, 0);
  for (const auto& node : lod.nodes()) {
    for (uint32_t v = node.first; v < node.first + node.count; ++v) {
      covered[v]++;
      const uint32_t p = lod.order()[v];
      for (int a = 0; a < 3; ++a) {
        ASSERT_LE(std::abs(cloud[p * 3 + a] - node.center[a]), node.half_size * 1.0001f + 1e-6f);
      }
    }
    for (int c = 0; c < node.child_count; ++c) {
      const auto& child = lod.nodes()[node.first_child + c];
      EXPECT_EQ(child.depth, node.depth + 1);
      EXPECT_FLOAT_EQ(child.half_size, node.half_size / 2);
    }
  }
  for (int c : covered) ASSERT_EQ(c, 1);
  EXPECT_GT(lod.nodes().size(), 8u);
}

TEST(PointLod, BuildIsDeterministic) {
  const auto cloud = random_cloud(20000, Vec3(0, 0, 0), Vec3(3, 1, 2), 7);
  const auto a = PointLod::build(cloud, small_nodes()), b = PointLod::build(cloud, small_nodes());
  EXPECT_EQ(a.order(), b.order());
  EXPECT_EQ(a.nodes().size(), b.nodes().size());
}

Frustum front_frustum(const Vec3& eye) {
  return off_axis_frustum(view_corners(Side::kFront, 2.0, 1.5), eye, 0.05, 100);
}

TEST(PointLod, SelectionRespectsTheBudgetAndTakesEverythingWhenItFits) {
  const auto cloud = random_cloud(40000, Vec3(-0.9, -0.7, -2), Vec3(0.9, 0.7, -0.5), 3);
  const auto lod = PointLod::build(cloud, small_nodes());
  LodSelection all;
  lod.select(front_frustum(Vec3(0, 0, 2)), Eigen::Affine3d::Identity(), 800, 1'000'000, all);
  EXPECT_EQ(all.points, 40000u);
  LodSelection some;
  lod.select(front_frustum(Vec3(0, 0, 2)), Eigen::Affine3d::Identity(), 800, 5000, some);
  EXPECT_LE(some.points, 5000u);
  EXPECT_GT(some.points, 2500u);
  size_t sum = 0;
  for (size_t i = 0; i < some.counts.size(); ++i) {
    sum += some.counts[i];
    if (i) {
      EXPECT_GT(some.firsts[i], some.firsts[i - 1] + some.counts[i - 1] - 1);  // sorted, merged
    }
  }
  EXPECT_EQ(sum, some.points);
}

TEST(PointLod, CullsAgainstTheOffAxisFrustum) {
  // Behind the film, far to the right: visible through the film from an eye on the right? No —
  // the ray from (2, 0, 2) to (3, 0, -1) crosses the film plane at x = 2.67, outside the film.
  const auto outside = random_cloud(5000, Vec3(2.8, -0.2, -1.2), Vec3(3.2, 0.2, -0.8), 4);
  const auto lod = PointLod::build(outside, small_nodes());
  LodSelection s;
  lod.select(front_frustum(Vec3(2, 0, 2)), Eigen::Affine3d::Identity(), 800, 1'000'000, s);
  EXPECT_EQ(s.points, 0u);
  // The same cloud seen from an eye on the left through the film is selected.
  LodSelection t;
  lod.select(front_frustum(Vec3(-2, 0, 0.5)), Eigen::Affine3d::Identity(), 800, 1'000'000, t);
  EXPECT_EQ(t.points, 5000u);
  // Moved by the model transform into view from (2, 0, 2).
  LodSelection u;
  Eigen::Affine3d shift = Eigen::Affine3d::Identity();
  shift.translate(Eigen::Vector3d(-3, 0, 0));
  lod.select(front_frustum(Vec3(2, 0, 2)), shift, 800, 1'000'000, u);
  EXPECT_EQ(u.points, 5000u);
}

TEST(PointLod, NearDetailComesFirst) {
  // A long cloud from just behind the film to far away: under a tight budget the selected points
  // are nearer than the cloud's average.
  const auto cloud = random_cloud(60000, Vec3(-0.5, -0.3, -20), Vec3(0.5, 0.3, -0.1), 5);
  const auto lod = PointLod::build(cloud, small_nodes());
  LodSelection s;
  lod.select(front_frustum(Vec3(0, 0, 1)), Eigen::Affine3d::Identity(), 800, 6000, s);
  double selected_z = 0;
  for (size_t i = 0; i < s.firsts.size(); ++i) {
    for (int v = s.firsts[i]; v < s.firsts[i] + s.counts[i]; ++v) selected_z += cloud[lod.order()[v] * 3 + 2];
  }
  selected_z /= double(s.points);
  EXPECT_GT(selected_z, -10.05 + 2.0);  // the cloud's mean z is -10.05
}

TEST(PointLod, BigCloudBuiltInParallelIsAPermutationAndRepeatable) {
  // Over 200 k points the keys, the sort and the root's subtrees are built on several threads.
  const auto cloud = random_cloud(300000, Vec3(-5, -1, -2), Vec3(5, 1, 2), 9);
  const auto a = PointLod::build(cloud, small_nodes()), b = PointLod::build(cloud, small_nodes());
  EXPECT_EQ(a.order(), b.order());
  ASSERT_EQ(a.nodes().size(), b.nodes().size());
  std::vector<uint8_t> seen(300000, 0), covered(300000, 0);
  for (uint32_t i : a.order()) seen[i]++;
  for (uint8_t s : seen) ASSERT_EQ(s, 1);
  for (size_t i = 0; i < a.nodes().size(); ++i) {
    const auto& node = a.nodes()[i];
    EXPECT_EQ(node.first, b.nodes()[i].first);
    for (uint32_t v = node.first; v < node.first + node.count; ++v) covered[v]++;
    for (int c = 0; c < node.child_count; ++c) {
      ASSERT_GT(node.first_child, static_cast<int32_t>(i));
      EXPECT_EQ(a.nodes()[node.first_child + c].depth, node.depth + 1);
    }
  }
  for (uint8_t c : covered) ASSERT_EQ(c, 1);
}

TEST(PointLod, CacheRoundTripAndCorruptFiles) {
  test::TempDir dir;
  const auto cloud = random_cloud(10000, Vec3(-1, -1, -1), Vec3(1, 1, 1), 6);
  const auto lod = PointLod::build(cloud, small_nodes());
  const auto path = dir / "cloud.ply.foglod";
  ASSERT_TRUE(lod.save(path, 1234, 5678).ok());
  auto loaded = PointLod::load(path, 1234, 5678, 10000);
  ASSERT_TRUE(loaded.ok()) << loaded.error().message;
  EXPECT_EQ(loaded->order(), lod.order());
  EXPECT_EQ(loaded->nodes().size(), lod.nodes().size());

  // The cache is checked against the points it was built over, not only the file's size and time:
  // another cloud behind the same size and time stamp (a copy that kept the time) is refused.
  EXPECT_EQ(lod.source_fingerprint(), PointLod::fingerprint(cloud));
  ASSERT_TRUE(PointLod::load(path, 1234, 5678, 10000, PointLod::fingerprint(cloud)).ok());
  auto other = cloud;
  other[17] += 0.5f;
  auto changed = PointLod::load(path, 1234, 5678, 10000, PointLod::fingerprint(other));
  ASSERT_FALSE(changed.ok());
  EXPECT_NE(changed.error().message.find("stale"), std::string::npos) << changed.error().message;
  EXPECT_NE(changed.error().message.find("fingerprint"), std::string::npos) << changed.error().message;
  auto stale = PointLod::load(path, 1234, 9999, 10000);
  ASSERT_FALSE(stale.ok());
  EXPECT_NE(stale.error().message.find("stale"), std::string::npos);
  EXPECT_FALSE(PointLod::load(path, 1234, 5678, 10001).ok());

  auto bytes = read_file(path);
  ASSERT_TRUE(bytes.ok());
  const std::string truncated = bytes->substr(0, bytes->size() - 7);
  auto t = PointLod::parse(truncated, "t.foglod", 1234, 5678, 10000);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.error().message.find("t.foglod"), std::string::npos);
  std::string old_version = *bytes;
  old_version[7] = '1';  // FOGLOD01: no fingerprint, rebuilt
  auto old = PointLod::parse(old_version, "o.foglod", 1234, 5678, 10000);
  ASSERT_FALSE(old.ok());
  EXPECT_NE(old.error().message.find("older LOD cache version"), std::string::npos) << old.error().message;
  std::string bad_magic = *bytes;
  bad_magic[0] = 'X';
  EXPECT_FALSE(PointLod::parse(bad_magic, "m.foglod", 1234, 5678, 10000).ok());
  // A node range pointing past the buffer: node 0's count field (after magic 8 + header 40 + 16 + 4).
  std::string bad_range = *bytes;
  const uint32_t huge = 0xfffffff0u;
  std::memcpy(&bad_range[8 + 40 + 16 + 4], &huge, 4);
  auto r = PointLod::parse(bad_range, "r.foglod", 1234, 5678, 10000);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("node 0"), std::string::npos);
}

}  // namespace
}  // namespace fog::viewer
