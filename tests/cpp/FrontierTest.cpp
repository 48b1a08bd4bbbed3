// Frontier extraction: known shapes give known groups and representatives; the frontier cells
// match their definition on random maps.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <utility>

#include "hybridmap/Frontier.hpp"
#include "hybridmap/SuperGrid.hpp"

using hybridmap::Cell;
using hybridmap::extract_frontiers;
using hybridmap::extract_grid_frontiers;
using hybridmap::FrontierGroup;
using hybridmap::FrontierParams;
using hybridmap::GridKey;
using hybridmap::InvalidArgument;
using hybridmap::LogOddsArray;
using hybridmap::Patch;
using hybridmap::Rect;
using hybridmap::SensorModel;
using hybridmap::SuperGrid;

namespace {

constexpr float kFree = -1.0f;
constexpr float kOcc = 2.0f;
constexpr float kUnknown = 0.0f;

Patch make_patch(int cols, int rows, float fill, Cell origin = Cell{0, 0}) {
  Patch p;
  p.origin = origin;
  p.data = LogOddsArray::Constant(rows, cols, fill);
  return p;
}

void fill_rect(Patch& p, int c0, int r0, int c1, int r1, float v) {  // inclusive
  for (int r = r0; r <= r1; ++r)
    for (int c = c0; c <= c1; ++c) p.data(r, c) = v;
}

std::set<std::pair<long long, long long>> as_set(const std::vector<Cell>& cells) {
  std::set<std::pair<long long, long long>> s;
  for (const Cell& c : cells) s.insert({c.x, c.y});
  return s;
}

bool adjacent8(const Cell& a, const Cell& b) { return a != b && std::abs(a.x - b.x) <= 1 && std::abs(a.y - b.y) <= 1; }

/// The cell of the group nearest to (mx, my), ties to the first in row-major order.
Cell nearest_row_major(const FrontierGroup& g, double mx, double my) {
  std::vector<Cell> cells = g.cells;
  std::sort(cells.begin(), cells.end(),
            [](const Cell& a, const Cell& b) { return a.y != b.y ? a.y < b.y : a.x < b.x; });
  Cell best = cells.front();
  double best_d = std::numeric_limits<double>::infinity();
  for (const Cell& c : cells) {
    const double d = std::hypot(c.x - mx, c.y - my);
    if (d < best_d - 1e-12) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

}  // namespace

TEST(Frontier, FreeSquareInUnknownGivesOneRingGroup) {
  Patch p = make_patch(20, 20, kUnknown);
  fill_rect(p, 5, 5, 14, 14, kFree);
  const auto groups = extract_frontiers(p, SensorModel());
  ASSERT_EQ(groups.size(), 1u);
  // The ring: the square's boundary cells, 4 * 10 - 4.
  EXPECT_EQ(groups[0].size(), 36u);
  for (const Cell& c : groups[0].cells) {
    EXPECT_TRUE(c.x == 5 || c.x == 14 || c.y == 5 || c.y == 14) << c.x << "," << c.y;
  }
  EXPECT_DOUBLE_EQ(groups[0].mean_x, 9.5);
  EXPECT_DOUBLE_EQ(groups[0].mean_y, 9.5);
  ASSERT_EQ(groups[0].representatives.size(), 1u);
}

TEST(Frontier, CellsAreInRowMajorOrder) {
  Patch p = make_patch(20, 20, kUnknown);
  fill_rect(p, 3, 4, 12, 9, kFree);
  const auto groups = extract_frontiers(p, SensorModel());
  ASSERT_EQ(groups.size(), 1u);
  const auto& cells = groups[0].cells;
  for (std::size_t i = 1; i < cells.size(); ++i) {
    const bool ordered = cells[i - 1].y < cells[i].y || (cells[i - 1].y == cells[i].y && cells[i - 1].x < cells[i].x);
    EXPECT_TRUE(ordered) << i;
  }
}

TEST(Frontier, SingleRepresentativeIsTheGroupCellNearestItsMean) {
  Patch p = make_patch(30, 20, kUnknown);
  // An L-shaped free region: its frontier mean is off the ring.
  fill_rect(p, 2, 2, 20, 6, kFree);
  fill_rect(p, 2, 2, 7, 16, kFree);
  const auto groups = extract_frontiers(p, SensorModel());
  ASSERT_EQ(groups.size(), 1u);
  const FrontierGroup& g = groups[0];
  ASSERT_EQ(g.representatives.size(), 1u);
  const Cell expected = nearest_row_major(g, g.mean_x, g.mean_y);
  EXPECT_EQ(g.representatives[0], expected);
}

TEST(Frontier, TwoSeparatedBlobsGiveTwoGroupsOrderedByFirstCell) {
  Patch p = make_patch(30, 20, kUnknown);
  fill_rect(p, 18, 2, 22, 6, kFree);  // lower, right
  fill_rect(p, 2, 10, 6, 14, kFree);  // upper, left
  const auto groups = extract_frontiers(p, SensorModel());
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].cells.front(), (Cell{18, 2}));
  EXPECT_EQ(groups[1].cells.front(), (Cell{2, 10}));
  EXPECT_EQ(groups[0].size(), 16u);
  EXPECT_EQ(groups[1].size(), 16u);
  for (const Cell& c : groups[0].cells) EXPECT_GE(c.x, 18);
  for (const Cell& c : groups[1].cells) EXPECT_LE(c.x, 6);
}

