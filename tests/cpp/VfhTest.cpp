// VFH+: histogram construction from a scan, and closed-loop behaviour in small worlds made of
// segments (an analytic 180-degree laser and a unicycle integrated in the test).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "hybridmap/ScanIntegration.hpp"
#include "hybridmap/Vfh.hpp"

using hybridmap::InvalidArgument;
using hybridmap::Pose2D;
using hybridmap::ScanView;
using hybridmap::VfhCommand;
using hybridmap::VfhParams;
using hybridmap::VfhPlus;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMaxRange = 4.0;
constexpr double kDt = 0.1;

double deg(double d) { return d * kPi / 180.0; }
double wrap(double a) { return std::atan2(std::sin(a), std::cos(a)); }

struct Segment {
  double x0, y0, x1, y1;
};

/// Distance along the ray (ox, oy) + t (dx, dy), |d| = 1, to the segment; +inf if missed.
double ray_segment(double ox, double oy, double dx, double dy, const Segment& s) {
  const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
  const double den = dx * ey - dy * ex;
  if (std::abs(den) < 1e-12) return kInf;
  const double wx = s.x0 - ox, wy = s.y0 - oy;
  const double t = (wx * ey - wy * ex) / den;
  const double u = (wx * dy - wy * dx) / den;
  return (t >= 0.0 && u >= 0.0 && u <= 1.0) ? t : kInf;
}

double point_segment_distance(double px, double py, const Segment& s) {
  const double ex = s.x1 - s.x0, ey = s.y1 - s.y0;
  const double len2 = ex * ex + ey * ey;
  double u = len2 > 0.0 ? ((px - s.x0) * ex + (py - s.y0) * ey) / len2 : 0.0;
  u = std::clamp(u, 0.0, 1.0);
  return std::hypot(px - (s.x0 + u * ex), py - (s.y0 + u * ey));
}

double clearance(double x, double y, const std::vector<Segment>& world) {
  double d = kInf;
  for (const Segment& s : world) d = std::min(d, point_segment_distance(x, y, s));
  return d;
}

/// SICK-like scan: 181 beams over [-90, 90] degrees; no return reads max range.
struct Scan {
  std::vector<double> ranges, angles;
};
Scan cast_scan(const Pose2D& p, const std::vector<Segment>& world) {
  Scan s;
  for (int i = 0; i <= 180; ++i) {
    const double rel = deg(i - 90.0);
    const double dx = std::cos(p.theta + rel), dy = std::sin(p.theta + rel);
    double r = kMaxRange;
    for (const Segment& seg : world) r = std::min(r, ray_segment(p.x, p.y, dx, dy, seg));
    s.angles.push_back(rel);
    s.ranges.push_back(r);
  }
  return s;
}

/// A scan with every beam at max range except the ones listed (relative angle in degrees).
Scan sparse_scan(const std::vector<std::pair<int, double>>& hits) {
  Scan s;
  for (int i = 0; i <= 180; ++i) {
    s.angles.push_back(deg(i - 90.0));
    s.ranges.push_back(kMaxRange);
  }
  for (const auto& h : hits) s.ranges[static_cast<std::size_t>(h.first + 90)] = h.second;
  return s;
}

/// Unicycle step integrated exactly along the arc.
Pose2D integrate(const Pose2D& p, double v, double w, double dt) {
  Pose2D q = p;
  if (std::abs(w) < 1e-9) {
    q.x += v * dt * std::cos(p.theta);
    q.y += v * dt * std::sin(p.theta);
  } else {
    q.x += v / w * (std::sin(p.theta + w * dt) - std::sin(p.theta));
    q.y -= v / w * (std::cos(p.theta + w * dt) - std::cos(p.theta));
  }
  q.theta = wrap(p.theta + w * dt);
  return q;
}

struct SimRun {
  std::vector<Pose2D> poses;  // pose after every step (and the start)
  double min_clearance = kInf;
  int blocked_steps = 0;
  int narrow_steps = 0;  // steps moving straight at the target although its sector is blocked
};

/// Closed loop: scan, VFH+, integrate; clearance checked at 10 points per step. `target` gives
/// the target for the pose of each step.
template <class Target>
SimRun simulate_towards(VfhPlus& vfh, Pose2D pose, Target target, const std::vector<Segment>& world, int steps) {
  SimRun run;
  run.poses.push_back(pose);
  run.min_clearance = clearance(pose.x, pose.y, world);
  for (int i = 0; i < steps; ++i) {
    const Scan s = cast_scan(pose, world);
    const auto [tx, ty] = target(pose);
    const VfhCommand c = vfh.compute(pose, s.ranges, s.angles, kMaxRange, tx, ty);
    EXPECT_GE(c.v, 0.0);
    EXPECT_LE(c.v, vfh.params().v_max + 1e-12);
    EXPECT_LE(std::abs(c.w), vfh.params().w_max + 1e-12);
    run.blocked_steps += c.blocked ? 1 : 0;
    const double target_dir = std::atan2(ty - pose.y, tx - pose.x);
    if (vfh.masked_histogram()[static_cast<std::size_t>(vfh.sector_of(target_dir))] != 0 && c.v > 0.0 &&
        std::abs(wrap(c.direction - target_dir)) < 1e-12) {
      // Moving towards the target although the histogram blocks its direction: the clear segment.
      ++run.narrow_steps;
      EXPECT_LE(c.v, vfh.params().narrow_speed + 1e-12);
    }
    for (int j = 1; j <= 10; ++j) {
      const Pose2D q = integrate(pose, c.v, c.w, kDt * j / 10.0);
      run.min_clearance = std::min(run.min_clearance, clearance(q.x, q.y, world));
    }
    pose = integrate(pose, c.v, c.w, kDt);
    run.poses.push_back(pose);
  }
  return run;
}

