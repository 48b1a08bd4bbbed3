// Cost matrix among tour candidates: every entry equals a whole-patch search's cost; cells outside
// the patch give inf rows and columns; snapping finds the nearest traversable cell in a disc.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hybridmap/CostMatrix.hpp"

using namespace hybridmap;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const SensorModel kModel;
const LogOdds kFree = kModel.clamp_min();
const LogOdds kOcc = kModel.clamp_max();

Patch random_patch(std::mt19937& rng, int w, int h, Cell origin) {
  Patch p;
  p.origin = origin;
  p.data = LogOddsArray::Constant(h, w, kFree);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double x = u(rng);
      p.data(r, c) = x < 0.06 ? kOcc : x < 0.1 ? 0.0f : kFree;
    }
  return p;
}

std::vector<Cell> random_cells(std::mt19937& rng, const Patch& p, int k) {
  std::uniform_int_distribution<int> cx(0, static_cast<int>(p.width()) - 1), cy(0, static_cast<int>(p.height()) - 1);
  std::vector<Cell> out;
  for (int i = 0; i < k; ++i) out.push_back(Cell{p.origin.x + cx(rng), p.origin.y + cy(rng)});
  return out;
}

PlannerParams params(double w_turn, bool bucket) {
  PlannerParams prm;
  prm.robot_radius = 0.1;
  prm.w_turn = w_turn;
  prm.bucket_queue = bucket;
  return prm;
}

}  // namespace

TEST(CostMatrix, EveryEntryEqualsAWholePatchSearch) {
  std::mt19937 rng(7);
  int finite = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const Patch p = random_patch(rng, 30, 24, Cell{-5, 11});
    const double w_turn = trial % 3 == 0 ? 0.0 : 0.05;
    LocalPlanner pl(p, kModel, 0.07, params(w_turn, trial % 2 == 0));
    const std::vector<Cell> cells = snap_to_traversable(pl, random_cells(rng, p, 6), 4);
    const DoubleArray m = cost_matrix(pl, cells, cells);
    ASSERT_EQ(m.rows(), 6);
    ASSERT_EQ(m.cols(), 6);
    for (std::size_t i = 0; i < cells.size(); ++i) {
      LocalPlanner whole(p, kModel, 0.07, params(w_turn, trial % 2 == 0));
      whole.search(cells[i]);
      for (std::size_t j = 0; j < cells.size(); ++j) {
        const double want = whole.cost(cells[j]);
        const double got = m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
        if (std::isinf(want)) {
          EXPECT_TRUE(std::isinf(got)) << trial << " " << i << " " << j;
        } else {
          EXPECT_NEAR(got, want, 1e-9) << trial << " " << i << " " << j;
          ++finite;
        }
      }
    }
  }
  EXPECT_GT(finite, 12 * 36 / 2);  // most pairs are connected: the check is not vacuous
}

TEST(CostMatrix, CellsOutsideThePatchGiveInfRowsAndColumns) {
  std::mt19937 rng(3);
  const Patch p = random_patch(rng, 20, 20, Cell{0, 0});
  LocalPlanner pl(p, kModel, 0.07, params(0.05, true));
  const std::vector<Cell> inside = snap_to_traversable(pl, {Cell{5, 5}, Cell{14, 12}}, 5);
  const std::vector<Cell> sources = {inside[0], Cell{-3, 4}, inside[1]};
  const std::vector<Cell> targets = {inside[1], Cell{25, 2}, inside[0]};
  const DoubleArray m = cost_matrix(pl, sources, targets);
  for (int j = 0; j < 3; ++j) EXPECT_TRUE(std::isinf(m(1, j)));
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(std::isinf(m(i, 1)));
  EXPECT_TRUE(std::isfinite(m(0, 0)));
  EXPECT_DOUBLE_EQ(m(0, 2), 0.0);  // a cell to itself
  EXPECT_DOUBLE_EQ(m(2, 0), 0.0);
}

TEST(CostMatrix, AWalledOffTargetReadsInf) {
  Patch p;
  p.origin = Cell{0, 0};
  p.data = LogOddsArray::Constant(20, 30, kFree);
  p.data.col(15) = kOcc;  // a wall across the whole patch
  LocalPlanner pl(p, kModel, 0.07, params(0.05, true));
  const DoubleArray m = cost_matrix(pl, {Cell{3, 10}, Cell{25, 10}}, {Cell{6, 4}, Cell{27, 15}});
  EXPECT_TRUE(std::isfinite(m(0, 0)));
  EXPECT_TRUE(std::isinf(m(0, 1)));
  EXPECT_TRUE(std::isinf(m(1, 0)));
  EXPECT_TRUE(std::isfinite(m(1, 1)));
}

TEST(SnapToTraversable, TheNearestTraversableCellOfTheDisc) {
  std::mt19937 rng(11);
  const Patch p = random_patch(rng, 25, 25, Cell{2, -4});
  LocalPlanner pl(p, kModel, 0.07, params(0.0, true));
  const std::vector<Cell> cells = random_cells(rng, p, 40);
  std::vector<std::uint8_t> found;
  const std::vector<Cell> snapped = snap_to_traversable(pl, cells, 3, &found);
  ASSERT_EQ(found.size(), cells.size());
  const StateArray& trav = pl.traversable();
  for (std::size_t k = 0; k < cells.size(); ++k) {
    // Brute force over the whole patch: the least squared distance to a traversable cell.
    long best = -1;
    for (int r = 0; r < 25; ++r)
      for (int c = 0; c < 25; ++c) {
        if (trav(r, c) == 0) continue;
        const long dx = c + p.origin.x - cells[k].x, dy = r + p.origin.y - cells[k].y;
        if (best < 0 || dx * dx + dy * dy < best) best = dx * dx + dy * dy;
      }
    if (best >= 0 && best <= 9) {
      ASSERT_EQ(found[k], 1);
      const long dx = snapped[k].x - cells[k].x, dy = snapped[k].y - cells[k].y;
      EXPECT_EQ(dx * dx + dy * dy, best);
      EXPECT_EQ(trav(snapped[k].y - p.origin.y, snapped[k].x - p.origin.x), 1);
    } else {
      EXPECT_EQ(found[k], 0);
      EXPECT_EQ(snapped[k], cells[k]);
    }
  }
}

TEST(SnapToTraversable, ACellOutsideThePatchSnapsOnlyWithinTheDisc) {
  Patch p;
  p.origin = Cell{0, 0};
  p.data = LogOddsArray::Constant(10, 10, kFree);
  LocalPlanner pl(p, kModel, 0.07, params(0.0, true));
  std::vector<std::uint8_t> found;
  const std::vector<Cell> s = snap_to_traversable(pl, {Cell{-2, 5}, Cell{-9, 5}}, 3, &found);
  EXPECT_EQ(found[0], 1);
  EXPECT_EQ(s[0], (Cell{0, 5}));
  EXPECT_EQ(found[1], 0);
  EXPECT_THROW(snap_to_traversable(pl, s, -1), InvalidArgument);
}