TEST(Frontier, DiagonalNeighboursJoinOneGroup) {
  Patch p = make_patch(10, 10, kUnknown);
  for (int i = 1; i <= 6; ++i) p.data(i, i) = kFree;  // a diagonal line of free cells
  const auto groups = extract_frontiers(p, SensorModel());
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].size(), 6u);
}

TEST(Frontier, GroupSmallerThanMinSizeIsDropped) {
  Patch p = make_patch(20, 20, kUnknown);
  fill_rect(p, 2, 2, 3, 2, kFree);      // 2 cells
  fill_rect(p, 10, 10, 14, 14, kFree);  // ring of 16
  FrontierParams params;
  params.min_size = 3;
  auto groups = extract_frontiers(p, SensorModel(), params);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].size(), 16u);
  params.min_size = 2;
  groups = extract_frontiers(p, SensorModel(), params);
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].size(), 2u);
  params.min_size = 17;
  EXPECT_TRUE(extract_frontiers(p, SensorModel(), params).empty());
}

TEST(Frontier, OnlyFreeCellsNextToUnknownAreFrontier) {
  Patch p = make_patch(12, 12, kUnknown);
  fill_rect(p, 2, 2, 9, 9, kFree);
  fill_rect(p, 2, 2, 9, 2, kOcc);  // bottom row occupied: walls next to unknown are no frontier
  p.data(5, 2) = -0.1f;            // uncertain (p ~ 0.475): neither free nor occupied
  FrontierParams params;
  params.min_size = 1;
  const auto groups = extract_frontiers(p, SensorModel(), params);
  std::set<std::pair<long long, long long>> s;
  for (const auto& g : groups) {
    const auto cells = as_set(g.cells);
    s.insert(cells.begin(), cells.end());
  }
  for (const auto& c : s) EXPECT_NE(c.second, 2) << "occupied cell reported";
  EXPECT_EQ(s.count({2, 5}), 0u) << "uncertain cell reported";
  // Row 3 is next to the occupied row only, except its ends, which touch unknown cells.
  EXPECT_EQ(s.count({5, 3}), 0u);
  EXPECT_EQ(s.count({2, 3}), 1u);
  // The uncertain cell splits the left column: {(2,3), (2,4)} is a group of its own.
  ASSERT_EQ(groups.size(), 2u);
  EXPECT_EQ(groups[0].size(), 2u);
}

TEST(Frontier, KnownMapHasNoFrontiers) {
  Patch p = make_patch(15, 15, kFree);  // fully free, patch border is not unknown
  EXPECT_TRUE(extract_frontiers(p, SensorModel()).empty());
  fill_rect(p, 0, 0, 14, 0, kOcc);
  EXPECT_TRUE(extract_frontiers(p, SensorModel()).empty());
}

TEST(Frontier, RegionRestrictsCellsButNeighboursAreReadFromTheHalo) {
  // Unknown everywhere except a free block whose left edge touches the region's left edge.
  Patch p = make_patch(20, 20, kUnknown);
  fill_rect(p, 5, 5, 14, 14, kFree);
  const Rect region{5, 5, 10, 10};  // exactly the free block
  const auto groups = extract_frontiers(p, SensorModel(), region);
  ASSERT_EQ(groups.size(), 1u);
  // The block's border cells see unknown cells in the halo, so they are frontier cells.
  EXPECT_EQ(groups[0].size(), 36u);

  // A region that covers only the left half of the block gets only its cells.
  const auto half = extract_frontiers(p, SensorModel(), Rect{0, 0, 10, 20});
  ASSERT_EQ(half.size(), 1u);
  for (const Cell& c : half[0].cells) EXPECT_LT(c.x, 10);
  EXPECT_EQ(half[0].size(), 5u + 5u + 8u);  // bottom row 5, top row 5, left column 8 more
}

