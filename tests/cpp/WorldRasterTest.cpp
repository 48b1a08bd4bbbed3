#include "hybridmap/WorldRaster.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

using hybridmap::InvalidArgument;
using hybridmap::StateArray;
using hybridmap::WorldRaster;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

StateArray random_raster(int h, int w, double p_occ, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution occ(p_occ);
  StateArray a(h, w);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) a(r, c) = occ(rng) ? 1 : 0;
  return a;
}

// Brute force: distance from the centre of pixel (c, r) to the nearest centre of an occupied pixel
// or of the ring just outside the raster, with pixels rx x ry apart.
double nearest_occupied(const WorldRaster& world, int c, int r, double rx, double ry) {
  double best = kInf;
  for (int rr = -1; rr <= world.height(); ++rr)
    for (int cc = -1; cc <= world.width(); ++cc)
      if (world.occupied(cc, rr)) best = std::min(best, std::hypot((c - cc) * rx, (r - rr) * ry));
  return best;
}

// Distance from (x, y) to the closed rectangle [x0, x1] x [y0, y1].
double rect_distance(double x, double y, double x0, double x1, double y0, double y1) {
  const double dx = std::max({x0 - x, 0.0, x - x1});
  const double dy = std::max({y0 - y, 0.0, y - y1});
  return std::hypot(dx, dy);
}

}  // namespace

TEST(WorldRaster, RejectsEmptyRasterNamingTheShape) {
  try {
    WorldRaster(StateArray(0, 5), 0.1, 0.1);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("(0, 5)"), std::string::npos) << e.what();
  }
}

TEST(WorldRaster, RejectsBadResolutionAndOrigin) {
  const StateArray a = StateArray::Zero(4, 4);
  EXPECT_THROW(WorldRaster(a, 0.0, 0.1), InvalidArgument);
  EXPECT_THROW(WorldRaster(a, -0.1, 0.1), InvalidArgument);
  EXPECT_THROW(WorldRaster(a, 0.1, kNaN), InvalidArgument);
  EXPECT_THROW(WorldRaster(a, kInf, 0.1), InvalidArgument);
  EXPECT_THROW(WorldRaster(a, 0.1, 0.1, kNaN, 0.0), InvalidArgument);
  EXPECT_THROW(WorldRaster(a, 0.1, 0.1, 0.0, -kInf), InvalidArgument);
  try {
    WorldRaster(a, 0.1, -2.5);
    FAIL() << "expected InvalidArgument";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("res_y = -2.5"), std::string::npos) << e.what();
  }
}

TEST(WorldRaster, OutsideTheRasterIsOccupied) {
  const WorldRaster world(StateArray::Zero(3, 4), 0.5, 0.25, -1.0, 2.0);
  EXPECT_FALSE(world.occupied(0, 0));
  EXPECT_FALSE(world.occupied(3, 2));
  EXPECT_TRUE(world.occupied(-1, 0));
  EXPECT_TRUE(world.occupied(4, 0));
  EXPECT_TRUE(world.occupied(0, 3));
  EXPECT_TRUE(world.occupied(0, -1));
  EXPECT_FALSE(world.occupied_at(-0.99, 2.01));
  EXPECT_TRUE(world.occupied_at(-1.01, 2.1));
  EXPECT_TRUE(world.occupied_at(0.0, 1.99));
  EXPECT_TRUE(world.occupied_at(kNaN, 2.1));
  EXPECT_DOUBLE_EQ(world.width_m(), 2.0);
  EXPECT_DOUBLE_EQ(world.height_m(), 0.75);
}

TEST(WorldRaster, WorldPointsMapToPixelsWithRowZeroAtTheBottomAndAnisotropicPixels) {
  StateArray a = StateArray::Zero(4, 5);
  a(1, 3) = 1;  // row 1 (second from the bottom), column 3
  const WorldRaster world(a, 0.2, 0.5, 10.0, -1.0);
  // Pixel (3, 1) covers x in [10.6, 10.8), y in [-0.5, 0.0).
  EXPECT_TRUE(world.occupied_at(10.7, -0.25));
  EXPECT_TRUE(world.occupied_at(10.601, -0.499));
  EXPECT_FALSE(world.occupied_at(10.81, -0.25));
  EXPECT_FALSE(world.occupied_at(10.7, 0.01));
  EXPECT_FALSE(world.occupied_at(10.7, -0.51));
  EXPECT_EQ(world.pixel_x(10.7), 3);
  EXPECT_EQ(world.pixel_y(-0.25), 1);
  EXPECT_DOUBLE_EQ(world.center_x(3), 10.7);
  EXPECT_DOUBLE_EQ(world.center_y(1), -0.25);
}

