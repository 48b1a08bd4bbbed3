#include "hybridmap/LaserSimulator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

using hybridmap::InvalidArgument;
using hybridmap::LaserParams;
using hybridmap::LaserSimulator;
using hybridmap::Pose2D;
using hybridmap::StateArray;
using hybridmap::WorldRaster;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

LaserParams noiseless(int n = 181) {
  LaserParams p;
  p.n_beams = n;
  p.noise_sigma = 0.0;
  return p;
}

// 10 m x 10 m room of the given pixel size with a wall filling x >= wall_x.
WorldRaster vertical_wall_world(double res_x, double res_y, double wall_x) {
  const int w = static_cast<int>(std::lround(10.0 / res_x));
  const int h = static_cast<int>(std::lround(10.0 / res_y));
  StateArray a = StateArray::Zero(h, w);
  const int first = static_cast<int>(std::lround(wall_x / res_x));
  a.rightCols(w - first).setOnes();
  return WorldRaster(a, res_x, res_y);
}

}  // namespace

TEST(LaserSimulator, BeamAnglesSpanTheFieldOfViewEvenly) {
  const LaserSimulator laser;
  const auto& a = laser.angles();
  ASSERT_EQ(a.size(), 181u);
  // The first angle and the step are float32 values (a LaserScan's angle_min, angle_increment):
  // a reader computing angle_min + i * angle_increment gets exactly these angles.
  const double first = static_cast<float>(-kPi / 2), step = static_cast<float>(kPi / 180.0);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i], first + static_cast<double>(i) * step);
  EXPECT_NEAR(a.front(), -kPi / 2, 1e-7);
  EXPECT_NEAR(a.back(), kPi / 2, 1e-6);
  EXPECT_EQ(laser.n_beams(), 181);
  EXPECT_DOUBLE_EQ(laser.max_range(), 4.0);
  EXPECT_DOUBLE_EQ(laser.noise_sigma(), 0.01);
}