/// Closed loop towards a fixed target.
SimRun simulate(VfhPlus& vfh, Pose2D pose, double tx, double ty, const std::vector<Segment>& world, int steps) {
  return simulate_towards(
      vfh, pose,
      [&](const Pose2D&) {
        return std::pair{tx, ty};
      },
      world, steps);
}

/// Closed loop after a carrot 0.6 m ahead along the line y = 0 (how the simulation follows a
/// planned path: the target is the path point a lookahead ahead of the robot).
SimRun follow_line(VfhPlus& vfh, Pose2D pose, const std::vector<Segment>& world, int steps) {
  return simulate_towards(
      vfh, pose,
      [](const Pose2D& p) {
        return std::pair{std::min(p.x + 0.6, 4.5), 0.0};
      },
      world, steps);
}

/// A wall along x = x0 .. x0 + thickness, spanning y in [y_lo, y_hi], as its four faces.
void add_block(std::vector<Segment>& w, double x0, double x1, double y0, double y1) {
  w.push_back({x0, y0, x0, y1});
  w.push_back({x1, y0, x1, y1});
  w.push_back({x0, y0, x1, y0});
  w.push_back({x0, y1, x1, y1});
}

/// A wall at x in [2, 2.1] from y = -30 to 30 (too long to go around in a test) with a gap of
/// `width` centred on y = 0.
std::vector<Segment> wall_with_gap(double width) {
  std::vector<Segment> w;
  add_block(w, 2.0, 2.1, width / 2.0, 30.0);
  add_block(w, 2.0, 2.1, -30.0, -width / 2.0);
  return w;
}

}  // namespace

TEST(Vfh, OpenSpaceHeadsStraightToTheTarget) {
  VfhPlus vfh;
  const Scan s = sparse_scan({});
  const VfhCommand ahead = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 5.0, 0.0);
  EXPECT_FALSE(ahead.blocked);
  EXPECT_NEAR(ahead.direction, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(ahead.v, vfh.params().v_max);
  EXPECT_DOUBLE_EQ(ahead.w, 0.0);
  EXPECT_EQ(ahead.obstacle_distance, kInf);

  vfh.reset();
  const double bearing = deg(30.0);
  const VfhCommand side =
      vfh.compute(Pose2D{1, 2, 0}, s.ranges, s.angles, kMaxRange, 1 + 5 * std::cos(bearing), 2 + 5 * std::sin(bearing));
  EXPECT_NEAR(side.direction, bearing, 1e-9);
  EXPECT_GT(side.v, 0.0);
  EXPECT_GT(side.w, 0.0);
}

TEST(Vfh, TargetBehindTurnsInPlace) {
  VfhPlus vfh;
  const Scan s = sparse_scan({});
  const VfhCommand c = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, -3.0, -0.5);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_DOUBLE_EQ(c.w, -vfh.params().w_max);  // target is behind, slightly to the right
}

TEST(Vfh, PointObstacleIsEnlargedByRobotRadiusPlusSafety) {
  VfhPlus vfh;
  // One return at 1 m straight ahead: gamma = asin(0.35 / 1) = 20.5 deg, magnitude a - b = 4.
  const Scan s = sparse_scan({{0, 1.0}});
  vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 5.0, 0.0);
  const auto& h = vfh.primary_histogram();
  ASSERT_EQ(vfh.sectors(), 72);
  for (int k = 0; k < 72; ++k) {
    const int offset = k <= 36 ? k : k - 72;  // sector centre = offset * 5 deg
    // A sector is hit when its interval [c - 2.5, c + 2.5] meets [-20.5, 20.5] deg.
    const bool hit = std::abs(offset) * 5.0 - 2.5 <= 20.487;
    EXPECT_DOUBLE_EQ(h[k], hit ? 4.0 : 0.0) << "sector " << k;
  }
  EXPECT_DOUBLE_EQ(vfh.params().b(), 1.0);
}

TEST(Vfh, HistogramsAreFixedInTheWorldFrame) {
  VfhPlus a, b;
  const Scan s0 = sparse_scan({{0, 1.2}});
  const Scan s1 = sparse_scan({{-40, 1.2}});
  a.compute(Pose2D{0, 0, 0}, s0.ranges, s0.angles, kMaxRange, 5.0, 0.0);
  b.compute(Pose2D{0, 0, deg(40)}, s1.ranges, s1.angles, kMaxRange, 5.0, 0.0);
  for (int k = 0; k < a.sectors(); ++k) EXPECT_NEAR(a.primary_histogram()[k], b.primary_histogram()[k], 1e-9);
}

TEST(Vfh, BeamsAtMaxRangeOrInvalidAreNoObstacle) {
  VfhPlus vfh;
  Scan s = sparse_scan({{0, kMaxRange}, {10, std::nan("")}, {20, kInf}, {30, 0.0}, {40, -1.0}});
  const VfhCommand c = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 5.0, 0.0);
  for (double h : vfh.primary_histogram()) EXPECT_EQ(h, 0.0);
  EXPECT_EQ(c.obstacle_distance, kInf);
  EXPECT_DOUBLE_EQ(c.v, vfh.params().v_max);
}

