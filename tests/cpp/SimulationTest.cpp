// Tests of the C++ step loop: one constructed situation per SimEvent, each asserting that the
// loop returns that event (and what holds when it does).
#include "hybridmap/Simulation.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "hybridmap/Angles.hpp"

using namespace hybridmap;

namespace {

constexpr double kDt = 0.1;
constexpr double kRes = 0.05;  // m per world pixel

// A 10 m x 10 m free room (the raster's outside is solid).
WorldRaster room() { return WorldRaster(StateArray::Zero(200, 200), kRes, kRes); }

// The same room with a closed square box of one-pixel walls whose free inside spans
// [4.7, 5.3) m on both axes: a robot of radius 0.25 m at (5, 5) fits but cannot leave.
WorldRaster room_with_box() {
  StateArray a = StateArray::Zero(200, 200);
  a.block(93, 93, 14, 1).setOnes();
  a.block(93, 106, 14, 1).setOnes();
  a.block(93, 93, 1, 14).setOnes();
  a.block(106, 93, 1, 14).setOnes();
  return WorldRaster(a, kRes, kRes);
}

LaserSimulator laser(double fov = kPi, int beams = 181) {
  LaserParams p;
  p.fov = fov;
  p.n_beams = beams;
  p.noise_sigma = 0.0;
  return LaserSimulator(p);
}

Simulation make_sim(const WorldRaster& world, Pose2D start, double v_max = 0.5, const LaserSimulator& l = laser()) {
  return Simulation(world, l, Robot(start, 0.25, v_max), VfhPlus(), kDt);
}

// Follow parameters with every event but the one under test pushed out of reach.
FollowParams quiet() {
  FollowParams f;
  f.replan_period = 0.0;
  f.stuck_time = 1e6;
  f.goal_timeout = 1e6;
  return f;
}

std::vector<double> straight_path(double x0, double y0, double x1, double y1, int points = 20) {
  std::vector<double> xy;
  for (int i = 0; i <= points; ++i) {
    const double t = static_cast<double>(i) / points;
    xy.push_back(x0 + t * (x1 - x0));
    xy.push_back(y0 + t * (y1 - y0));
  }
  return xy;
}

}  // namespace

TEST(Simulation, IdleWithoutPathOrCommandAndTakesNoStep) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{2.0, 2.0, 0.0});
  EXPECT_EQ(sim.run(10), SimEvent::Idle);
  EXPECT_EQ(sim.steps(), 0);
  EXPECT_EQ(sim.scans(), 1);  // the pose was sensed once before deciding there is nothing to do
  sim.set_path(straight_path(2.0, 2.0, 3.0, 2.0), quiet());
  sim.clear_path();
  EXPECT_EQ(sim.run(10), SimEvent::Idle);
  EXPECT_EQ(sim.steps(), 0);
}

TEST(Simulation, StepLimitAfterExactlyTheStepsAskedFor) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{2.0, 2.0, 0.0});
  sim.set_command(0.0, 0.2, 100.0);
  EXPECT_EQ(sim.run(0), SimEvent::StepLimit);
  EXPECT_EQ(sim.steps(), 0);
  EXPECT_EQ(sim.run(5), SimEvent::StepLimit);
  EXPECT_EQ(sim.steps(), 5);
  EXPECT_NEAR(sim.time(), 5 * kDt, 1e-12);
  EXPECT_EQ(sim.trajectory().size(), 3u * 6u);  // the initial pose and one per step
  EXPECT_EQ(sim.scans(), 5);                    // one scan per pose driven from
}

TEST(Simulation, CommandDoneOnceTheDurationHasRun) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{2.0, 2.0, 0.0});
  sim.set_command(0.2, 0.0, 0.5);
  EXPECT_EQ(sim.run(1000), SimEvent::CommandDone);
  EXPECT_GE(sim.time(), 0.5 - 1e-9);
  EXPECT_LT(sim.time(), 0.5 + kDt + 1e-9);
  EXPECT_NEAR(sim.robot().pose().x, 2.0 + 0.2 * sim.time(), 1e-9);
  EXPECT_EQ(sim.run(10), SimEvent::Idle);  // the command is gone
}

