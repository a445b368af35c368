// Interaction: picking through the film from either side, drags that turn the model the right
// way from the front and from the back, two-finger scale/move, taps on fog, keys, idle reset.
#include <gtest/gtest.h>

#include <cmath>

#include "fog/viewer/interaction.hpp"

namespace fog::viewer {
namespace {

InteractiveModel box(const std::string& name, const Vec3& centre, double half) {
  InteractiveModel m;
  m.name = name;
  m.model_to_screen = Eigen::Translation3d(centre) * Eigen::Affine3d::Identity();
  m.bounds_min = Vec3::Constant(-half);
  m.bounds_max = Vec3::Constant(half);
  return m;
}

// A room around the viewer (index 0) and a sculpture straddling the film (index 1).
std::vector<InteractiveModel> exhibit() {
  return {box("room", Vec3::Zero(), 4.0), box("sculpture", {0, 0.05, 0}, 0.3)};
}

Time at(double s) { return time_from_seconds(100.0 + s); }

TouchInput touch(TouchPhase phase, uint32_t id, Vec2 p, Side side, double t) {
  return TouchInput{phase, id, p, side, at(t)};
}

const Vec3 kFrontEye{0, 0.1, 2.0};
const Vec3 kBackEye{0, 0.1, -2.0};

// Where the point of the sculpture's surface that faced a viewer on `side` went.
Vec3 facing_point(const Interaction& in, Side side) {
  const double s = side == Side::kFront ? 1 : -1;
  return in.model_to_screen(1) * Vec3(0, 0, s * 0.3);
}

TEST(Interaction, PicksTheModelUnderTheFingerButNeverTheRoomAroundTheViewer) {
  Interaction in;
  in.set_models(exhibit());
  EXPECT_EQ(in.pick(kFrontEye, {0.0, 0.05}), std::optional<size_t>(1));
  EXPECT_EQ(in.pick(kBackEye, {0.1, 0.0}), std::optional<size_t>(1));
  EXPECT_EQ(in.pick(kFrontEye, {0.9, 0.6}), std::nullopt);  // fog: only the room is there
}

TEST(Interaction, PicksAlongTheRayFromTheTouchingSidesEye) {
  Interaction in;
  in.set_models({box("behind", {0.5, 0.0, -0.5}, 0.1)});
  // From the back eye the ray through (0.667, 0) on the film reaches (0.5, 0, -0.5).
  EXPECT_EQ(in.pick(kBackEye, {2.0 / 3.0, 0.0}), std::optional<size_t>(0));
  // From the front the same film point leads past it.
  EXPECT_EQ(in.pick(kFrontEye, {2.0 / 3.0, 0.0}), std::nullopt);
}

TEST(Interaction, DragFromTheFrontTurnsTheFacingSurfaceWithTheFinger) {
  Interaction in;
  in.set_models(exhibit());
  const Vec3 before = facing_point(in, Side::kFront);
  in.touch(touch(TouchPhase::kDown, 1, {0.0, 0.05}, Side::kFront, 0.0), kFrontEye);
  in.touch(touch(TouchPhase::kMove, 1, {0.03, 0.05}, Side::kFront, 0.1), kFrontEye);
  in.touch(touch(TouchPhase::kMove, 1, {0.06, 0.05}, Side::kFront, 0.2), kFrontEye);
  const Vec3 right = facing_point(in, Side::kFront);
  EXPECT_GT(right.x() - before.x(), 0.02);
  EXPECT_NEAR(right.y(), before.y(), 1e-9);
  in.touch(touch(TouchPhase::kMove, 1, {0.06, 0.11}, Side::kFront, 0.3), kFrontEye);
  EXPECT_GT(facing_point(in, Side::kFront).y() - right.y(), 0.02);
  EXPECT_TRUE(in.moved());
  // The centre stays where it was: a drag turns, it does not move.
  EXPECT_LT((in.model_to_screen(1).translation() - Vec3(0, 0.05, 0)).norm(), 1e-9);
}

TEST(Interaction, DragFromTheBackTurnsTheFacingSurfaceWithTheFinger) {
  Interaction in;
  in.set_models(exhibit());
  const Vec3 before = facing_point(in, Side::kBack);
  // The back viewer's right is -x in S; touch positions are in S.
  in.touch(touch(TouchPhase::kDown, 7, {0.0, 0.05}, Side::kBack, 0.0), kBackEye);
  for (int i = 1; i <= 5; ++i) {
    in.touch(touch(TouchPhase::kMove, 7, {-0.01 * i, 0.05}, Side::kBack, 0.05 * i), kBackEye);
  }
  const Vec3 after = facing_point(in, Side::kBack);
  EXPECT_LT(after.x() - before.x(), -0.03);  // followed the finger towards -x
  // Gain 1 / radius: the facing surface moves about as far as the finger.
  EXPECT_NEAR(after.x() - before.x(), -0.05, 0.02);
  // Dragging up from the back lifts the back-facing surface too.
  in.touch(touch(TouchPhase::kMove, 7, {-0.05, 0.10}, Side::kBack, 0.4), kBackEye);
  EXPECT_GT(facing_point(in, Side::kBack).y() - after.y(), 0.02);
}

TEST(Interaction, TwoFingersScaleAndMoveTheModel) {
  Interaction in;
  in.set_models(exhibit());
  in.touch(touch(TouchPhase::kDown, 1, {-0.1, 0.05}, Side::kFront, 0.0), kFrontEye);
  in.touch(touch(TouchPhase::kDown, 2, {0.1, 0.05}, Side::kFront, 0.05), kFrontEye);
  EXPECT_EQ(in.live_touches(), 2);
  in.touch(touch(TouchPhase::kMove, 2, {0.3, 0.05}, Side::kFront, 0.2), kFrontEye);
  const Eigen::Affine3d m = in.model_to_screen(1);
  EXPECT_NEAR(m.linear().col(0).norm(), 2.0, 1e-9);  // finger distance 0.2 -> 0.4
  EXPECT_NEAR(m.translation().x(), 0.1, 1e-9);       // midpoint moved by +0.1
  EXPECT_NEAR(m.translation().y(), 0.05, 1e-9);
  // A second finger on empty fog joins the held model as well.
  Interaction fog;
  fog.set_models(exhibit());
  fog.touch(touch(TouchPhase::kDown, 1, {0.0, 0.05}, Side::kFront, 0.0), kFrontEye);
  fog.touch(touch(TouchPhase::kDown, 2, {0.8, 0.05}, Side::kFront, 0.05), kFrontEye);
  fog.touch(touch(TouchPhase::kMove, 2, {0.4, 0.05}, Side::kFront, 0.2), kFrontEye);
  EXPECT_NEAR(fog.model_to_screen(1).linear().col(0).norm(), 0.5, 1e-9);
  // Scale stays within the limits.
  fog.touch(touch(TouchPhase::kMove, 2, {0.001, 0.05}, Side::kFront, 0.3), kFrontEye);
  EXPECT_GE(fog.model_to_screen(1).linear().col(0).norm(), fog.options().min_scale - 1e-12);
}

TEST(Interaction, TapOnEmptyFogAsksForTheNextSceneOnlyWhenThereAreSeveral) {
  Interaction one;
  one.set_models(exhibit(), 1);
  one.touch(touch(TouchPhase::kDown, 1, {0.9, 0.6}, Side::kFront, 0.0), kFrontEye);
  one.touch(touch(TouchPhase::kUp, 1, {0.9, 0.6}, Side::kFront, 0.1), kFrontEye);
  EXPECT_EQ(one.take_scene_steps(), 0);
  EXPECT_EQ(one.stats().taps_on_fog, 1u);

  Interaction three;
  three.set_models(exhibit(), 3);
  three.touch(touch(TouchPhase::kDown, 1, {0.9, 0.6}, Side::kFront, 0.0), kFrontEye);
  three.touch(touch(TouchPhase::kUp, 1, {0.91, 0.6}, Side::kFront, 0.1), kFrontEye);
  EXPECT_EQ(three.take_scene_steps(), 1);
  EXPECT_EQ(three.take_scene_steps(), 0);
  // A long press, a swipe and a tap on the model are no taps on fog.
  three.touch(touch(TouchPhase::kDown, 2, {0.9, 0.6}, Side::kFront, 1.0), kFrontEye);
  three.touch(touch(TouchPhase::kUp, 2, {0.9, 0.6}, Side::kFront, 2.0), kFrontEye);
  three.touch(touch(TouchPhase::kDown, 3, {0.9, 0.6}, Side::kFront, 3.0), kFrontEye);
  three.touch(touch(TouchPhase::kMove, 3, {0.7, 0.6}, Side::kFront, 3.1), kFrontEye);
  three.touch(touch(TouchPhase::kUp, 3, {0.7, 0.6}, Side::kFront, 3.2), kFrontEye);
  three.touch(touch(TouchPhase::kDown, 4, {0.0, 0.05}, Side::kBack, 4.0), kBackEye);
  three.touch(touch(TouchPhase::kUp, 4, {0.0, 0.05}, Side::kBack, 4.1), kBackEye);
  EXPECT_EQ(three.take_scene_steps(), 0);
  // Tab does the same as a tap on fog.
  three.key(KeyAction::kNextScene, Side::kFront, at(5.0));
  EXPECT_EQ(three.take_scene_steps(), 1);
}

TEST(Interaction, ArrowKeysTurnTheModelAsSeenByTheViewerOnEitherSide) {
  Interaction in;
  in.set_models(exhibit());
  ASSERT_EQ(in.active_model(), std::optional<size_t>(1));  // the smallest model, not the room
  const Vec3 front0 = facing_point(in, Side::kFront);
  in.key(KeyAction::kRotateRight, Side::kFront, at(0));
  EXPECT_GT(facing_point(in, Side::kFront).x(), front0.x() + 0.01);

  in.key(KeyAction::kReset, Side::kFront, at(1));
  EXPECT_FALSE(in.moved());
  const Vec3 back0 = facing_point(in, Side::kBack);
  in.key(KeyAction::kRotateRight, Side::kBack, at(2));
  EXPECT_LT(facing_point(in, Side::kBack).x(), back0.x() - 0.01);  // the back viewer's right is -x
  in.key(KeyAction::kReset, Side::kBack, at(3));
  in.key(KeyAction::kRotateUp, Side::kBack, at(4));
  EXPECT_GT(facing_point(in, Side::kBack).y(), back0.y() + 0.01);

  in.key(KeyAction::kReset, Side::kFront, at(5));
  in.key(KeyAction::kScaleUp, Side::kFront, at(6));
  EXPECT_NEAR(in.model_to_screen(1).linear().col(0).norm(), 1.1, 1e-9);
  in.key(KeyAction::kScaleDown, Side::kFront, at(7));
  EXPECT_NEAR(in.model_to_screen(1).linear().col(0).norm(), 1.0, 1e-9);

  EXPECT_FALSE(in.hud_visible());
  in.key(KeyAction::kToggleHud, Side::kFront, at(8));
  EXPECT_TRUE(in.hud_visible());
  EXPECT_FALSE(in.quit_requested());
  in.key(KeyAction::kQuit, Side::kFront, at(9));
  EXPECT_TRUE(in.quit_requested());
}

TEST(Interaction, EasesBackToTheInitialPoseAfterTheIdleTime) {
  InteractionOptions o;
  o.idle_reset_s = 10;
  o.reset_ease_s = 2;
  Interaction in(o);
  in.set_models(exhibit());
  in.touch(touch(TouchPhase::kDown, 1, {0.0, 0.05}, Side::kFront, 0.0), kFrontEye);
  in.touch(touch(TouchPhase::kMove, 1, {0.2, 0.05}, Side::kFront, 0.5), kFrontEye);
  // Still held: no reset however long the finger stays.
  in.update(at(30));
  EXPECT_EQ(in.stats().idle_resets, 0u);
  in.touch(touch(TouchPhase::kUp, 1, {0.2, 0.05}, Side::kFront, 31.0), kFrontEye);
  const Vec3 turned = facing_point(in, Side::kFront);
  in.update(at(40.9));
  EXPECT_EQ(in.stats().idle_resets, 0u);
  in.update(at(41.0));
  EXPECT_EQ(in.stats().idle_resets, 1u);
  in.update(at(42.0));  // half way: somewhere between, no jump
  const Vec3 half = facing_point(in, Side::kFront);
  EXPECT_GT(half.x(), 1e-3);
  EXPECT_LT(half.x(), turned.x());
  // A touch now keeps the half-way pose (no jump either way).
  in.touch(touch(TouchPhase::kDown, 2, {0.9, 0.6}, Side::kFront, 42.0), kFrontEye);
  EXPECT_LT((facing_point(in, Side::kFront) - half).norm(), 1e-9);
  in.touch(touch(TouchPhase::kUp, 2, {0.9, 0.6}, Side::kFront, 42.1), kFrontEye);
  in.update(at(52.1));
  in.update(at(54.2));
  EXPECT_FALSE(in.moved());
  EXPECT_LT((facing_point(in, Side::kFront) - Vec3(0, 0.05, 0.3)).norm(), 1e-9);
  EXPECT_EQ(in.stats().idle_resets, 2u);
}

TEST(Interaction, ANewSceneForgetsPosesAndTouches) {
  Interaction in;
  in.set_models(exhibit());
  in.touch(touch(TouchPhase::kDown, 1, {0.0, 0.05}, Side::kFront, 0.0), kFrontEye);
  in.touch(touch(TouchPhase::kMove, 1, {0.1, 0.05}, Side::kFront, 0.1), kFrontEye);
  in.set_models(exhibit(), 2);
  EXPECT_FALSE(in.moved());
  EXPECT_EQ(in.live_touches(), 0);
  // Moves and the up of the finger from before the change are ignored.
  in.touch(touch(TouchPhase::kMove, 1, {0.2, 0.05}, Side::kFront, 0.2), kFrontEye);
  in.touch(touch(TouchPhase::kUp, 1, {0.2, 0.05}, Side::kFront, 0.25), kFrontEye);
  EXPECT_FALSE(in.moved());
  EXPECT_EQ(in.take_scene_steps(), 0);
}

}  // namespace
}  // namespace fog::viewer