TEST(WorldRaster, ClearanceEqualsBruteForceIncludingTheBorder) {
  const int h = 13, w = 17;
  const double rx = 0.07, ry = 0.04;
  const StateArray a = random_raster(h, w, 0.08, 3);
  const WorldRaster world(a, rx, ry);
  const auto& cl = world.clearance();
  ASSERT_EQ(cl.rows(), h);
  ASSERT_EQ(cl.cols(), w);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      EXPECT_NEAR(cl(r, c), nearest_occupied(world, c, r, rx, ry), 1e-12) << "pixel (" << c << ", " << r << ")";
    }
  }
}

TEST(WorldRaster, ClearOfIsTheClearanceThresholdWithOrWithoutTheCache) {
  const WorldRaster streamed(random_raster(19, 23, 0.06, 4), 0.05, 0.08);
  const WorldRaster cached = streamed;
  const auto& cl = cached.clearance();                                  // shared: computed after the copy, used by both
  const WorldRaster fresh(random_raster(19, 23, 0.06, 4), 0.05, 0.08);  // never cached
  for (const double r : {0.0, 0.05, 0.1, 0.16, 0.3}) {
    const StateArray expected = (cl > r).cast<std::uint8_t>();
    EXPECT_TRUE((cached.clear_of(r) == expected).all()) << r;
    EXPECT_TRUE((fresh.clear_of(r) == expected).all()) << r;
  }
}

TEST(WorldRaster, DefaultStartIsTheBestPixelOfTheLargestRegion) {
  // Two rooms split by a wall, the right one larger: the start is in the right room, at the first
  // pixel (row-major) of its greatest clearance (1.1 m, columns 26 to 29 of row 10).
  StateArray a = StateArray::Zero(21, 40);
  a.col(15).setConstant(1);
  const WorldRaster world(a, 0.1, 0.1);
  const auto [x, y] = world.default_start(0.25);
  EXPECT_DOUBLE_EQ(x, world.center_x(26));
  EXPECT_DOUBLE_EQ(y, world.center_y(10));
  // Equal rooms: the one whose best pixel comes first in row-major order (the left one).
  StateArray b = StateArray::Zero(21, 41);
  b.col(20).setConstant(1);
  const WorldRaster twin(b, 0.1, 0.1);
  EXPECT_DOUBLE_EQ(twin.default_start(0.25).first, twin.center_x(9));
  // Nothing has clearance above the radius: the free pixel of greatest clearance.
  EXPECT_EQ(world.default_start(5.0), world.max_clearance_point());
  EXPECT_THROW(world.default_start(-1.0), hybridmap::InvalidArgument);
}

TEST(WorldRaster, ClearanceIsComputedOnceAndSharedByCopies) {
  const WorldRaster world(random_raster(8, 9, 0.1, 1), 0.1, 0.1);
  const auto* first = &world.clearance();
  EXPECT_EQ(first, &world.clearance());
  const WorldRaster copy = world;  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_EQ(first, &copy.clearance());
}

TEST(WorldRaster, DiscFreeMatchesExactPixelRectangleTest) {
  const int h = 20, w = 24;
  const double rx = 0.1, ry = 0.06, x0 = -0.5, y0 = 0.3;
  const WorldRaster world(random_raster(h, w, 0.03, 7), rx, ry, x0, y0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(x0 - 0.2, x0 + w * rx + 0.2);
  std::uniform_real_distribution<double> uy(y0 - 0.2, y0 + h * ry + 0.2);
  std::uniform_real_distribution<double> ur(0.01, 0.4);
  int n_free = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double x = ux(rng), y = uy(rng), r = ur(rng);
    bool expected = true;
    // Brute force over a ring of outside pixels wide enough for the largest disc.
    for (int py = -8; py < h + 8 && expected; ++py) {
      for (int px = -8; px < w + 8 && expected; ++px) {
        if (!world.occupied(px, py)) continue;
        const double d = rect_distance(x, y, x0 + px * rx, x0 + (px + 1) * rx, y0 + py * ry, y0 + (py + 1) * ry);
        if (d < r) expected = false;
      }
    }
    n_free += expected ? 1 : 0;
    ASSERT_EQ(world.disc_free(x, y, r), expected) << "disc (" << x << ", " << y << ", r=" << r << ")";
  }
  EXPECT_GT(n_free, 100);  // the comparison exercised both outcomes
  EXPECT_LT(n_free, 2900);
}

