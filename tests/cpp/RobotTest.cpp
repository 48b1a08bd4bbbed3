#include "hybridmap/Robot.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hybridmap/Angles.hpp"

using hybridmap::InvalidArgument;
using hybridmap::kPi;
using hybridmap::Pose2D;
using hybridmap::Robot;
using hybridmap::StateArray;
using hybridmap::WorldRaster;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// 10 m x 10 m free room at 0.05 m / pixel.
WorldRaster empty_room() { return WorldRaster(StateArray::Zero(200, 200), 0.05, 0.05); }

// The same room with a one-pixel wall at x in [5.0, 5.05).
WorldRaster room_with_thin_wall() {
  StateArray a = StateArray::Zero(200, 200);
  a.col(100).setOnes();
  return WorldRaster(a, 0.05, 0.05);
}

}  // namespace

TEST(Robot, HasThePioneerDefaults) {
  const Robot robot;
  EXPECT_DOUBLE_EQ(robot.radius(), 0.25);
  EXPECT_DOUBLE_EQ(robot.v_max(), 0.5);
  EXPECT_DOUBLE_EQ(robot.w_max(), kPi / 2);
  EXPECT_EQ(robot.collisions(), 0);
  EXPECT_EQ(robot.path_length(), 0.0);
}

TEST(Robot, MovesStraightExactlyVTimesDt) {
  const WorldRaster world = empty_room();
  Robot robot(Pose2D{2.0, 3.0, 0.3});
  ASSERT_TRUE(robot.step(world, 0.4, 0.0, 0.1));
  EXPECT_NEAR(robot.pose().x, 2.0 + 0.04 * std::cos(0.3), 1e-15);
  EXPECT_NEAR(robot.pose().y, 3.0 + 0.04 * std::sin(0.3), 1e-15);
  EXPECT_DOUBLE_EQ(robot.pose().theta, 0.3);
  EXPECT_NEAR(robot.path_length(), 0.04, 1e-15);
  // Backwards too: path length counts distance, not displacement.
  ASSERT_TRUE(robot.step(world, -0.4, 0.0, 0.1));
  EXPECT_NEAR(robot.pose().x, 2.0, 1e-14);
  EXPECT_NEAR(robot.path_length(), 0.08, 1e-15);
}

TEST(Robot, FollowsTheExactArc) {
  const WorldRaster world = empty_room();
  Robot robot(Pose2D{5.0, 5.0, 0.0});
  const double v = 0.3, w = 0.6, dt = 1.0;  // turning radius 0.5 m, centre (5, 5.5)
  ASSERT_TRUE(robot.step(world, v, w, dt));
  EXPECT_NEAR(robot.pose().x, 5.0 + 0.5 * std::sin(0.6), 1e-12);
  EXPECT_NEAR(robot.pose().y, 5.5 - 0.5 * std::cos(0.6), 1e-12);
  EXPECT_NEAR(robot.pose().theta, 0.6, 1e-12);
  EXPECT_NEAR(std::hypot(robot.pose().x - 5.0, robot.pose().y - 5.5), 0.5, 1e-12);
  EXPECT_NEAR(robot.path_length(), 0.3, 1e-12);
}

TEST(Robot, ClampsTheCommandToItsLimits) {
  const WorldRaster world = empty_room();
  Robot robot(Pose2D{5.0, 5.0, 0.0});
  ASSERT_TRUE(robot.step(world, 3.0, 0.0, 0.1));
  EXPECT_NEAR(robot.pose().x, 5.05, 1e-12);
  ASSERT_TRUE(robot.step(world, 0.0, -10.0, 0.1));
  EXPECT_NEAR(robot.pose().theta, -kPi / 20, 1e-12);
  EXPECT_NEAR(robot.pose().x, 5.05, 1e-12);  // turning in place does not translate
}

TEST(Robot, HeadingStaysWrappedToMinusPiPi) {
  const WorldRaster world = empty_room();
  Robot robot(Pose2D{5.0, 5.0, 3.0});
  ASSERT_TRUE(robot.step(world, 0.0, 1.5, 1.0));
  EXPECT_NEAR(robot.pose().theta, 4.5 - 2 * kPi, 1e-12);
  robot.set_pose(Pose2D{1.0, 1.0, -7.0});
  EXPECT_NEAR(robot.pose().theta, -7.0 + 2 * kPi, 1e-12);
}