TEST(Vfh, BinaryHistogramHasHysteresis) {
  VfhPlus vfh;
  const Pose2D pose{0, 0, 0};
  const int ahead = vfh.sector_of(0.0);
  auto step = [&](double d) {
    const Scan s = sparse_scan({{0, d}});
    vfh.compute(pose, s.ranges, s.angles, kMaxRange, 5.0, 0.0);
    return vfh.binary_histogram()[ahead];
  };
  // m(d) = 5 - d^2: 3 lies between tau_low = 2 and tau_high = 4.
  const double mid = std::sqrt(2.0);
  EXPECT_EQ(step(mid), 0) << "a middling value keeps the initial free state";
  EXPECT_EQ(step(0.9), 1) << "above tau_high blocks";
  EXPECT_EQ(step(mid), 1) << "a middling value keeps the blocked state";
  EXPECT_EQ(step(1.9), 0) << "below tau_low frees";
  step(0.9);
  vfh.reset();
  EXPECT_EQ(step(mid), 0) << "reset forgets the previous binary histogram";
}

TEST(Vfh, TurningLimitsMaskDirectionsBeyondObstaclesOnTheTurningCircle) {
  // An obstacle at (0.5, -0.8) in the robot frame lies within r + r_{r+s} of the right
  // turning circle's centre (0, -r) for r = 1: turning right past it is impossible.
  const double x = 0.5, y = -0.8;
  const double d = std::hypot(x, y);
  const int rel_deg = static_cast<int>(std::lround(std::atan2(y, x) * 180.0 / kPi));
  const Scan s = sparse_scan({{rel_deg, d}});
  VfhParams car;
  car.min_turn_radius = 1.0;
  VfhPlus with_limit(car), in_place;
  with_limit.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 0.0, -5.0);
  in_place.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 0.0, -5.0);
  const int right_back = with_limit.sector_of(deg(-120));
  EXPECT_EQ(with_limit.binary_histogram()[right_back], 0);
  EXPECT_EQ(with_limit.masked_histogram()[right_back], 1);
  EXPECT_EQ(in_place.masked_histogram()[right_back], 0);
  // Directions on the free left side stay open.
  EXPECT_EQ(with_limit.masked_histogram()[with_limit.sector_of(deg(60))], 0);
}

TEST(Vfh, SurroundedRobotIsBlockedAndTurnsTowardTheTargetSide) {
  // A ring of points 0.3 m away (inside r_{r+s}) over the whole field of view.
  std::vector<std::pair<int, double>> ring;
  for (int a = -90; a <= 90; ++a) ring.push_back({a, 0.3});
  const Scan s = sparse_scan(ring);
  VfhPlus vfh;
  const VfhCommand left = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 1.0, 3.0);
  EXPECT_TRUE(left.blocked);
  EXPECT_EQ(left.v, 0.0);
  EXPECT_GT(left.w, 0.0);
  EXPECT_NEAR(left.obstacle_distance, 0.3, 1e-12);
  const VfhCommand right = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 1.0, -3.0);
  EXPECT_TRUE(right.blocked);
  EXPECT_LT(right.w, 0.0);
}

TEST(Vfh, SpeedFallsAsAnObstacleAheadGetsCloser) {
  VfhParams p;
  p.slow_distance = 4.0;
  double last = kInf;
  for (double d : {3.9, 3.5, 3.0, 2.5}) {  // all beyond the 2 m window: only the slow-down acts
    VfhPlus vfh(p);
    const Scan s = sparse_scan({{0, d}});
    const VfhCommand c = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 10.0, 0.0);
    EXPECT_NEAR(c.direction, 0.0, 1e-12);
    EXPECT_GT(c.v, 0.0);
    EXPECT_LT(c.v, last);
    last = c.v;
  }
}

TEST(Vfh, SpeedFallsNearTheTarget) {
  VfhPlus vfh;
  const Scan s = sparse_scan({});
  const VfhCommand c = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, 0.1, 0.0);
  EXPECT_NEAR(c.v, vfh.params().v_max * 0.1 / vfh.params().arrival_distance, 1e-12);
}

TEST(Vfh, WallAheadTurnsAwayAndIsNeverHit) {
  const std::vector<Segment> wall{{0.8, -3.0, 0.8, 3.0}};
  VfhPlus vfh;
  const Pose2D start{0, 0, 0};
  const Scan s = cast_scan(start, wall);
  const VfhCommand first = vfh.compute(start, s.ranges, s.angles, kMaxRange, 3.0, 0.0);
  EXPECT_TRUE(std::abs(first.w) > 0.0 || std::abs(first.direction) > deg(30));
  EXPECT_GT(std::abs(first.direction), deg(30));
  vfh.reset();
  const SimRun run = simulate(vfh, start, 3.0, 0.0, wall, 50);
  EXPECT_GT(run.min_clearance, vfh.params().robot_radius);
  for (const Pose2D& p : run.poses) EXPECT_LT(p.x, 0.8);
}

TEST(Vfh, CorridorKeepsTheRobotNearTheCentreLine) {
  // 1.4 m wide corridor along +x; the robot starts off-centre and turned toward a wall, the
  // target is far down the corridor and off-centre.
  const std::vector<Segment> corridor{{-2.0, 0.7, 40.0, 0.7}, {-2.0, -0.7, 40.0, -0.7}};
  VfhPlus vfh;
  const SimRun run = simulate(vfh, Pose2D{0, 0.1, 0.2}, 40.0, 0.3, corridor, 300);
  for (const Pose2D& p : run.poses) EXPECT_LE(std::abs(p.y), 0.15) << "x = " << p.x;
  EXPECT_GT(run.poses.back().x, 10.0) << "the robot makes progress";
  EXPECT_GT(run.min_clearance, vfh.params().robot_radius);
}