TEST(WorldRaster, DiscMayTouchButNotOverlapAWall) {
  StateArray a = StateArray::Zero(10, 10);
  a.col(5).setOnes();  // wall covering x in [0.5, 0.6)
  const WorldRaster world(a, 0.1, 0.1);
  EXPECT_TRUE(world.disc_free(0.3, 0.5, 0.2));  // touches x = 0.5
  EXPECT_FALSE(world.disc_free(0.3, 0.5, 0.2001));
  EXPECT_FALSE(world.disc_free(0.2, 0.5, 0.25));  // reaches the wall
  EXPECT_FALSE(world.disc_free(0.1, 0.5, 0.15));  // reaches the left border
  EXPECT_THROW(world.disc_free(0.3, 0.5, -0.1), InvalidArgument);
  EXPECT_THROW(world.disc_free(kNaN, 0.5, 0.1), InvalidArgument);
}

TEST(WorldRaster, ReachableMaskDoesNotPassAGapNarrowerThanTheDiameter) {
  // 6 m x 4 m at 0.05 m; a wall at x = 3 m with a door in it.
  const double res = 0.05;
  const double radius = 0.25;
  auto world_with_gap = [&](double gap) {
    StateArray a = StateArray::Zero(80, 120);
    a.col(60).setOnes();
    const int gap_px = static_cast<int>(std::lround(gap / res));
    for (int r = 40 - gap_px / 2; r < 40 - gap_px / 2 + gap_px; ++r) a(r, 60) = 0;
    return WorldRaster(a, res, res);
  };
  const WorldRaster narrow = world_with_gap(0.45);  // < 2 * radius
  const WorldRaster wide = world_with_gap(0.75);    // > 2 * radius + a pixel
  const StateArray m_narrow = narrow.reachable_mask(1.0, 2.0, radius);
  const StateArray m_wide = wide.reachable_mask(1.0, 2.0, radius);
  EXPECT_EQ(m_narrow(40, 20), 1);
  EXPECT_EQ(m_narrow(40, 100), 0);  // the far room
  EXPECT_EQ(m_narrow.rightCols(60).cast<int>().sum(), 0);
  EXPECT_EQ(m_wide(40, 100), 1);
  // Only pixels of clearance > radius are in the mask.
  const auto& cl = wide.clearance();
  for (int r = 0; r < 80; ++r)
    for (int c = 0; c < 120; ++c)
      if (m_wide(r, c)) {
        EXPECT_GT(cl(r, c), radius);
      }
}

// disc_fits is disc_free at one of each pixel's 3 x 3 samples (offsets -1/3, 0, +1/3 of a
// pixel), on random rasters with square and anisotropic pixels, with and without the clearance
// cached (the bounds that skip the exact test must not change the answer).
TEST(WorldRaster, DiscFitsIsTheExactFootprintTestAtAPixelsSamples) {
  const double cases[][3] = {{0.05, 0.05, 0.25}, {0.1, 0.06, 0.27}, {0.025, 0.04, 0.1}, {0.1, 0.1, 0.0}};
  unsigned seed = 3;
  for (const auto& k : cases) {
    const WorldRaster world(random_raster(40, 50, 0.02, seed++), k[0], k[1], 0.37, -1.1);
    for (int cached = 0; cached < 2; ++cached) {
      if (cached) (void)world.clearance();
      const StateArray fits = world.disc_fits(k[2]);
      const StateArray loose = world.clear_of(k[2]);
      int n = 0, refused = 0, centre_only = 0;
      for (int r = 0; r < world.height(); ++r)
        for (int c = 0; c < world.width(); ++c) {
          bool expected = false;
          for (int a = -1; a <= 1 && !expected; ++a)
            for (int b = -1; b <= 1 && !expected; ++b)
              expected = world.disc_free(world.center_x(c) + a * k[0] / 3.0, world.center_y(r) + b * k[1] / 3.0, k[2]);
          if (k[2] == 0.0) expected = !world.occupied(c, r);
          ASSERT_EQ(fits(r, c) != 0, expected) << "pixel (" << c << ", " << r << "), radius " << k[2];
          n += fits(r, c);
          refused += loose(r, c) && !fits(r, c);
          centre_only += world.disc_free(world.center_x(c), world.center_y(r), k[2]) ? 1 : 0;
        }
      EXPECT_GT(n, 100);
      if (k[2] > 0.0) {
        EXPECT_GT(refused, 0) << "no centre the clearance between pixel centres admits was refused";
        EXPECT_GT(n, centre_only) << "the samples off the centre added no pixel";
      }
    }
  }
}

