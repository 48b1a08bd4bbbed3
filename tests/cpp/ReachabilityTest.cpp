#include "hybridmap/Reachability.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hybridmap/DistanceTransform.hpp"

using hybridmap::InvalidArgument;
using hybridmap::ReachableReference;
using hybridmap::StateArray;
using hybridmap::WorldRaster;

namespace {

StateArray random_raster(int h, int w, double p_occ, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution occ(p_occ);
  StateArray a(h, w);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) a(r, c) = occ(rng) ? 1 : 0;
  return a;
}

// The reference as its definition states it: the exact distance transform of the reachable
// centres thresholded at the radius, then every cell's 3 x 3 samples tested one by one.
StateArray brute_reference(const WorldRaster& w, double cell, double radius, double x, double y, std::int64_t* gx0,
                           std::int64_t* gy0) {
  const StateArray reach = w.disc_reachable_mask(x, y, radius);
  const auto d = hybridmap::distance_transform(reach, w.res_x(), w.res_y(), false);
  *gx0 = static_cast<std::int64_t>(std::floor(w.origin_x() / cell));
  *gy0 = static_cast<std::int64_t>(std::floor(w.origin_y() / cell));
  const auto gx1 = static_cast<std::int64_t>(std::ceil((w.origin_x() + w.width_m()) / cell));
  const auto gy1 = static_cast<std::int64_t>(std::ceil((w.origin_y() + w.height_m()) / cell));
  StateArray out = StateArray::Zero(gy1 - *gy0, gx1 - *gx0);
  const double f[3] = {0.1, 0.5, 0.9};
  for (std::int64_t j = 0; j < out.rows(); ++j)
    for (std::int64_t i = 0; i < out.cols(); ++i) {
      bool ok = true;
      for (double fy : f)
        for (double fx : f) {
          const auto px = static_cast<std::int64_t>(std::floor(((*gx0 + i + fx) * cell - w.origin_x()) / w.res_x()));
          const auto py = static_cast<std::int64_t>(std::floor(((*gy0 + j + fy) * cell - w.origin_y()) / w.res_y()));
          if (w.occupied(px, py)) ok = false;
          if (ok && fx == 0.5 && fy == 0.5 && !(d(py, px) <= radius)) ok = false;
        }
      out(j, i) = ok ? 1 : 0;
    }
  return out;
}

}  // namespace

// The band-limited computation equals the definition on random rasters, pixel sizes and cells.
TEST(Reachability, EqualsTheDistanceTransformDefinition) {
  const double params[][5] = {
      // res_x, res_y, cell, radius, origin
      {0.05, 0.05, 0.07, 0.25, 0.0},   {0.025, 0.025, 0.05, 0.25, -3.13}, {0.1, 0.1, 0.07, 0.3, 1.7},
      {0.031, 0.029, 0.07, 0.25, 0.0}, {0.05, 0.05, 0.1, 0.0, -0.5},
  };
  unsigned seed = 1;
  for (const auto& p : params) {
    const WorldRaster w(random_raster(90, 120, 0.02, seed++), p[0], p[1], p[4], -p[4]);
    const auto [sx, sy] = w.max_clearance_point();
    const ReachableReference ref = hybridmap::reachable_reference(w, p[2], p[3], sx, sy);
    std::int64_t gx0 = 0, gy0 = 0;
    const StateArray expected = brute_reference(w, p[2], p[3], sx, sy, &gx0, &gy0);
    EXPECT_EQ(ref.origin_x, gx0);
    EXPECT_EQ(ref.origin_y, gy0);
    ASSERT_EQ(ref.mask.rows(), expected.rows());
    ASSERT_EQ(ref.mask.cols(), expected.cols());
    EXPECT_EQ((ref.mask != expected).count(), 0) << "res " << p[0] << " cell " << p[2];
    EXPECT_EQ(ref.count, static_cast<std::int64_t>(expected.cast<std::int64_t>().sum()));
    EXPECT_GT(ref.count, 0);
  }
}

// A room behind a gap narrower than the disc is not reference space; through a wide gap it is.
TEST(Reachability, RoomBehindANarrowGapIsNotReachable) {
  // 10 x 4 m at 0.05 m: a wall at x = 5 m with a gap of 0.4 m (narrow) or 0.8 m (wide).
  for (const double gap : {0.4, 0.8}) {
    StateArray occ = StateArray::Zero(80, 200);
    for (int r = 0; r < 80; ++r)
      for (int c = 99; c < 101; ++c) occ(r, c) = 1;
    const int g = static_cast<int>(std::lround(gap / 0.05));
    for (int r = 40 - g / 2; r < 40 - g / 2 + g; ++r) occ(r, 99) = occ(r, 100) = 0;
    const WorldRaster w(occ, 0.05, 0.05);
    const ReachableReference ref = hybridmap::reachable_reference(w, 0.1, 0.25, 2.0, 2.0);
    std::int64_t right = 0;
    for (std::int64_t j = 0; j < ref.mask.rows(); ++j)
      for (std::int64_t i = 60; i < ref.mask.cols(); ++i) right += ref.mask(j, i);
    if (gap < 0.5) {
      EXPECT_EQ(right, 0) << "gap " << gap;
    } else {
      EXPECT_GT(right, 1000) << "gap " << gap;
    }
  }
}

TEST(Reachability, RejectsBadCellRadiusAndStart) {
  const WorldRaster w(StateArray::Zero(20, 20), 0.05, 0.05);
  EXPECT_THROW(hybridmap::reachable_reference(w, 0.0, 0.25, 0.5, 0.5), InvalidArgument);
  EXPECT_THROW(hybridmap::reachable_reference(w, std::nan(""), 0.25, 0.5, 0.5), InvalidArgument);
  EXPECT_THROW(hybridmap::reachable_reference(w, 0.07, -1.0, 0.5, 0.5), InvalidArgument);
  EXPECT_THROW(hybridmap::reachable_reference(w, 0.07, 0.25, 5.0, 0.5), InvalidArgument);
}