TEST(Simulation, GridChangedForTheStartGridAndOnEnteringTheNext) {
  const WorldRaster world = room();
  SuperGrid sg(49, 0.07);
  Window window(Window::min_side(4.0, 0.07), 0.07);
  Simulation sim = make_sim(world, Pose2D{3.2, 1.5, 0.0});  // grid (0, 0) ends at x = 49 * 0.07 = 3.43 m
  sim.attach_supergrid(&sg, &window);
  EXPECT_EQ(sim.run(100), SimEvent::GridChanged);
  EXPECT_EQ(sim.current_key(), (GridKey{0, 0}));
  EXPECT_GT(sg.grid_count(), 0u);  // the first scan reached the map
  sim.set_command(0.5, 0.0, 5.0);
  EXPECT_EQ(sim.run(100), SimEvent::GridChanged);
  EXPECT_EQ(sim.current_key(), (GridKey{1, 0}));
  EXPECT_GE(sim.robot().pose().x, 49 * 0.07);
  EXPECT_LT(sim.robot().pose().x - 0.5 * kDt, 49 * 0.07);  // raised on the first step past the edge
}

TEST(Simulation, ArrivedWithinTheGoalTolerance) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{1.0, 2.0, 0.0});
  sim.set_path(straight_path(1.0, 2.0, 3.0, 2.0), quiet());
  EXPECT_EQ(sim.run(1000), SimEvent::Arrived);
  const Pose2D p = sim.robot().pose();
  EXPECT_LT(std::hypot(p.x - 3.0, p.y - 2.0), quiet().goal_tolerance);
  EXPECT_EQ(sim.robot().collisions(), 0);
}

TEST(Simulation, ReplanDueOncePerPathAfterThePeriod) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{1.0, 2.0, 0.0});
  FollowParams f = quiet();
  f.replan_period = 0.5;
  sim.set_path(straight_path(1.0, 2.0, 8.0, 2.0), f);
  EXPECT_EQ(sim.run(1000), SimEvent::ReplanDue);
  EXPECT_GE(sim.time(), 0.5 - 1e-9);
  EXPECT_LT(sim.time(), 0.5 + kDt + 1e-9);
  EXPECT_EQ(sim.run(1000), SimEvent::Arrived);  // raised once, not again on the same path
}

TEST(Simulation, TimeoutWhenTheGoalBudgetIsSpent) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{1.0, 2.0, 0.0});
  FollowParams f = quiet();
  f.goal_timeout = 1.0;
  sim.set_path(straight_path(1.0, 2.0, 8.0, 2.0), f);
  EXPECT_EQ(sim.run(1000), SimEvent::Timeout);
  EXPECT_GT(sim.time(), 1.0);
  EXPECT_LT(sim.time(), 1.0 + kDt + 1e-9);
  // keep_progress carries the budget over: a replanned path to the same goal times out at once.
  sim.set_path(straight_path(sim.robot().pose().x, 2.0, 8.0, 2.0), f, true);
  EXPECT_EQ(sim.run(1000), SimEvent::Timeout);
}

TEST(Simulation, NoProgressWhenTheRobotGainsLessThanATenthOfAMetre) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{1.0, 2.0, 0.0}, 0.01);  // 1 cm/s: 0.1 m takes 10 s
  FollowParams f = quiet();
  f.stuck_time = 2.0;
  sim.set_path(straight_path(1.0, 2.0, 8.0, 2.0), f);
  EXPECT_EQ(sim.run(1000), SimEvent::NoProgress);
  EXPECT_GT(sim.time(), 2.0);
  EXPECT_LT(sim.time(), 2.0 + 2 * kDt + 1e-9);
  EXPECT_EQ(sim.blocked_steps(), 0);  // the way is open; the robot is just too slow
}