TEST(Vfh, PassesThroughADoorWiderThanTheEnlargedRobot) {
  // Doors of 2 (r + s) + 0.3 m and + 0.2 m in a 0.1 m thick wall too long to go around; start
  // and target off the door's axis.
  for (double width : {1.0, 0.9}) {
    for (double start_y : {-0.6, 0.0, 0.5}) {
      const auto world = wall_with_gap(width);
      VfhPlus vfh;
      const SimRun run = simulate(vfh, Pose2D{0, start_y, 0}, 4.5, -0.3, world, 250);
      const auto through = std::find_if(run.poses.begin(), run.poses.end(), [](const Pose2D& p) { return p.x > 2.05; });
      ASSERT_NE(through, run.poses.end()) << "width " << width << ", start y " << start_y;
      EXPECT_LT(std::abs(through->y), width / 2.0);
      EXPECT_GT(run.poses.back().x, 3.0);
      EXPECT_GT(run.min_clearance, vfh.params().robot_radius) << "width " << width << ", start y " << start_y;
    }
  }
}

TEST(Vfh, FollowsAClearSegmentThroughADoorTheHistogramCallsBlocked) {
  // A door 6 cm wider than 2 (r + s), but every jamb point is enlarged over whole 5 deg sectors,
  // so the histogram blocks the door's axis. The segment to a carrot on the axis keeps r + s
  // from the jambs: followed, slowly, without touching them.
  VfhPlus vfh;
  const double rs = vfh.params().robot_radius + vfh.params().safety_distance;
  const auto world = wall_with_gap(2.0 * rs + 0.06);
  const SimRun run = follow_line(vfh, Pose2D{0.0, 0.0, 0.0}, world, 400);
  EXPECT_GT(run.narrow_steps, 0) << "the histogram blocked the way at some step";
  EXPECT_GT(run.poses.back().x, 2.6) << "through the door";
  EXPECT_GT(run.min_clearance, vfh.params().robot_radius);

  // The paper's VFH+ alone stops in front of it.
  VfhParams p;
  p.follow_clear_segment = false;
  VfhPlus plain(p);
  const SimRun stopped = follow_line(plain, Pose2D{0.0, 0.0, 0.0}, world, 400);
  EXPECT_EQ(stopped.narrow_steps, 0);
  for (const Pose2D& q : stopped.poses) ASSERT_LT(q.x, 2.0);
}

TEST(Vfh, AFollowedClearSegmentIsKeptWhileItKeepsRobotRadiusPlusHalfTheSafety) {
  // Two points at +-36 deg beside the way to a target 1 m ahead block its direction in the
  // histogram. 0.36 m off the segment (more than r + s = 0.35) the segment is taken; 0.33 m off
  // (between r + s/2 and r + s) it is kept by a robot already following it, but not taken afresh,
  // and not kept without hysteresis (segment_hold = 1).
  auto door = [](double lateral) {
    const double r = lateral / std::sin(deg(36.0));
    return sparse_scan({{-36, r}, {36, r}});
  };
  const Scan wide = door(0.36), tight = door(0.33);
  const Pose2D at{0.0, 0.0, 0.0};
  auto toward_target = [](const VfhCommand& c) { return !c.blocked && std::abs(c.direction) < 1e-9 && c.v > 0.0; };
  VfhPlus vfh;
  ASSERT_DOUBLE_EQ(vfh.params().robot_radius + vfh.params().safety_distance, 0.35);
  ASSERT_DOUBLE_EQ(vfh.params().segment_hold, 0.5);
  EXPECT_TRUE(toward_target(vfh.compute(at, wide.ranges, wide.angles, kMaxRange, 1.0, 0.0)));
  EXPECT_TRUE(toward_target(vfh.compute(at, tight.ranges, tight.angles, kMaxRange, 1.0, 0.0)));

  VfhPlus fresh;
  EXPECT_FALSE(toward_target(fresh.compute(at, tight.ranges, tight.angles, kMaxRange, 1.0, 0.0)));

  VfhParams p;
  p.segment_hold = 1.0;
  VfhPlus strict(p);
  EXPECT_TRUE(toward_target(strict.compute(at, wide.ranges, wide.angles, kMaxRange, 1.0, 0.0)));
  EXPECT_FALSE(toward_target(strict.compute(at, tight.ranges, tight.angles, kMaxRange, 1.0, 0.0)));
}

TEST(Vfh, AClearSegmentToAnApproachPointGetsARobotBesideADoorOntoItsAxis) {
  // A 0.6 m door (x 2.0 - 2.1, y +-0.3), the robot 0.35 m in front of the wall and 0.15 m right
  // of the door's axis, the target beyond the door on the axis. With the exploration's narrow
  // passages (r + s = 0.27, segments keep 0.254) the segment to the target passes 0.225 m from
  // the right jamb: refused. The segment to an approach point on the axis in front of the door
  // keeps 0.35 m: followed. Approach points are tried in order, a blocked one skipped.
  VfhParams p;
  p.safety_distance = 0.02;
  p.segment_take = 0.2;
  const auto world = wall_with_gap(0.6);
  const Pose2D at{1.65, -0.15, 0.0};
  const Scan s = cast_scan(at, world);
  const ScanView view{s.ranges.data(), s.angles.data(), s.ranges.size(), kMaxRange};
  const double tx = 2.3, ty = 0.0;
  const double target_dir = std::atan2(ty - at.y, tx - at.x);

  VfhPlus plain(p);
  const VfhCommand refused = plain.compute(at, view, tx, ty);
  EXPECT_TRUE(refused.blocked || std::abs(refused.direction - target_dir) > 0.5);

  VfhPlus approaching(p);
  const std::vector<double> approach{2.0, -0.45, 1.8, 0.0};  // behind the jamb, then on the axis
  const VfhCommand c = approaching.compute(at, view, tx, ty, approach);
  EXPECT_FALSE(c.blocked);
  EXPECT_NEAR(c.direction, std::atan2(0.15, 0.15), 1e-9);

  // Approach points change nothing where the target's own segment is clear.
  const Pose2D on_axis{1.65, 0.0, 0.0};
  const Scan s2 = cast_scan(on_axis, world);
  const ScanView view2{s2.ranges.data(), s2.angles.data(), s2.ranges.size(), kMaxRange};
  VfhPlus a(p), b(p);
  const VfhCommand with = a.compute(on_axis, view2, tx, ty, approach);
  const VfhCommand without = b.compute(on_axis, view2, tx, ty);
  EXPECT_DOUBLE_EQ(with.direction, without.direction);
  EXPECT_DOUBLE_EQ(with.v, without.v);

  EXPECT_THROW(approaching.compute(at, view, tx, ty, std::vector<double>{1.0}), InvalidArgument);
  EXPECT_THROW(approaching.compute(at, view, tx, ty, std::vector<double>{1.0, kInf}), InvalidArgument);
}

