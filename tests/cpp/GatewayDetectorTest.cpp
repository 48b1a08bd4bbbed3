// Gateway detection (paper §II-C) on super grids built cell by cell.
#include <gtest/gtest.h>

#include <random>

#include "hybridmap/GatewayDetector.hpp"
#include "hybridmap/SuperGrid.hpp"

using namespace hybridmap;

namespace {

constexpr int kN = 49;
constexpr double kCell = 0.07;

/// Sets every cell of the inclusive global rectangle [x0, x1] x [y0, y1].
void fill(SuperGrid& sg, CellIndex x0, CellIndex y0, CellIndex x1, CellIndex y1, LogOdds v) {
  for (CellIndex y = y0; y <= y1; ++y)
    for (CellIndex x = x0; x <= x1; ++x) sg.set(Cell{x, y}, v);
}

LogOdds free_value(const SuperGrid& sg) { return sg.model().clamp_min(); }
LogOdds occupied_value(const SuperGrid& sg) { return sg.model().clamp_max(); }

/// Fills grids (kx0..kx1, ky0..ky1) with occupied cells.
void solid_grids(SuperGrid& sg, int kx0, int ky0, int kx1, int ky1) {
  fill(sg, static_cast<CellIndex>(kx0) * kN, static_cast<CellIndex>(ky0) * kN, static_cast<CellIndex>(kx1 + 1) * kN - 1,
       static_cast<CellIndex>(ky1 + 1) * kN - 1, occupied_value(sg));
}

std::vector<Gateway> on_edge(const std::vector<Gateway>& gs, Edge e) {
  std::vector<Gateway> out;
  for (const auto& g : gs)
    if (g.edge == e) out.push_back(g);
  return out;
}

}  // namespace

TEST(GatewayDetector, CorridorAcrossAnEdgeGivesOneGatewayPerSideWithEqualSpans) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 10, 0, 19, 2 * kN - 1, free_value(sg));  // vertical corridor through both grids
  const auto lower = detect_gateways(sg, GridKey{0, 0});
  const auto upper = detect_gateways(sg, GridKey{0, 1});
  ASSERT_EQ(lower.size(), 1u);  // the south end leads into an unobserved grid: no gateway there
  ASSERT_EQ(upper.size(), 1u);
  EXPECT_EQ(lower[0].edge, Edge::North);
  EXPECT_EQ(upper[0].edge, Edge::South);
  EXPECT_EQ(lower[0].first, 10);
  EXPECT_EQ(lower[0].last, 19);
  EXPECT_EQ(upper[0].first, lower[0].first);
  EXPECT_EQ(upper[0].last, lower[0].last);
  EXPECT_DOUBLE_EQ(lower[0].center_x, upper[0].center_x);
  EXPECT_DOUBLE_EQ(lower[0].center_y, upper[0].center_y);
}

TEST(GatewayDetector, WidthAndCentreAreExact) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 10, 0, 19, 2 * kN - 1, free_value(sg));
  const auto g = detect_gateways(sg, GridKey{0, 0}).at(0);
  EXPECT_EQ(g.cells(), 10);
  EXPECT_NEAR(g.width, 10 * kCell, 1e-12);
  EXPECT_NEAR(g.center_x, 15 * kCell, 1e-12);  // cells 10..19 span x in [0.70, 1.40)
  EXPECT_NEAR(g.center_y, kN * kCell, 1e-12);  // on the line y = 49 * 0.07 between the grids
  EXPECT_EQ(g.key, (GridKey{0, 0}));
}

TEST(GatewayDetector, WallJustBeyondTheEdgeInTheNeighbourGridGivesNoGateway) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 10, 0, 19, 2 * kN - 1, free_value(sg));
  fill(sg, 10, kN + 2, 19, kN + 2, occupied_value(sg));  // wall 3 cells into the upper grid
  EXPECT_TRUE(detect_gateways(sg, GridKey{0, 0}).empty());
  EXPECT_TRUE(detect_gateways(sg, GridKey{0, 1}).empty());
}

