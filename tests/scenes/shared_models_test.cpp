// The real models in ../shared/data/models (see its README for what each exercises).
#include <gtest/gtest.h>

#include "fog/scenes/loaders.hpp"
#include "fog/core/file.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

struct Expected {
  const char* file;
  size_t points;
  size_t triangles;
  size_t dropped;
  bool colors;
  const char* format;
};

class SharedModels : public ::testing::TestWithParam<Expected> {};

TEST_P(SharedModels, CountsMatchTheDataReadme) {
  const auto& e = GetParam();
  FOG_REQUIRE_SHARED_DATA(std::string("models/") + e.file);
  auto r = load_model(test::shared_data_dir() / "models" / e.file);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->point_count(), e.points);
  EXPECT_EQ(r->triangle_count(), e.triangles);
  EXPECT_EQ(r->dropped_non_finite, e.dropped);
  EXPECT_EQ(r->has_colors(), e.colors);
  EXPECT_EQ(r->format, e.format);
  EXPECT_FALSE(r->bounds.empty());
}

// platonic_shelf: 50 polygons (6 quads, 12 pentagons, ...) triangulated as fans.
INSTANTIATE_TEST_SUITE_P(
    Real, SharedModels,
    ::testing::Values(Expected{"office1_kinect.pcd", 254456, 0, 52744, true, "pcd binary_compressed"},
                      Expected{"lidar_scan_cloudcompare.ply", 69792, 0, 0, false, "ply binary_little_endian"},
                      Expected{"bunny_zipper_ascii.ply", 35947, 69451, 0, false, "ply ascii"},
                      Expected{"platonic_shelf_big_endian.ply", 50, 80, 0, false, "ply binary_big_endian"},
                      Expected{"platonic_shelf_ascii.ply", 50, 80, 0, false, "ply ascii"}),
    [](const auto& info) {
      std::string n = info.param.file;
      for (auto& c : n) {
        if (!isalnum(static_cast<unsigned char>(c))) c = '_';
      }
      return n;
    });

TEST(SharedModels, LidarKeepsCloudCompareMetadata) {
  FOG_REQUIRE_SHARED_DATA("models/lidar_scan_cloudcompare.ply");
  auto r = load_model(test::shared_data_dir() / "models/lidar_scan_cloudcompare.ply");
  ASSERT_TRUE(r.ok());
  bool obj_info = false;
  for (const auto& m : r->metadata) obj_info = obj_info || m.rfind("obj_info", 0) == 0;
  EXPECT_TRUE(obj_info);
}

TEST(SharedModels, BothPlatonicFlavoursAgree) {
  FOG_REQUIRE_SHARED_DATA("models/platonic_shelf_ascii.ply");
  auto a = load_model(test::shared_data_dir() / "models/platonic_shelf_ascii.ply");
  auto b = load_model(test::shared_data_dir() / "models/platonic_shelf_big_endian.ply");
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->positions.size(), b->positions.size());
  for (size_t i = 0; i < a->positions.size(); ++i) EXPECT_NEAR(a->positions[i], b->positions[i], 1e-4) << i;
  EXPECT_EQ(a->indices, b->indices);
}

TEST(SharedModels, TruncatedRealFilesFailWithOffsets) {
  FOG_REQUIRE_SHARED_DATA("models/office1_kinect.pcd");
  for (const char* f : {"office1_kinect.pcd", "lidar_scan_cloudcompare.ply", "bunny_zipper_ascii.ply"}) {
    auto bytes = read_file(test::shared_data_dir() / "models" / f);
    ASSERT_TRUE(bytes.ok());
    std::string cut = bytes->substr(0, bytes->size() * 2 / 3);
    std::string name = std::string(f) + ".truncated";
    auto r = std::string(f).ends_with(".pcd") ? parse_pcd(cut, name) : parse_ply(cut, name);
    ASSERT_FALSE(r.ok()) << f;
    EXPECT_NE(r.error().message.find(name), std::string::npos) << r.error().message;
  }
}

}  // namespace
}  // namespace fog::scenes