TEST(Vfh, TowardsAnApproachPointTheRobotDoesNotDriveItsDiscIntoAPointBesideItsHeading) {
  // Two points 0.26 m either side of the way ahead; a point 0.1 m off the way near the target
  // (1, 0) refuses the target's segment, so the robot crawls (segments keep 0.254 m, tighter
  // than r + s = 0.27) towards the approach point (0.5, 0), heading 10 deg right of it. A point
  // just behind the robot along that segment (exempt from the segment check: the segment leads
  // away from it) lies 0.250 m right of the heading, 0.039 m ahead: driving on would bring the
  // disc into it, so the robot stops (it may turn) until it heads along the segment.
  VfhParams p;
  p.safety_distance = 0.02;
  p.segment_take = 0.2;
  const Pose2D at{0.0, 0.0, deg(-10.0)};
  auto scan_of = [&](const std::vector<std::pair<double, double>>& world_points) {
    Scan s;
    for (const auto& [x, y] : world_points) {
      s.angles.push_back(std::atan2(y, x) - at.theta);
      s.ranges.push_back(std::hypot(x, y));
    }
    return s;
  };
  const double side = 0.26, ahead = side / std::tan(deg(36.0));
  const std::vector<std::pair<double, double>> gap{{ahead, side}, {ahead, -side}, {0.95, 0.1}};
  auto with_beside = gap;
  with_beside.emplace_back(-0.005, -0.253);
  const Scan a = scan_of(gap), b = scan_of(with_beside);
  const ScanView va{a.ranges.data(), a.angles.data(), a.ranges.size(), kMaxRange};
  const ScanView vb{b.ranges.data(), b.angles.data(), b.ranges.size(), kMaxRange};
  const std::vector<double> approach{0.5, 0.0};
  VfhPlus free_way(p), tight(p);
  const VfhCommand clear = free_way.compute(at, va, 1.0, 0.0, approach);
  const VfhCommand beside = tight.compute(at, vb, 1.0, 0.0, approach);
  ASSERT_FALSE(clear.blocked);
  ASSERT_NEAR(clear.direction, 0.0, 1e-9) << "towards the approach point";
  ASSERT_GT(clear.v, 0.0);
  EXPECT_NEAR(beside.direction, 0.0, 1e-9);
  EXPECT_EQ(beside.v, 0.0);
}

TEST(Vfh, NoClearSegmentThroughADoorNarrowerThanTheEnlargedRobot) {
  // The robot would fit, but not with its safety distance on both sides.
  VfhPlus vfh;
  ASSERT_GT(vfh.params().safety_distance, 0.04);
  const auto world = wall_with_gap(2.0 * vfh.params().robot_radius + 0.06);
  const SimRun run = follow_line(vfh, Pose2D{0.0, 0.0, 0.0}, world, 400);
  for (const Pose2D& q : run.poses) ASSERT_LT(q.x, 2.0);
  EXPECT_GT(run.min_clearance, vfh.params().robot_radius);
}

TEST(Vfh, NoClearSegmentTowardATargetOutOfView) {
  // Behind the robot the laser sees nothing, so nothing shows that the way there is clear.
  VfhPlus vfh;
  const Scan s = sparse_scan({{-60, 0.5},
                              {-50, 0.5},
                              {-40, 0.5},
                              {-30, 0.5},
                              {-20, 0.5},
                              {-10, 0.5},
                              {0, 0.5},
                              {10, 0.5},
                              {20, 0.5},
                              {30, 0.5},
                              {40, 0.5},
                              {50, 0.5},
                              {60, 0.5}});
  const VfhCommand c = vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, -0.5, 0.0);
  EXPECT_EQ(c.v, 0.0);
}

TEST(Vfh, RefusesAGapNarrowerThanTheRobot) {
  const auto world = wall_with_gap(0.4);  // < 2 * robot_radius
  for (double start_y : {-0.3, 0.0, 0.2}) {
    VfhPlus vfh;
    const SimRun run = simulate(vfh, Pose2D{0, start_y, 0}, 4.5, 0.0, world, 300);
    for (const Pose2D& p : run.poses) ASSERT_LT(p.x, 2.0) << "start y " << start_y;
    EXPECT_GT(run.min_clearance, vfh.params().robot_radius);
  }
}

