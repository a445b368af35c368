#include <gtest/gtest.h>

#include "fog/scenes/default_content.hpp"
#include "fog/scenes/installation.hpp"
#include "fog/scenes/loaders.hpp"
#include "fog/scenes/scene.hpp"
#include "fog/test/support.hpp"

namespace fog::scenes {
namespace {

TEST(DefaultContent, GeneratesALoadableTwoSidedInstallation) {
  test::TempDir dir;
  DefaultContentOptions small;
  small.room_points = 20000;
  ASSERT_TRUE(generate_default_content(dir.path(), test::source_dir() / "scenes/default", small).ok());
  auto inst = load_installation(dir / "installation.json");
  ASSERT_TRUE(inst.ok()) << inst.error().message;
  EXPECT_DOUBLE_EQ(inst->screen_width_m, 2.0);
  EXPECT_DOUBLE_EQ(inst->screen_height_m, 1.5);
  ASSERT_NE(inst->first_output_for(Side::kFront), nullptr);
  ASSERT_NE(inst->first_output_for(Side::kBack), nullptr);
  auto scene = load_scene(inst->scene);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  ASSERT_EQ(scene->models.size(), 2u);
  auto room = load_model(scene->models[0].path);
  ASSERT_TRUE(room.ok()) << room.error().message;
  EXPECT_GT(room->point_count(), 19000u);
  EXPECT_TRUE(room->has_colors());
  // The room surrounds the film on both sides.
  EXPECT_LT(room->bounds.min[2], -4.f);
  EXPECT_GT(room->bounds.max[2], 4.f);
  auto sculpture = load_model(scene->models[1].path);
  ASSERT_TRUE(sculpture.ok()) << sculpture.error().message;
  EXPECT_GT(sculpture->triangle_count(), 10000u);
  ASSERT_EQ(sculpture->textures.size(), 1u);
  EXPECT_EQ(sculpture->textures[0].width, 256);
  EXPECT_TRUE(sculpture->warnings.empty());
}

TEST(DefaultContent, IsDeterministic) {
  DefaultContentOptions small;
  small.room_points = 5000;
  EXPECT_EQ(generate_room_cloud(small).positions, generate_room_cloud(small).positions);
}

}  // namespace
}  // namespace fog::scenes