TEST(Simulation, BlockedWhenVfhFindsNoOpeningForHalfTheStuckTime) {
  const WorldRaster world = room_with_box();
  // A full-circle laser sees the box on every side, nearer than r + s = 0.35 m.
  const LaserSimulator ring = laser(2.0 * kPi, 361);
  Simulation sim = make_sim(world, Pose2D{5.0, 5.0, 0.0}, 0.5, ring);
  FollowParams f = quiet();
  f.stuck_time = 1.0;
  sim.set_path(straight_path(5.0, 5.0, 8.0, 5.0), f);
  EXPECT_EQ(sim.run(1000), SimEvent::Blocked);
  EXPECT_GT(sim.blocked_steps() * kDt, 0.5 - 1e-9);
  EXPECT_LE(sim.time(), 0.5 + 2 * kDt + 1e-9);
  EXPECT_EQ(sim.robot().collisions(), 0);  // blocked means v = 0: the robot never hit the box
}

TEST(Simulation, WithLooksARobotWithNoOpeningLooksOnceBeforeItIsBlocked) {
  // The same closed box: the noisy scan shows no way, so the robot averages 10 scans first
  // (a way the noise hid would open); the averaged scan shows none either, and the loop
  // reports Blocked after half the stuck time, without looking again from the same pose.
  const WorldRaster world = room_with_box();
  const LaserSimulator ring = laser(2.0 * kPi, 361);
  Simulation sim = make_sim(world, Pose2D{5.0, 5.0, 0.0}, 0.5, ring);
  sim.set_look(LookParams{10, 0.1, 2.0});
  FollowParams f = quiet();
  f.stuck_time = 1.0;
  sim.set_path(straight_path(5.0, 5.0, 8.0, 5.0), f);
  EXPECT_EQ(sim.run(1000), SimEvent::Blocked);
  EXPECT_EQ(sim.looks(), 1);
  EXPECT_GE(sim.time(), 10 * kDt - 1e-9);  // it stood for the look first
  EXPECT_EQ(sim.robot().collisions(), 0);
}

TEST(Simulation, RecordsOnePoseAndOneRangeSetPerScan) {
  const WorldRaster world = room();
  DenseGrid dense(0.07);
  Simulation sim = make_sim(world, Pose2D{2.0, 2.0, 0.0});
  sim.attach_dense(&dense);
  sim.set_recording(true);
  sim.set_command(0.3, 0.1, 0.45);
  EXPECT_EQ(sim.run(100), SimEvent::CommandDone);
  EXPECT_EQ(sim.recorded_poses().size(), 3u * static_cast<std::size_t>(sim.scans()));
  EXPECT_EQ(sim.recorded_ranges().size(), 181u * static_cast<std::size_t>(sim.scans()));
  EXPECT_GT(dense.width(), 0);  // scans reached the dense grid
}

TEST(Simulation, RejectsBadArguments) {
  const WorldRaster world = room();
  EXPECT_THROW(Simulation(world, laser(), Robot(), VfhPlus(), 0.0), InvalidArgument);
  EXPECT_THROW(Simulation(world, laser(), Robot(), VfhPlus(), std::nan("")), InvalidArgument);
  Simulation sim = make_sim(world, Pose2D{2.0, 2.0, 0.0});
  EXPECT_THROW(sim.set_path({1.0}, quiet()), InvalidArgument);
  EXPECT_THROW(sim.set_path({1.0, std::nan("")}, quiet()), InvalidArgument);
  EXPECT_THROW(sim.set_command(0.1, 0.0, -1.0), InvalidArgument);
  EXPECT_THROW(sim.run(-1), InvalidArgument);
  EXPECT_THROW(sim.attach_supergrid(nullptr, nullptr), InvalidArgument);
  EXPECT_THROW(sim.attach_dense(nullptr), InvalidArgument);
}