TEST(Vfh, InvalidArgumentsThrow) {
  auto bad = [](auto mutate) {
    VfhParams p;
    mutate(p);
    EXPECT_THROW(VfhPlus{p}, InvalidArgument);
  };
  bad([](VfhParams& p) { p.robot_radius = 0.0; });
  bad([](VfhParams& p) { p.safety_distance = -0.1; });
  bad([](VfhParams& p) { p.window_radius = 0.3; });
  bad([](VfhParams& p) { p.sector_deg = 7.0; });
  bad([](VfhParams& p) { p.a = 0.5; });
  bad([](VfhParams& p) { p.tau_high = 1.0; });
  bad([](VfhParams& p) { p.wide_valley_sectors = 0; });
  bad([](VfhParams& p) { p.mu1 = 4.0; });
  bad([](VfhParams& p) { p.v_max = std::nan(""); });
  bad([](VfhParams& p) { p.turn_in_place_angle = 4.0; });
  bad([](VfhParams& p) { p.slow_distance = 0.0; });
  bad([](VfhParams& p) { p.narrow_speed = 0.0; });
  bad([](VfhParams& p) { p.segment_deviation = -0.1; });
  bad([](VfhParams& p) { p.segment_deviation = 4.0; });
  bad([](VfhParams& p) { p.segment_hold = -0.1; });

  bad([](VfhParams& p) { p.segment_hold = 1.5; });
  try {
    VfhParams p;
    p.sector_deg = 7.0;
    p.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("sector_deg = 7"), std::string::npos);
  }
  VfhPlus vfh;
  const Scan s = sparse_scan({});
  EXPECT_THROW(vfh.compute(Pose2D{std::nan(""), 0, 0}, s.ranges, s.angles, kMaxRange, 1, 0), InvalidArgument);
  EXPECT_THROW(vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, kMaxRange, kInf, 0), InvalidArgument);
  EXPECT_THROW(vfh.compute(Pose2D{0, 0, 0}, s.ranges, s.angles, 0.0, 1, 0), InvalidArgument);
  std::vector<double> short_angles(s.angles.begin(), s.angles.end() - 1);
  EXPECT_THROW(vfh.compute(Pose2D{0, 0, 0}, s.ranges, short_angles, kMaxRange, 1, 0), InvalidArgument);
}

TEST(Vfh, UnseenDirectionsAreFreeByDefault) {
  // A return at 0.9 m, 80 deg left; then the robot turns right by 60 deg and the scan is empty:
  // the obstacle is now 140 deg left, outside the 180 deg field of view.
  VfhPlus vfh;
  const Scan seen = sparse_scan({{80, 0.9}});
  vfh.compute(Pose2D{0, 0, 0}, seen.ranges, seen.angles, kMaxRange, 5.0, 0.0);
  const int k = vfh.sector_of(deg(80));
  EXPECT_EQ(vfh.binary_histogram()[k], 1);
  const Scan empty = sparse_scan({});
  vfh.compute(Pose2D{0, 0, deg(-60)}, empty.ranges, empty.angles, kMaxRange, 5.0, 0.0);
  EXPECT_EQ(vfh.binary_histogram()[k], 0);
  EXPECT_EQ(vfh.memory_size(), 0u);
}

TEST(Vfh, RememberedPointsBlockDirectionsOutsideTheFieldOfViewUntilSeenAgain) {
  VfhParams p;
  p.remember_unseen = true;
  VfhPlus vfh(p);
  const Scan seen = sparse_scan({{80, 0.9}});
  const Scan empty = sparse_scan({});
  vfh.compute(Pose2D{0, 0, 0}, seen.ranges, seen.angles, kMaxRange, 5.0, 0.0);
  const int k = vfh.sector_of(deg(80));
  EXPECT_EQ(vfh.memory_size(), 1u);
  // Turned away: the point is outside the field of view and still blocks.
  vfh.compute(Pose2D{0, 0, deg(-60)}, empty.ranges, empty.angles, kMaxRange, 5.0, 0.0);
  EXPECT_EQ(vfh.binary_histogram()[k], 1);
  EXPECT_EQ(vfh.memory_size(), 1u);
  // Looking there again with nothing seen: the scan wins, the point is forgotten.
  vfh.compute(Pose2D{0, 0, deg(60)}, empty.ranges, empty.angles, kMaxRange, 5.0, 0.0);
  EXPECT_EQ(vfh.memory_size(), 0u);
  EXPECT_EQ(vfh.binary_histogram()[k], 0);
}

TEST(Vfh, RememberedPointsAreForgottenBeyondTheWindowAndByReset) {
  VfhParams p;
  p.remember_unseen = true;
  VfhPlus vfh(p);
  const Scan seen = sparse_scan({{80, 0.9}, {-80, 0.9}});
  const Scan empty = sparse_scan({});
  vfh.compute(Pose2D{0, 0, 0}, seen.ranges, seen.angles, kMaxRange, 5.0, 0.0);
  EXPECT_EQ(vfh.memory_size(), 2u);
  vfh.compute(Pose2D{-0.2, 0, 0}, empty.ranges, empty.angles, kMaxRange, 5.0, 0.0);  // both now ahead-left/right: seen
  EXPECT_EQ(vfh.memory_size(), 0u);
  vfh.compute(Pose2D{0, 0, 0}, seen.ranges, seen.angles, kMaxRange, 5.0, 0.0);
  vfh.compute(Pose2D{3.0, 0, 0}, empty.ranges, empty.angles, kMaxRange, 5.0, 0.0);  // behind and > 2 m away
  EXPECT_EQ(vfh.memory_size(), 0u);
  vfh.compute(Pose2D{0, 0, 0}, seen.ranges, seen.angles, kMaxRange, 5.0, 0.0);
  vfh.reset();
  EXPECT_EQ(vfh.memory_size(), 0u);
}