TEST(Frontier, FreeCellsInTheHaloAreNotFrontierCells) {
  Patch p = make_patch(12, 12, kFree);
  // Unknown strip at the far left of the halo: halo cells next to it are not counted, and the
  // region's cells (which do not touch it) are not frontier cells.
  fill_rect(p, 0, 0, 0, 11, kUnknown);
  const Rect region{2, 0, 10, 12};
  EXPECT_TRUE(extract_frontiers(p, SensorModel(), region).empty());
  // Moving the region one column left makes column 1 (adjacent to the strip) count.
  FrontierParams params;
  params.min_size = 1;
  const auto groups = extract_frontiers(p, SensorModel(), Rect{1, 0, 11, 12}, params);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].size(), 12u);
  for (const Cell& c : groups[0].cells) EXPECT_EQ(c.x, 1);
}

TEST(Frontier, CellsAreGlobalAndFollowThePatchOrigin) {
  Patch p = make_patch(10, 10, kUnknown, Cell{-100, 50});
  fill_rect(p, 3, 3, 6, 6, kFree);
  const auto groups = extract_frontiers(p, SensorModel());
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].cells.front(), (Cell{-97, 53}));
  EXPECT_DOUBLE_EQ(groups[0].mean_x, -95.5);
  EXPECT_DOUBLE_EQ(groups[0].mean_y, 54.5);
  const auto r = groups[0].representatives[0];
  EXPECT_TRUE(r.x >= -97 && r.x <= -94 && r.y >= 53 && r.y <= 56);
}

TEST(Frontier, KRepresentativesSplitALineIntoClusters) {
  Patch p = make_patch(24, 5, kUnknown);
  fill_rect(p, 1, 2, 20, 2, kFree);  // a free line of 20 cells: all frontier
  FrontierParams params;
  params.k = 2;
  const auto groups = extract_frontiers(p, SensorModel(), params);
  ASSERT_EQ(groups.size(), 1u);
  ASSERT_EQ(groups[0].representatives.size(), 2u);
  // Lloyd on 20 evenly spaced points converges to the two halves' means 5.5 and 15.5 -> cells
  // 5 (tie 5/6 to row-major first) and 15.
  std::vector<long long> xs{groups[0].representatives[0].x, groups[0].representatives[1].x};
  std::sort(xs.begin(), xs.end());
  EXPECT_EQ(xs[0], 5);
  EXPECT_EQ(xs[1], 15);
  for (const Cell& r : groups[0].representatives) EXPECT_EQ(r.y, 2);
}

TEST(Frontier, KIsCappedByTheGroupSizeAndRepresentativesAreDistinctGroupCells) {
  Patch p = make_patch(10, 10, kUnknown);
  fill_rect(p, 2, 2, 4, 2, kFree);  // 3 cells
  FrontierParams params;
  params.k = 10;
  const auto groups = extract_frontiers(p, SensorModel(), params);
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].representatives.size(), 3u);
  EXPECT_EQ(as_set(groups[0].representatives), as_set(groups[0].cells));
}