TEST(GatewayDetector, WallJustOutsideTheLookaheadDoesNotBlock) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 10, 0, 19, 2 * kN - 1, free_value(sg));
  const GatewayParams p;  // lookahead 5: the lower grid checks rows 49..53 of the upper grid
  fill(sg, 10, kN + p.lookahead_cells, 19, kN + p.lookahead_cells, occupied_value(sg));
  EXPECT_EQ(detect_gateways(sg, GridKey{0, 0}, p).size(), 1u);
  // The upper grid looks 5 cells inward (rows 50..54) and sees the wall in row 54.
  EXPECT_TRUE(detect_gateways(sg, GridKey{0, 1}, p).empty());
}

TEST(GatewayDetector, UnknownBeyondTheEdgeGivesNoGateway) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 0);
  fill(sg, 10, 0, 19, kN - 1, free_value(sg));  // the corridor reaches the north edge; nothing beyond
  EXPECT_TRUE(detect_gateways(sg, GridKey{0, 0}).empty());
  // The same with the neighbour grid allocated but never observed (log-odds 0).
  sg.set(Cell{0, kN + 20}, occupied_value(sg));
  EXPECT_TRUE(sg.has_grid(GridKey{0, 1}));
  EXPECT_TRUE(detect_gateways(sg, GridKey{0, 0}).empty());
}

TEST(GatewayDetector, UncertainCellsBlockLikeOccupiedOnes) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 10, 0, 19, 2 * kN - 1, free_value(sg));
  fill(sg, 10, kN - 3, 19, kN - 3, 0.01f);  // p slightly above 0.5: neither free nor occupied
  EXPECT_TRUE(detect_gateways(sg, GridKey{0, 0}).empty());
}

TEST(GatewayDetector, AllFourEdgesInOrderNorthEastSouthWest) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, -1, -1, 1, 1);
  const LogOdds f = free_value(sg);
  fill(sg, 5, 30, 14, kN + 10, f);   // north: x 5..14
  fill(sg, 30, 20, kN + 10, 30, f);  // east: y 20..30
  fill(sg, 30, -10, 40, 10, f);      // south: x 30..40
  fill(sg, -10, 3, 10, 12, f);       // west: y 3..12
  fill(sg, -10, 40, 10, 47, f);      // west: y 40..47, a second gateway on that edge
  const auto gs = detect_gateways(sg, GridKey{0, 0});
  ASSERT_EQ(gs.size(), 5u);
  EXPECT_EQ(gs[0].edge, Edge::North);
  EXPECT_EQ(gs[0].first, 5);
  EXPECT_EQ(gs[0].last, 14);
  EXPECT_EQ(gs[1].edge, Edge::East);
  EXPECT_EQ(gs[1].first, 20);
  EXPECT_EQ(gs[1].last, 30);
  EXPECT_NEAR(gs[1].center_x, kN * kCell, 1e-12);
  EXPECT_NEAR(gs[1].center_y, 25.5 * kCell, 1e-12);
  EXPECT_EQ(gs[2].edge, Edge::South);
  EXPECT_EQ(gs[2].first, 30);
  EXPECT_EQ(gs[2].last, 40);
  EXPECT_NEAR(gs[2].center_x, 35.5 * kCell, 1e-12);
  EXPECT_NEAR(gs[2].center_y, 0.0, 1e-12);
  EXPECT_EQ(gs[3].edge, Edge::West);
  EXPECT_EQ(gs[3].first, 3);
  EXPECT_EQ(gs[3].last, 12);
  EXPECT_NEAR(gs[3].center_x, 0.0, 1e-12);
  EXPECT_NEAR(gs[3].center_y, 8.0 * kCell, 1e-12);
  EXPECT_EQ(gs[4].edge, Edge::West);
  EXPECT_EQ(gs[4].first, 40);
  EXPECT_EQ(gs[4].last, 47);
}