TEST(Robot, RefusesToMoveIntoAWallAndCountsACollision) {
  const WorldRaster world = room_with_thin_wall();
  // Disc edge 0.01 m short of the wall face at x = 5.0.
  Robot robot(Pose2D{4.74, 5.0, 0.0});
  const Pose2D before = robot.pose();
  EXPECT_FALSE(robot.step(world, 0.5, 0.0, 0.1));
  EXPECT_EQ(robot.pose().x, before.x);
  EXPECT_EQ(robot.pose().y, before.y);
  EXPECT_EQ(robot.pose().theta, before.theta);
  EXPECT_EQ(robot.collisions(), 1);
  EXPECT_EQ(robot.path_length(), 0.0);
  // Backing away is allowed and does not add collisions.
  EXPECT_TRUE(robot.step(world, -0.5, 0.0, 0.1));
  EXPECT_EQ(robot.collisions(), 1);
  EXPECT_EQ(robot.steps(), 2);
}

TEST(Robot, ALongStepNeverTunnelsThroughAThinWall) {
  const WorldRaster world = room_with_thin_wall();
  // 0.5 m/s for 1.4 s: the end pose (5.4, 5) would be free beyond the one-pixel wall.
  Robot robot(Pose2D{4.7, 5.0, 0.0});
  ASSERT_TRUE(world.disc_free(4.7 + 0.7, 5.0, 0.25));
  EXPECT_FALSE(robot.step(world, 0.5, 0.0, 1.4));
  EXPECT_DOUBLE_EQ(robot.pose().x, 4.7);
  EXPECT_EQ(robot.collisions(), 1);
}

TEST(Robot, StepsOfFiveCentimetresApproachAWallWithoutEverOverlappingIt) {
  const WorldRaster world = room_with_thin_wall();
  Robot robot(Pose2D{3.0, 5.0, 0.0});
  for (int k = 0; k < 100; ++k) {
    robot.step(world, 0.5, 0.0, 0.1);
    ASSERT_FALSE(robot.in_collision(world));
  }
  EXPECT_LT(robot.pose().x, 4.75 + 1e-12);
  EXPECT_GT(robot.pose().x, 4.70 - 1e-12);
  EXPECT_GT(robot.collisions(), 0);
}

TEST(Robot, RejectsNonFiniteInputsNamingTheValue) {
  const WorldRaster world = empty_room();
  EXPECT_THROW(Robot(Pose2D{kNaN, 0.0, 0.0}), InvalidArgument);
  EXPECT_THROW(Robot(Pose2D{}, 0.0), InvalidArgument);
  EXPECT_THROW(Robot(Pose2D{}, 0.25, -1.0), InvalidArgument);
  EXPECT_THROW(Robot(Pose2D{}, 0.25, 0.5, kNaN), InvalidArgument);
  Robot robot(Pose2D{5.0, 5.0, 0.0});
  EXPECT_THROW(robot.set_pose(Pose2D{1.0, 1.0, kNaN}), InvalidArgument);
  EXPECT_THROW(robot.step(world, kNaN, 0.0, 0.1), InvalidArgument);
  EXPECT_THROW(robot.step(world, 0.1, kNaN, 0.1), InvalidArgument);
  EXPECT_THROW(robot.step(world, 0.1, 0.0, 0.0), InvalidArgument);
  try {
    robot.step(world, 0.1, 0.0, -0.5);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("dt = -0.5"), std::string::npos) << e.what();
  }
  EXPECT_DOUBLE_EQ(robot.pose().x, 5.0);
}

TEST(Robot, ResetCountersClearsCollisionsAndDistance) {
  const WorldRaster world = room_with_thin_wall();
  Robot robot(Pose2D{4.5, 5.0, 0.0});
  robot.step(world, 0.5, 0.0, 0.1);
  robot.step(world, 0.5, 0.0, 0.1);
  EXPECT_GT(robot.collisions() + static_cast<int>(robot.path_length() > 0.0), 0);
  robot.reset_counters();
  EXPECT_EQ(robot.collisions(), 0);
  EXPECT_EQ(robot.path_length(), 0.0);
  EXPECT_EQ(robot.steps(), 0);
}