namespace {

// A 6 m x 6 m room of 1 cm pixels split at y = 3 m by a 5 cm wall with one gap, `gap` wide,
// centred on x = 3 m.
WorldRaster wall_with_gap(double gap) {
  const double res = 0.01;
  StateArray a = StateArray::Zero(600, 600);
  const int half = static_cast<int>(std::lround(gap / res / 2.0));
  a.block(300, 0, 5, 300 - half).setOnes();
  a.block(300, 300 + half, 5, 300 - half).setOnes();
  return WorldRaster(a, res, res);
}

// VFH+ as the explorer drives it through narrow passages (sim.vfh_params): r + 2 cm in the
// histogram, crawl segments keeping r + 4 mm, near misses reported within 3 cm.
VfhParams narrow_vfh() {
  VfhParams p;
  p.robot_radius = 0.25;
  p.safety_distance = 0.02;
  p.segment_take = 0.2;
  p.near_miss = 0.03;
  return p;
}

// Drives from (x0, 2 m) straight up through the gap to (3, 4 m), with 1 cm of range noise.
struct GapRun {
  SimEvent event;
  Pose2D end;
  std::int64_t collisions, looks;
};
GapRun drive_through(double gap, int look_scans, double x0, std::uint64_t seed, double stuck_time = 20.0) {
  const WorldRaster world = wall_with_gap(gap);
  LaserParams lp;
  lp.noise_sigma = 0.01;
  lp.seed = seed;
  Simulation sim(world, LaserSimulator(lp), Robot(Pose2D{x0, 2.0, kPi / 2}, 0.25, 0.5), VfhPlus(narrow_vfh()), kDt);
  if (look_scans > 0) sim.set_look(LookParams{look_scans, 0.1, 2.0});
  FollowParams f = quiet();
  f.stuck_time = stuck_time;
  sim.set_path(straight_path(x0, 2.0, 3.0, 4.0), f);
  const SimEvent e = sim.run(3000);
  return {e, sim.robot().pose(), sim.robot().collisions(), sim.looks()};
}

}  // namespace

TEST(Simulation, LooksLetTheRobotThroughAGapWithMillimetresToSpare) {
  // 0.516 m: 8 mm to spare each side of the disc, 4 mm beyond the crawl clearance; the laser's
  // 1 cm of noise shuts it, 25 scans averaged from one pose (2 mm) open it.
  int through_with = 0, through_without = 0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const GapRun with = drive_through(0.516, 25, 3.0, seed);
    EXPECT_EQ(with.collisions, 0);
    EXPECT_GT(with.looks, 0);
    through_with += with.event == SimEvent::Arrived ? 1 : 0;
    const GapRun without = drive_through(0.516, 0, 3.0, seed);
    EXPECT_EQ(without.collisions, 0);
    through_without += without.event == SimEvent::Arrived ? 1 : 0;
  }
  EXPECT_EQ(through_with, 3);
  EXPECT_EQ(through_without, 0);
}

TEST(Simulation, ANearMissedSegmentIsCentredOnTheGap) {
  // The path runs 2 cm beside the gap's centre (as a path on 7 cm cells does): the segment to
  // it misses the 8 mm the disc has; moved sideways, it passes.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const GapRun run = drive_through(0.516, 25, 3.02, seed);
    EXPECT_EQ(run.event, SimEvent::Arrived) << "seed " << seed;
    EXPECT_EQ(run.collisions, 0);
  }
}

TEST(Simulation, ALookLongerThanTheStuckTimeIsNotALackOfProgress) {
  // 100 scans at 10 Hz stand the robot 10 s, longer than its 4 s stuck time: the progress
  // clock stands still with it, so the path is followed through the gap, not given up.
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const GapRun run = drive_through(0.516, 100, 3.0, seed, 4.0);
    EXPECT_GT(run.looks, 0) << "seed " << seed;
    EXPECT_EQ(run.event, SimEvent::Arrived) << "seed " << seed;
    EXPECT_EQ(run.collisions, 0);
  }
}

TEST(Simulation, SetLookRefusesBadParameters) {
  const WorldRaster world = room();
  Simulation sim = make_sim(world, Pose2D{1.0, 1.0, 0.0});
  EXPECT_THROW(sim.set_look(LookParams{-1, 0.1, 2.0}), InvalidArgument);
  EXPECT_THROW(sim.set_look(LookParams{25, 0.0, 2.0}), InvalidArgument);
  EXPECT_THROW(sim.set_look(LookParams{25, 0.1, std::nan("")}), InvalidArgument);
}