// A wall with a door in it, at 0.05 m pixels. The loose flood (clearance between pixel centres)
// passes a door narrower than the disc; the exact one passes only doors the disc fits through, to
// within the pixel lattice.
TEST(WorldRaster, DiscReachableMaskPassesOnlyGapsTheDiscFitsThrough) {
  const double res = 0.05;
  auto world_with_gap = [&](int gap_px) {
    StateArray a = StateArray::Zero(80, 120);
    a.col(60).setOnes();
    for (int r = 40 - gap_px / 2; r < 40 - gap_px / 2 + gap_px; ++r) a(r, 60) = 0;
    return WorldRaster(a, res, res);
  };
  // 0.24 m disc, gaps of 9 (0.45 m), 10 (0.5 m) and 11 pixels (0.55 m).
  const double radius = 0.24;
  const WorldRaster g9 = world_with_gap(9), g10 = world_with_gap(10), g11 = world_with_gap(11);
  // Pixel-centre clearance: a centre in the 9-pixel door is 5 pixels (0.25 m) from the posts'
  // centres, > 0.24, so the loose flood goes through a door 3 cm narrower than the disc.
  EXPECT_EQ(g9.reachable_mask(1.0, 2.0, radius)(40, 100), 1);
  EXPECT_EQ(g9.disc_reachable_mask(1.0, 2.0, radius)(40, 100), 0);
  EXPECT_EQ(g9.disc_reachable_mask(1.0, 2.0, radius)(40, 20), 1);
  // 10 pixels = 0.5 m: a 0.48 m disc fits with its centre within 1 cm of the door's middle line,
  // a pixel edge 2.5 cm from the nearest pixel centres, but 0.83 cm from the samples a third of a
  // pixel off them: open. With 0.5 cm of slack each side the band misses every sample, and a
  // 0.5 m disc fits exactly on the middle line only: closed. 11 pixels: the middle pixel's centre
  // is 0.275 m from both posts.
  EXPECT_EQ(g10.disc_reachable_mask(1.0, 2.0, radius)(40, 100), 1);
  EXPECT_EQ(g10.disc_reachable_mask(1.0, 2.0, 0.245)(40, 100), 0);
  EXPECT_EQ(g10.disc_reachable_mask(1.0, 2.0, 0.25)(40, 100), 0);
  EXPECT_EQ(g11.disc_reachable_mask(1.0, 2.0, 0.27)(40, 100), 1);
  EXPECT_EQ(g11.disc_reachable_mask(1.0, 2.0, 0.28)(40, 100), 0);
  // Every reached pixel is one where the disc fits.
  const StateArray m = g11.disc_reachable_mask(1.0, 2.0, 0.27);
  const StateArray fits = g11.disc_fits(0.27);
  for (int r = 0; r < 80; ++r)
    for (int c = 0; c < 120; ++c)
      if (m(r, c)) {
        ASSERT_EQ(fits(r, c), 1);
      }
  EXPECT_THROW(g9.disc_reachable_mask(-0.5, 0.5, 0.1), InvalidArgument);
  EXPECT_THROW(g9.disc_reachable_mask(0.5, kNaN, 0.1), InvalidArgument);
  EXPECT_THROW(g9.disc_reachable_mask(0.5, 0.5, -1.0), InvalidArgument);
  EXPECT_THROW(g9.disc_fits(kNaN), InvalidArgument);
}

TEST(WorldRaster, ReachableMaskValidatesItsStart) {
  const WorldRaster world(StateArray::Zero(10, 10), 0.1, 0.1);
  EXPECT_THROW(world.reachable_mask(-0.5, 0.5, 0.1), InvalidArgument);
  EXPECT_THROW(world.reachable_mask(0.5, kNaN, 0.1), InvalidArgument);
  EXPECT_THROW(world.reachable_mask(0.5, 0.5, -1.0), InvalidArgument);
  // A radius larger than any clearance gives an empty mask rather than an error.
  EXPECT_EQ(world.reachable_mask(0.5, 0.5, 10.0).cast<int>().sum(), 0);
  // Radius 0: every free pixel is reachable in an empty room.
  EXPECT_EQ(world.reachable_mask(0.5, 0.5, 0.0).cast<int>().sum(), 100);
}