TEST(GatewayDetector, FacingGatewaysOfNeighboursMatchOnEveryEdge) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, -1, -1, 1, 1);
  const LogOdds f = free_value(sg);
  fill(sg, 5, 30, 14, kN + 10, f);
  fill(sg, 30, 20, kN + 10, 30, f);
  fill(sg, 30, -10, 40, 10, f);
  fill(sg, -10, 3, 10, 12, f);
  const struct {
    Edge edge;
    GridKey neighbour;
  } cases[] = {{Edge::North, {0, 1}}, {Edge::East, {1, 0}}, {Edge::South, {0, -1}}, {Edge::West, {-1, 0}}};
  const auto mine = detect_gateways(sg, GridKey{0, 0});
  for (const auto& c : cases) {
    SCOPED_TRACE(edge_name(c.edge));
    const auto a = on_edge(mine, c.edge);
    const auto b = on_edge(detect_gateways(sg, c.neighbour), opposite(c.edge));
    ASSERT_EQ(a.size(), 1u);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_EQ(a[0].first, b[0].first);
    EXPECT_EQ(a[0].last, b[0].last);
    EXPECT_DOUBLE_EQ(a[0].center_x, b[0].center_x);
    EXPECT_DOUBLE_EQ(a[0].center_y, b[0].center_y);
  }
}

TEST(GatewayDetector, NegativeGridKeysUseFloorSemantics) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, -1, -2, -1, -1);  // grids (-1, -2) and (-1, -1), stacked vertically
  // Corridor at local x 10..19 of grid ix = -1: global x in [-39, -30].
  fill(sg, -kN + 10, -2 * kN, -kN + 19, -1, free_value(sg));
  const auto lower = detect_gateways(sg, GridKey{-1, -2});
  const auto upper = detect_gateways(sg, GridKey{-1, -1});
  ASSERT_EQ(lower.size(), 1u);
  ASSERT_EQ(upper.size(), 1u);
  EXPECT_EQ(lower[0].edge, Edge::North);
  EXPECT_EQ(lower[0].first, 10);
  EXPECT_EQ(lower[0].last, 19);
  EXPECT_NEAR(lower[0].center_x, (-kN + 15) * kCell, 1e-12);
  EXPECT_NEAR(lower[0].center_y, -kN * kCell, 1e-12);
  EXPECT_EQ(upper[0].edge, Edge::South);
  EXPECT_EQ(upper[0].first, 10);
  EXPECT_DOUBLE_EQ(upper[0].center_y, lower[0].center_y);
}

TEST(GatewayDetector, RunShorterThanMinimumWidthIsDropped) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 5, 0, 11, 2 * kN - 1, free_value(sg));   // 7 cells wide
  fill(sg, 20, 0, 27, 2 * kN - 1, free_value(sg));  // 8 cells wide
  const auto gs = detect_gateways(sg, GridKey{0, 0});
  ASSERT_EQ(gs.size(), 1u);
  EXPECT_EQ(gs[0].first, 20);
  EXPECT_EQ(gs[0].last, 27);
  GatewayParams p;
  p.min_width_cells = 7;
  EXPECT_EQ(detect_gateways(sg, GridKey{0, 0}, p).size(), 2u);
}

TEST(GatewayDetector, AnObstacleWithinLookaheadSplitsTheRun) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, 0, 0, 0, 1);
  fill(sg, 0, 0, kN - 1, 2 * kN - 1, free_value(sg));
  sg.set(Cell{24, kN - 1 - 5}, occupied_value(sg));  // 5 cells inward of the north edge, column 24
  const auto north = on_edge(detect_gateways(sg, GridKey{0, 0}), Edge::North);
  ASSERT_EQ(north.size(), 2u);
  EXPECT_EQ(north[0].first, 0);
  EXPECT_EQ(north[0].last, 23);
  EXPECT_EQ(north[1].first, 25);
  EXPECT_EQ(north[1].last, kN - 1);
}

TEST(GatewayDetector, PatchOverloadAgreesWithSuperGridOverload) {
  SuperGrid sg(kN, kCell);
  solid_grids(sg, -1, -1, 1, 1);
  fill(sg, 5, 30, 14, kN + 10, free_value(sg));
  fill(sg, -10, 3, 10, 12, free_value(sg));
  const auto a = detect_gateways(sg, GridKey{0, 0});
  const auto b = detect_gateways(sg.grid_patch(GridKey{0, 0}, 7), GridKey{0, 0}, kN, kCell, sg.model());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a.size(), 2u);
}