TEST(Vfh, TurningAroundKeepsItsSenseNearHalfATurn) {
  // Open space, target straight behind: whichever way the first step turns, later steps whose
  // shorter way would flip keep turning the same way.
  VfhPlus vfh;
  const Scan s = sparse_scan({});
  Pose2D pose{0, 0, 0};
  const VfhCommand first = vfh.compute(pose, s.ranges, s.angles, kMaxRange, -5.0, 0.01);
  ASSERT_NE(first.w, 0.0);
  for (int i = 0; i < 4; ++i) {
    pose = integrate(pose, first.v, first.w, kDt);
    // The target moves to the other side of the back direction as the robot turns.
    const double side = first.w > 0 ? -1.0 : 1.0;
    const VfhCommand c = vfh.compute(pose, s.ranges, s.angles, kMaxRange, -5.0 * std::cos(pose.theta),
                                     side * 0.3 - 5.0 * std::sin(pose.theta));
    EXPECT_GT(c.w * first.w, 0.0) << "step " << i;
  }
}

TEST(Vfh, AViaPointLeadsThroughAGapThatMustBeEnteredAtAnAngle) {
  // A 0.75 m door (wall x 2.0 - 2.1, y +-0.375) with a 7.5 cm obstacle 0.45 m beyond it, left
  // of the axis (the speckle of a SLAM map): the way on runs between that obstacle and the right
  // jamb's corner, a gap of 0.57 m (3.5 cm to spare on either side of the disc) at 52 deg to the
  // door. No straight segment from in front of the door to the target beyond the gap keeps the
  // crawl clearance (0.254 m), nor does the histogram open. With via points the robot drives to
  // a point in the door from which a straight segment runs through the gap, and on to the
  // target, never nearer than its radius to anything; without them it stays in front of the gap.
  VfhParams p;
  p.safety_distance = 0.02;
  p.segment_take = 0.2;
  std::vector<Segment> world;
  add_block(world, 2.0, 2.1, 0.375, 30.0);
  add_block(world, 2.0, 2.1, -30.0, -0.375);
  add_block(world, 2.55, 2.625, -0.025, 0.05);
  const double tx = 2.9, ty = -0.8;
  auto run = [&](double via) {
    VfhParams q = p;
    q.via_radius = via;
    VfhPlus vfh(q);
    Pose2D pose{1.5, 0.0, 0.0};
    double closest = kInf, farthest_x = pose.x;
    for (int i = 0; i < 600 && std::hypot(tx - pose.x, ty - pose.y) > 0.1; ++i) {
      const Scan s = cast_scan(pose, world);
      const ScanView view{s.ranges.data(), s.angles.data(), s.ranges.size(), kMaxRange};
      const VfhCommand c = vfh.compute(pose, view, tx, ty, {});
      for (int j = 1; j <= 10; ++j) {
        const Pose2D m = integrate(pose, c.v, c.w, kDt * j / 10.0);
        closest = std::min(closest, clearance(m.x, m.y, world));
      }
      pose = integrate(pose, c.v, c.w, kDt);
      farthest_x = std::max(farthest_x, pose.x);
    }
    return std::make_tuple(std::hypot(tx - pose.x, ty - pose.y), closest, farthest_x);
  };
  const auto [left, closest, farthest] = run(1.0);
  EXPECT_LT(left, 0.1) << "reached the target beyond the gap";
  EXPECT_GT(closest, p.robot_radius) << "never touched the jamb or the obstacle";
  (void)farthest;
  const auto [left0, closest0, farthest0] = run(0.0);
  EXPECT_LT(farthest0, 2.45) << "without via points the robot does not get past the door";
  EXPECT_GT(closest0, p.robot_radius);
  (void)left0;
}

TEST(Vfh, AViaRadiusBelowZeroOrNotFiniteIsRefused) {
  VfhParams p;
  p.via_radius = -0.1;
  EXPECT_THROW(VfhPlus{p}, InvalidArgument);
  p.via_radius = kInf;
  EXPECT_THROW(VfhPlus{p}, InvalidArgument);
  p.via_radius = 0.0;
  EXPECT_NO_THROW(VfhPlus{p});
}