TEST(WorldRaster, MaxClearancePointIsTheFreePixelOfGreatestClearance) {
  // A solid left part and a free square room of 29 x 29 pixels (columns 12..40, rows 0..28):
  // its centre pixel (26, 14) is the unique point farthest from walls and border.
  StateArray a = StateArray::Zero(29, 41);
  a.block(0, 0, 29, 12).setOnes();
  const WorldRaster world(a, 0.1, 0.1, 1.0, 2.0);
  const auto [x, y] = world.max_clearance_point();
  EXPECT_FALSE(world.occupied_at(x, y));
  const auto& cl = world.clearance();
  EXPECT_DOUBLE_EQ(cl(world.pixel_y(y), world.pixel_x(x)), cl.maxCoeff());
  EXPECT_NEAR(x, 1.0 + 26.5 * 0.1, 1e-9);
  EXPECT_NEAR(y, 2.0 + 14.5 * 0.1, 1e-9);
}

TEST(WorldRaster, MaxClearancePointOfAFullyOccupiedRasterThrows) {
  const WorldRaster world(StateArray::Ones(5, 5), 0.1, 0.1);
  EXPECT_THROW(world.max_clearance_point(), InvalidArgument);
  EXPECT_EQ(world.occupied_count(), 25);
}

TEST(WorldRaster, ReachableFreeIsTheSweptFreeSpaceOfTheStartRoom) {
  // 6 m x 4 m at 0.05 m, wall at column 60 with a 0.45 m gap (too narrow for radius 0.25).
  StateArray a = StateArray::Zero(80, 120);
  a.col(60).setOnes();
  for (int r = 36; r < 45; ++r) a(r, 60) = 0;
  const WorldRaster world(a, 0.05, 0.05);
  const StateArray free = world.reachable_free(1.0, 2.0, 0.25);
  // The free pixels of the left room along the walls and the border are included...
  EXPECT_EQ(free(40, 0), 1);
  EXPECT_EQ(free(0, 30), 1);
  EXPECT_EQ(free(20, 59), 1);
  // ...all of it but the four corners a disc cannot sweep (r^2 (1 - pi/4) each, ~5.4 pixels)...
  const int left = free.leftCols(60).cast<int>().sum();
  EXPECT_LT(left, 60 * 80);
  EXPECT_GE(left, 60 * 80 - 4 * 8);
  // ...and none behind the wall, beyond the gap's own pixels reached through it.
  EXPECT_EQ(free.rightCols(55).cast<int>().sum(), 0);
  for (int r = 0; r < 80; ++r)
    for (int c = 0; c < 120; ++c)
      if (free(r, c)) {
        EXPECT_FALSE(world.occupied(c, r));
      }
}

TEST(WorldRaster, FreeRunIsTheLargestSafeJumpFromAnyPointOfAPixel) {
  // Brute force over every pixel: a run (> 0) plus the two half diagonals stays below the
  // distance to every occupied pixel centre and to every centre of the solid border around the
  // raster, and one more pixel of run would not (unless the run is at its cap).
  for (unsigned seed : {5u, 6u}) {
    const int h = 21, w = 35;
    const WorldRaster world(random_raster(h, w, seed == 5 ? 0.01 : 0.0, seed), 0.1, 0.05);
    const auto& run = world.free_run();
    ASSERT_EQ(run.rows(), h);
    ASSERT_EQ(run.cols(), w);
    for (int py = 0; py < h; ++py) {
      for (int px = 0; px < w; ++px) {
        const double nearest = nearest_occupied(world, px, py, 1.0, 1.0);  // in pixel units
        const double r = run(py, px);
        if (r > 0) {
          EXPECT_LT(r + std::sqrt(2.0), nearest) << "pixel (" << px << ", " << py << ")";
        }
        if (r < WorldRaster::kMaxFreeRun) {
          EXPECT_GE(r + 1.0 + std::sqrt(2.0), nearest - 1e-5) << "pixel (" << px << ", " << py << ")";
        }
      }
    }
  }
}