TEST(LaserSimulator, RejectsBadParametersNamingTheValue) {
  auto expect_invalid = [](LaserParams p, const std::string& needle) {
    try {
      LaserSimulator laser(p);
      ADD_FAILURE() << "expected InvalidArgument for " << needle;
    } catch (const InvalidArgument& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  LaserParams p;
  p.n_beams = 1;
  expect_invalid(p, "n_beams = 1");
  p = LaserParams();
  p.fov = 0.0;
  expect_invalid(p, "fov = 0");
  p.fov = 7.0;
  expect_invalid(p, "fov = 7");
  p = LaserParams();
  p.max_range = -1.0;
  expect_invalid(p, "max_range = -1");
  p.max_range = kNaN;
  expect_invalid(p, "max_range = nan");
  p = LaserParams();
  p.noise_sigma = -0.1;
  expect_invalid(p, "noise_sigma = -0.1");
  p = LaserParams();
  p.dropout = 1.5;
  expect_invalid(p, "dropout = 1.5");
  LaserSimulator laser;
  const WorldRaster world(StateArray::Zero(10, 10), 0.1, 0.1);
  EXPECT_THROW(laser.scan(world, Pose2D{kNaN, 0.5, 0.0}), InvalidArgument);
  EXPECT_THROW(LaserSimulator::cast(world, 0.5, 0.5, 0.0, 0.0), InvalidArgument);
}

TEST(LaserSimulator, RangeToAWallIsDistanceOverCosineOfTheBeamOffset) {
  // Wall face at x = 3; sensor at x = 1 heading along +x, then turned by 0.3 rad.
  const WorldRaster world = vertical_wall_world(0.05, 0.05, 3.0);
  LaserSimulator laser(noiseless());
  for (double heading : {0.0, 0.3, -0.45}) {
    const auto ranges = laser.scan(world, Pose2D{1.0, 5.0, heading});
    int hits = 0;
    for (std::size_t i = 0; i < ranges.size(); ++i) {
      const double offset = heading + laser.angles()[i];  // angle to the wall normal
      const double expected = std::cos(offset) > 0.0 ? 2.0 / std::cos(offset) : 1e9;
      if (expected < 4.0 - 1e-9) {
        EXPECT_NEAR(ranges[i], expected, 1e-6) << "beam " << i << " heading " << heading;  // float32
        ++hits;
      } else if (expected > 4.0 + 1e-9 && 1.0 + 4.0 * std::cos(offset) > 0.01 &&
                 std::abs(std::sin(offset)) * 4.0 < 4.99) {
        EXPECT_EQ(ranges[i], 4.0) << "beam " << i;  // nothing within range: exactly max_range
      }
    }
    EXPECT_GT(hits, 60);
  }
}

TEST(LaserSimulator, AnisotropicPixelsGiveTheMetricRange) {
  // The same 10 m world stretched: pixels 0.04 m wide and 0.1 m high; wall face at x = 3.2.
  const WorldRaster world = vertical_wall_world(0.04, 0.1, 3.2);
  LaserSimulator laser(noiseless());
  const auto ranges = laser.scan(world, Pose2D{1.03, 4.97, 0.2});
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double offset = 0.2 + laser.angles()[i];
    const double expected = (3.2 - 1.03) / std::cos(offset);
    if (std::cos(offset) > 0.0 && expected < 3.99) {
      EXPECT_NEAR(ranges[i], expected, 1e-6) << "beam " << i;  // a float32 range
    }
  }
  // Horizontal wall: the floor of a room whose lowest rows are solid, seen looking down.
  StateArray a = StateArray::Zero(100, 250);
  a.block(0, 0, 20, 250).setOnes();  // y < 2.0 solid (res_y 0.1)
  const WorldRaster floor_world(a, 0.04, 0.1);
  const double r = LaserSimulator::cast(floor_world, 5.0, 4.5, -kPi / 2 + 0.4, 4.0);
  EXPECT_NEAR(r, 2.5 / std::cos(0.4), 1e-9);
}

TEST(LaserSimulator, RangeToADiscMatchesRayCircleIntersection) {
  // A disc of radius 0.6 at (5, 5) drawn at 0.02 m / pixel (pixel centres inside the circle).
  const double res = 0.02, cx = 5.0, cy = 5.0, R = 0.6;
  StateArray a = StateArray::Zero(500, 500);
  for (int r = 0; r < 500; ++r)
    for (int c = 0; c < 500; ++c)
      if (std::hypot((c + 0.5) * res - cx, (r + 0.5) * res - cy) <= R) a(r, c) = 1;
  const WorldRaster world(a, res, res);
  LaserSimulator laser(noiseless(361));
  const double sx = 3.1, sy = 4.7;
  const auto ranges = laser.scan(world, Pose2D{sx, sy, 0.1});
  int checked = 0;
  for (std::size_t i = 0; i < ranges.size(); ++i) {
    const double ang = 0.1 + laser.angles()[i];
    const double ux = std::cos(ang), uy = std::sin(ang);
    // Ray p + t u meets the circle where t^2 + 2 t (u.(p-c)) + |p-c|^2 - R^2 = 0.
    const double b = ux * (sx - cx) + uy * (sy - cy);
    const double c = (sx - cx) * (sx - cx) + (sy - cy) * (sy - cy) - R * R;
    const double disc = b * b - c;
    const double miss_distance = std::abs(ux * (cy - sy) - uy * (cx - sx));  // ray to centre
    if (disc > 0.0 && -b > 0.0) {
      const double t = -b - std::sqrt(disc);
      const double cos_incidence = std::sqrt(disc) / R;
      if (cos_incidence < 0.3) continue;  // grazing: the pixel staircase dominates
      // The drawn boundary is within half a pixel diagonal of the circle.
      const double tol = res * std::sqrt(0.5) / cos_incidence + 1e-9;
      EXPECT_NEAR(ranges[i], t, tol) << "beam " << i;
      ++checked;
    } else if (miss_distance > R + 2 * res) {
      EXPECT_EQ(ranges[i], 4.0) << "beam " << i;  // clears the disc and the walls are > 4 m away
    }
  }
  EXPECT_GT(checked, 20);
}

TEST(LaserSimulator, BeamsWithoutHitReturnExactlyMaxRangeEvenWithNoise) {
  const WorldRaster world(StateArray::Zero(200, 200), 0.1, 0.1);
  LaserParams p;
  p.max_range = 3.0;
  p.noise_sigma = 0.05;
  LaserSimulator laser(p);
  for (double r : laser.scan(world, Pose2D{10.0, 10.0, 1.0})) EXPECT_EQ(r, 3.0);
}

TEST(LaserSimulator, NoiseIsReproducibleWithTheSameSeedAndDiffersWithAnother) {
  const WorldRaster world = vertical_wall_world(0.05, 0.05, 3.0);
  const Pose2D pose{1.0, 5.0, 0.0};
  LaserParams p;
  p.seed = 42;
  LaserSimulator a(p), b(p);
  p.seed = 43;
  LaserSimulator c(p);
  const auto ra = a.scan(world, pose);
  const auto rb = b.scan(world, pose);
  const auto rc = c.scan(world, pose);
  EXPECT_EQ(ra, rb);
  EXPECT_NE(ra, rc);
  // Consecutive scans differ; reseeding replays the sequence.
  const auto ra2 = a.scan(world, pose);
  EXPECT_NE(ra, ra2);
  a.reseed(42);
  EXPECT_EQ(a.scan(world, pose), ra);
  EXPECT_EQ(a.seed(), 42u);
}

TEST(LaserSimulator, NoiseHasTheRequestedSpreadAndStaysInRange) {
  const WorldRaster world = vertical_wall_world(0.05, 0.05, 3.0);
  LaserParams p;
  p.noise_sigma = 0.02;
  p.seed = 5;
  LaserSimulator noisy(p);
  LaserSimulator exact(noiseless());
  const Pose2D pose{1.0, 5.0, 0.0};
  const auto truth = exact.scan(world, pose);
  double sum = 0.0, sum2 = 0.0;
  int n = 0;
  for (int k = 0; k < 200; ++k) {
    const auto r = noisy.scan(world, pose);
    for (std::size_t i = 0; i < r.size(); ++i) {
      EXPECT_GE(r[i], 0.0);
      EXPECT_LT(r[i], 4.0 + (truth[i] == 4.0 ? 1e-12 : 0.0));
      if (truth[i] < 4.0 - 0.2) {
        const double e = r[i] - truth[i];
        sum += e;
        sum2 += e * e;
        ++n;
      }
    }
  }
  const double mean = sum / n;
  const double sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sd, 0.02, 0.002);
}