TEST(Vfh, AWedgedRobotEscapesWithoutGettingNearerToAnythingThanItWas) {
  // A dead-end corridor 0.52 m wide (1 cm to spare each side of the disc; walls y = +-0.26, x in
  // [-1, 0.6], closed at x = 0.6), the robot in it facing the end, its target beyond the end
  // wall. Every scan point beside it lies inside r_{r+s} = 0.27 m, so the histogram has no
  // opening, and no segment to the target is clear. Without an escape the robot stands
  // blocked; with one it drives (forward while that keeps the crawl clearance, then back out
  // the way it came after turning in place), never nearer to a wall than its radius and the
  // 1 cm it started with minus the crawl check's 6 mm, and gets out of the corridor.
  VfhParams p;
  p.safety_distance = 0.02;
  p.segment_take = 0.2;
  p.remember_unseen = true;  // as explorations drive (else the unseen half is an opening)
  std::vector<Segment> world;
  add_block(world, -1.0, 0.6, 0.26, 0.4);
  add_block(world, -1.0, 0.6, -0.4, -0.26);
  add_block(world, 0.6, 0.7, -0.4, 0.4);
  const double tx = 2.0, ty = 0.0;
  auto run = [&](double escape) {
    VfhParams q = p;
    q.escape_distance = escape;
    VfhPlus vfh(q);
    Pose2D pose{0.0, 0.0, 0.0};
    double closest = kInf, least_x = pose.x;
    int blocked = 0, escaping = 0;
    for (int i = 0; i < 300; ++i) {
      const Scan s = cast_scan(pose, world);
      const VfhCommand c = vfh.compute(pose, s.ranges, s.angles, kMaxRange, tx, ty);
      blocked += c.blocked ? 1 : 0;
      escaping += c.escaping ? 1 : 0;
      EXPECT_FALSE(c.blocked && c.escaping);
      if (c.escaping) EXPECT_LE(c.v, q.crawl_speed + 1e-12);
      for (int j = 1; j <= 10; ++j) {
        const Pose2D m = integrate(pose, c.v, c.w, kDt * j / 10.0);
        closest = std::min(closest, clearance(m.x, m.y, world));
      }
      pose = integrate(pose, c.v, c.w, kDt);
      least_x = std::min(least_x, pose.x);
    }
    return std::make_tuple(closest, least_x, blocked, escaping);
  };
  const auto [closest, least_x, blocked, escaping] = run(0.2);
  EXPECT_GT(escaping, 0);
  EXPECT_LT(least_x, -1.0) << "out of the corridor";
  EXPECT_GT(closest, p.robot_radius + 0.004 - 1e-9) << "never nearer than the crawl clearance";
  const auto [closest0, least_x0, blocked0, escaping0] = run(0.0);
  EXPECT_EQ(escaping0, 0);
  EXPECT_GT(blocked0, 0);
  EXPECT_GT(least_x0, -0.1) << "without an escape the robot stays where it was wedged";
  (void)closest0;
}

TEST(Vfh, TheEscapeWaitsForEscapeAfterStepsStoodWithoutAnOpening) {
  // The wedge of the dead-end test, the robot held in place: with escape_after = 20 the first
  // 20 steps stand blocked (v = 0, the caller's to recover from), and the 21st escapes.
  VfhParams p;
  p.safety_distance = 0.02;
  p.segment_take = 0.2;
  p.remember_unseen = true;
  p.escape_distance = 0.2;
  p.escape_after = 20;
  std::vector<Segment> world;
  add_block(world, -1.0, 0.6, 0.26, 0.4);
  add_block(world, -1.0, 0.6, -0.4, -0.26);
  add_block(world, 0.1, 0.2, -0.4, 0.4);  // the end wall 0.1 m ahead: no escape forward
  VfhPlus vfh(p);
  const Pose2D pose{0.0, 0.0, 0.0};
  const Scan s = cast_scan(pose, world);
  int first_escape = -1;
  for (int i = 0; i < 40 && first_escape < 0; ++i) {
    const VfhCommand c = vfh.compute(pose, s.ranges, s.angles, kMaxRange, 2.0, 0.0);
    if (c.escaping) {
      first_escape = i;
    } else {
      EXPECT_TRUE(c.blocked);
      EXPECT_EQ(c.v, 0.0);
    }
  }
  EXPECT_EQ(first_escape, 20);
  p.escape_after = -1;
  EXPECT_THROW(VfhPlus{p}, InvalidArgument);
}

TEST(Vfh, AnEscapeDistanceBelowZeroOrNotFiniteIsRefused) {
  VfhParams p;
  p.escape_distance = -0.1;
  EXPECT_THROW(VfhPlus{p}, InvalidArgument);
  p.escape_distance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(VfhPlus{p}, InvalidArgument);
  p.escape_distance = 0.2;
  EXPECT_NO_THROW(VfhPlus{p});
}

TEST(Vfh, ANearMissIsReportedOnlyWithinItsBandOfTheCrawlClearance) {
  // A gap in a wall 0.6 m ahead, its jambs `half` from the straight segment to the target
  // beyond it. The crawl check keeps r + 0.2 x 0.02 = 0.254 m; near_miss 0.03 m reports a
  // failure from 0.224 m on, and a segment centred 1 cm off a clear gap is moved onto it.
  auto command = [](double half, double offset, double near_miss, double tx_off = 0.0) {
    VfhParams p;
    p.robot_radius = 0.25;
    p.safety_distance = 0.02;
    p.segment_take = 0.2;
    p.near_miss = near_miss;
    VfhPlus vfh(p);
    const std::vector<Segment> world = {{-2.0, 0.6, -half, 0.6}, {half, 0.6, 2.0, 0.6},     {-half, 0.6, -half, 0.65},
                                        {half, 0.6, half, 0.65}, {-2.0, 0.65, -half, 0.65}, {half, 0.65, 2.0, 0.65}};
    const Pose2D pose{offset, 0.0, kPi / 2};
    const Scan s = cast_scan(pose, world);
    return vfh.compute(pose, s.ranges, s.angles, kMaxRange, offset + tx_off, 1.2);
  };
  EXPECT_TRUE(command(0.24, 0.0, 0.03).near_miss);   // 1.4 cm inside: may be noise
  EXPECT_FALSE(command(0.20, 0.0, 0.03).near_miss);  // 5.4 cm inside: a closed gap
  EXPECT_FALSE(command(0.24, 0.0, 0.0).near_miss);   // off
  EXPECT_FALSE(command(0.30, 0.0, 0.03).near_miss);  // clear: nothing missed
  // 0.264 m jambs, robot and target 1 cm to the side: the straight segment passes 0.254 from
  // one jamb and is clear; 2 cm to the side it misses, and centring moves it onto the gap.
  const VfhCommand off = command(0.264, 0.02, 0.03);
  EXPECT_TRUE(off.near_miss);
  EXPECT_GT(off.v, 0.0);  // it crawls on
  EXPECT_FALSE(off.blocked);
}