TEST(GatewayDetector, RejectsInvalidParamsAndTooSmallPatches) {
  SuperGrid sg(kN, kCell);
  GatewayParams p;
  p.lookahead_cells = 0;
  EXPECT_THROW(detect_gateways(sg, GridKey{0, 0}, p), InvalidArgument);
  p.lookahead_cells = kN;
  EXPECT_THROW(detect_gateways(sg, GridKey{0, 0}, p), InvalidArgument);
  p = GatewayParams();
  p.min_width_cells = 0;
  EXPECT_THROW(detect_gateways(sg, GridKey{0, 0}, p), InvalidArgument);
  p.min_width_cells = kN + 1;
  EXPECT_THROW(detect_gateways(sg, GridKey{0, 0}, p), InvalidArgument);
  const Patch small = sg.grid_patch(GridKey{0, 0}, 4);  // halo 4 < lookahead 5
  EXPECT_THROW(detect_gateways(small, GridKey{0, 0}, kN, kCell, sg.model()), InvalidArgument);
  const Patch ok = sg.grid_patch(GridKey{0, 0}, 5);
  EXPECT_NO_THROW(detect_gateways(ok, GridKey{0, 0}, kN, kCell, sg.model()));
  EXPECT_THROW(detect_gateways(ok, GridKey{0, 0}, 2, kCell, sg.model()), InvalidArgument);
  EXPECT_THROW(detect_gateways(ok, GridKey{0, 0}, kN, 0.0, sg.model()), InvalidArgument);
  try {
    p = GatewayParams();
    p.lookahead_cells = 0;
    p.validate(kN);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("lookahead_cells = 0"), std::string::npos);
  }
}

TEST(GatewayDetector, MatchesTheDefinitionCellByCellOnRandomMaps) {
  // Reference: read every checked cell through SuperGrid::get and apply the definition literally.
  std::mt19937 rng(31);
  const int n = 12;
  std::size_t found = 0;
  for (int trial = 0; trial < 40; ++trial) {
    SuperGrid sg(n, 0.1);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (CellIndex y = -n; y < 2 * n; ++y)
      for (CellIndex x = -n; x < 2 * n; ++x) {
        const double v = u(rng);
        if (v < 0.03)
          sg.set(Cell{x, y}, sg.model().clamp_max());
        else if (v < 0.05)
          sg.set(Cell{x, y}, 0.0f);
        else if (v < 0.06)
          sg.set(Cell{x, y}, 0.05f);
        else
          sg.set(Cell{x, y}, sg.model().clamp_min());
      }
    GatewayParams p;
    p.lookahead_cells = 1 + static_cast<int>(rng() % 3);
    p.min_width_cells = 1 + static_cast<int>(rng() % 4);
    const GridKey key{0, 0};
    std::vector<Gateway> want;
    for (Edge e : {Edge::North, Edge::East, Edge::South, Edge::West}) {
      std::vector<bool> ok(n);
      for (int i = 0; i < n; ++i) {
        bool all = true;
        for (int t = -p.lookahead_cells; t <= p.lookahead_cells; ++t) {
          Cell c;
          switch (e) {
            case Edge::North:
              c = Cell{i, n - 1 + t};
              break;
            case Edge::South:
              c = Cell{i, -t};
              break;
            case Edge::East:
              c = Cell{n - 1 + t, i};
              break;
            case Edge::West:
              c = Cell{-t, i};
              break;
          }
          all = all && sg.model().is_free(sg.get(c));
        }
        ok[i] = all;
      }
      for (int i = 0; i < n;) {
        if (!ok[i]) {
          ++i;
          continue;
        }
        int j = i;
        while (j + 1 < n && ok[j + 1]) ++j;
        if (j - i + 1 >= p.min_width_cells) {
          Gateway g;
          g.key = key;
          g.edge = e;
          g.first = i;
          g.last = j;
          want.push_back(g);
        }
        i = j + 1;
      }
    }
    const auto got = detect_gateways(sg, key, p);
    ASSERT_EQ(got, want) << "trial " << trial;
    for (const auto& g : got) EXPECT_NEAR(g.width, 0.1 * g.cells(), 1e-12);
    found += got.size();
  }
  EXPECT_GT(found, 40u);  // the maps are not trivially blocked
}