TEST(LaserSimulator, NoiseNearTheCapIsClampedBelowMaxRange) {
  const WorldRaster world = vertical_wall_world(0.05, 0.05, 3.0);
  LaserParams p;
  p.n_beams = 2;
  p.fov = 0.01;
  p.max_range = 2.001;  // the wall is 2.0 m away: noise pushes many hits past the cap
  p.noise_sigma = 0.1;
  LaserSimulator laser(p);
  for (int k = 0; k < 100; ++k)
    for (double r : laser.scan(world, Pose2D{1.0, 5.0, 0.0})) {
      EXPECT_GE(r, 0.0);
      EXPECT_LT(r, 2.001);
    }
}

TEST(LaserSimulator, DropoutReturnsNaNWithTheGivenProbability) {
  const WorldRaster world = vertical_wall_world(0.05, 0.05, 3.0);
  LaserParams p;
  p.dropout = 1.0;
  LaserSimulator all(p);
  for (double r : all.scan(world, Pose2D{1.0, 5.0, 0.0})) EXPECT_TRUE(std::isnan(r));
  p.dropout = 0.25;
  p.seed = 9;
  LaserSimulator some(p);
  int nan = 0, total = 0;
  for (int k = 0; k < 50; ++k)
    for (double r : some.scan(world, Pose2D{1.0, 5.0, 0.0})) {
      nan += std::isnan(r) ? 1 : 0;
      ++total;
    }
  EXPECT_NEAR(static_cast<double>(nan) / total, 0.25, 0.03);
}