TEST(Frontier, RandomMapsMatchTheDefinitionAndGroupsAreComponents) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> pick(0, 2);
  const SensorModel model;
  for (int trial = 0; trial < 20; ++trial) {
    Patch p = make_patch(25, 18, kUnknown, Cell{trial, -trial});
    for (int r = 0; r < 18; ++r)
      for (int c = 0; c < 25; ++c) {
        const int v = pick(rng);
        p.data(r, c) = v == 0 ? kUnknown : (v == 1 ? kFree : kOcc);
      }
    const Rect region{2, 3, 20, 12};
    FrontierParams params;
    params.min_size = 1;
    params.k = 2;
    const auto groups = extract_frontiers(p, model, region, params);
    // Brute-force frontier set.
    std::set<std::pair<long long, long long>> expected;
    for (int r = region.y0; r < region.y0 + region.height; ++r)
      for (int c = region.x0; c < region.x0 + region.width; ++c) {
        if (!model.is_free(p.data(r, c))) continue;
        bool unknown = false;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            const int rr = r + dr, cc = c + dc;
            if ((dr || dc) && rr >= 0 && rr < 18 && cc >= 0 && cc < 25 && p.data(rr, cc) == 0.0f) unknown = true;
          }
        if (unknown) expected.insert({p.origin.x + c, p.origin.y + r});
      }
    std::set<std::pair<long long, long long>> got;
    for (const auto& g : groups) {
      for (const Cell& c : g.cells) EXPECT_TRUE(got.insert({c.x, c.y}).second) << "cell in two groups";
      for (const Cell& rep : g.representatives) EXPECT_EQ(as_set(g.cells).count({rep.x, rep.y}), 1u);
    }
    EXPECT_EQ(got, expected);
    // Different groups are never 8-adjacent.
    for (std::size_t i = 0; i < groups.size(); ++i)
      for (std::size_t j = i + 1; j < groups.size(); ++j)
        for (const Cell& a : groups[i].cells)
          for (const Cell& b : groups[j].cells) ASSERT_FALSE(adjacent8(a, b));
    // Groups come ordered by their first row-major cell.
    for (std::size_t i = 1; i < groups.size(); ++i) {
      const Cell a = groups[i - 1].cells.front(), b = groups[i].cells.front();
      EXPECT_TRUE(a.y < b.y || (a.y == b.y && a.x < b.x));
    }
  }
}

TEST(Frontier, SameInputGivesSameOutput) {
  Patch p = make_patch(30, 30, kUnknown);
  fill_rect(p, 3, 3, 25, 12, kFree);
  fill_rect(p, 10, 12, 14, 27, kFree);
  FrontierParams params;
  params.k = 3;
  const auto a = extract_frontiers(p, SensorModel(), params);
  const auto b = extract_frontiers(p, SensorModel(), params);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].cells, b[i].cells);
    EXPECT_EQ(a[i].representatives, b[i].representatives);
  }
}

TEST(Frontier, GridFrontiersSeeUnobservedNeighbourGrids) {
  SuperGrid sg(9, 0.1);
  // Grid (0, 0) all free; its neighbours do not exist, so its whole edge ring is frontier.
  for (int y = 0; y < 9; ++y)
    for (int x = 0; x < 9; ++x) sg.set(Cell{x, y}, kFree);
  auto groups = extract_grid_frontiers(sg, GridKey{0, 0});
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].size(), 32u);
  // Observing the east neighbour's first column removes the east edge (but for its corners,
  // which still touch unknown cells diagonally).
  for (int y = -1; y <= 9; ++y) sg.set(Cell{9, y}, kOcc);
  groups = extract_grid_frontiers(sg, GridKey{0, 0});
  ASSERT_EQ(groups.size(), 1u);
  EXPECT_EQ(groups[0].size(), 32u - 9u + 2u);
  // Cells of the neighbour grid never appear.
  for (const Cell& c : groups[0].cells) EXPECT_TRUE(c.x >= 0 && c.x < 9 && c.y >= 0 && c.y < 9);
}

TEST(Frontier, InvalidArgumentsThrow) {
  Patch p = make_patch(10, 10, kUnknown);
  FrontierParams params;
  params.min_size = 0;
  EXPECT_THROW(extract_frontiers(p, SensorModel(), params), InvalidArgument);
  params = FrontierParams();
  params.k = 0;
  EXPECT_THROW(extract_frontiers(p, SensorModel(), params), InvalidArgument);
  params = FrontierParams();
  params.kmeans_iterations = -1;
  EXPECT_THROW(extract_frontiers(p, SensorModel(), params), InvalidArgument);
  EXPECT_THROW(extract_frontiers(p, SensorModel(), Rect{5, 0, 6, 10}), InvalidArgument);
  EXPECT_THROW(extract_frontiers(p, SensorModel(), Rect{-1, 0, 5, 5}), InvalidArgument);
  EXPECT_THROW(extract_frontiers(p, SensorModel(), Rect{0, 0, 5, -1}), InvalidArgument);
  EXPECT_NO_THROW(extract_frontiers(p, SensorModel(), Rect{10, 10, 0, 0}));
  try {
    params = FrontierParams();
    params.k = 0;
    params.validate();
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("k = 0"), std::string::npos);
  }
}