TEST(LaserSimulator, NoiselessScanEqualsCastPerBeam) {
  StateArray a = StateArray::Zero(120, 160);
  a.block(30, 40, 20, 10).setOnes();
  a.block(80, 100, 5, 40).setOnes();
  const WorldRaster world(a, 0.05, 0.05, -2.0, 1.0);
  LaserSimulator laser(noiseless());
  const Pose2D pose{1.2, 3.1, 2.0};
  const auto r = laser.scan(world, pose);
  // A scan rotates precomputed beam directions by the heading: the same rays to rounding, and
  // its hits are float32 values (as a LaserScan keeps them).
  for (std::size_t i = 0; i < r.size(); ++i) {
    const double one = LaserSimulator::cast(world, pose.x, pose.y, pose.theta + laser.angles()[i], 4.0);
    EXPECT_NEAR(r[i], one, 1e-6) << "beam " << i;
    EXPECT_EQ(r[i], static_cast<double>(static_cast<float>(r[i]))) << "beam " << i;
    EXPECT_EQ(r[i] == 4.0, one == 4.0) << "beam " << i;
  }
}

TEST(LaserSimulator, SensorInsideAnObstacleOrOutsideTheWorldReadsZero) {
  StateArray a = StateArray::Zero(10, 10);
  a(5, 5) = 1;
  const WorldRaster world(a, 0.1, 0.1);
  EXPECT_EQ(LaserSimulator::cast(world, 0.55, 0.55, 0.3, 4.0), 0.0);
  EXPECT_EQ(LaserSimulator::cast(world, -1.0, 0.5, 0.0, 4.0), 0.0);
  // The solid border stops beams: from x = 0.25 looking left the border is 0.25 m away.
  EXPECT_NEAR(LaserSimulator::cast(world, 0.25, 0.15, kPi, 4.0), 0.25, 1e-12);
}

TEST(LaserSimulator, FreeRunTraversalGivesThePixelWalkRange) {
  // Sparse (long jumps) and dense obstacles, anisotropic pixels, starts inside, on pixel edges and
  // outside the raster, axis-aligned rays.
  std::mt19937 rng(17);
  for (int trial = 0; trial < 12; ++trial) {
    const int w = 20 + 13 * trial, h = 16 + 7 * trial;
    const double rx = 0.03 + 0.01 * (trial % 3), ry = 0.05 - 0.01 * (trial % 2);
    std::bernoulli_distribution occ(trial % 2 == 0 ? 0.002 : 0.03);
    StateArray a(h, w);
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) a(r, c) = occ(rng) ? 1 : 0;
    const WorldRaster world(a, rx, ry, -0.7, 0.3);
    std::uniform_real_distribution<double> ux(-0.9, -0.7 + w * rx + 0.2);
    std::uniform_real_distribution<double> uy(0.1, 0.3 + h * ry + 0.2);
    std::uniform_real_distribution<double> ua(-kPi, kPi);
    for (int k = 0; k < 400; ++k) {
      double x = ux(rng), y = uy(rng);
      if (k % 10 == 0) x = -0.7 + 8 * rx * (k % 3);  // exactly on a pixel boundary
      if (k % 10 == 1) y = 0.3 + 8 * ry;
      double ang = ua(rng);
      if (k % 7 == 0) ang = (k % 4) * kPi / 2;  // axis-aligned
      const double max_range = 0.5 + 3.5 * (k % 5) / 4.0;
      const double fast = LaserSimulator::cast(world, x, y, ang, max_range);
      const double reference = LaserSimulator::cast_pixelwise(world, x, y, ang, max_range);
      ASSERT_NEAR(fast, reference, 1e-9) << "trial " << trial << " ray (" << x << ", " << y << ", " << ang << ")";
      if (reference == max_range) {
        ASSERT_EQ(fast, max_range);
      }
    }
  }
}
