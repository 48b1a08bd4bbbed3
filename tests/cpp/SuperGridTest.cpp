#include <gtest/gtest.h>

#include "hybridmap/SuperGrid.hpp"

using namespace hybridmap;

TEST(SuperGrid, FloorSemanticsAroundZeroAndForNegativeCells) {
  SuperGrid sg(49, 0.07);
  EXPECT_EQ(sg.key_of(Cell{0, 0}), (GridKey{0, 0}));
  EXPECT_EQ(sg.key_of(Cell{48, 48}), (GridKey{0, 0}));
  EXPECT_EQ(sg.key_of(Cell{49, 0}), (GridKey{1, 0}));
  EXPECT_EQ(sg.key_of(Cell{-1, -1}), (GridKey{-1, -1}));
  EXPECT_EQ(sg.key_of(Cell{-49, -50}), (GridKey{-1, -2}));
  EXPECT_EQ(sg.local_of(Cell{-1, -49}), (Cell{48, 0}));
  EXPECT_EQ(sg.local_of(Cell{-50, 98}), (Cell{48, 0}));
  EXPECT_EQ(sg.world_to_cell(-0.01, 0.069), (Cell{-1, 0}));
  EXPECT_EQ(sg.world_to_cell(-0.07, 0.07), (Cell{-1, 1}));
}

TEST(SuperGrid, EveryGlobalCellRoundTripsThroughKeyAndLocal) {
  SuperGrid sg(7, 0.1);
  for (CellIndex x = -30; x <= 30; ++x) {
    for (CellIndex y = -30; y <= 30; y += 7) {
      Cell c{x, y};
      GridKey k = sg.key_of(c);
      Cell l = sg.local_of(c);
      Cell o = sg.grid_origin(k);
      ASSERT_GE(l.x, 0);
      ASSERT_LT(l.x, 7);
      EXPECT_EQ(o.x + l.x, x);
      EXPECT_EQ(o.y + l.y, y);
    }
  }
}

TEST(SuperGrid, ReadsOfAbsentGridsAreUnknownAndAllocateNothing) {
  SuperGrid sg;
  EXPECT_EQ(sg.get(Cell{1000, -1000}), 0.0f);
  Patch p = sg.patch(Cell{-100, -100}, 200, 200);
  EXPECT_TRUE((p.data == 0.0f).all());
  EXPECT_EQ(sg.grid_count(), 0u);
  EXPECT_FALSE(sg.has_grid(GridKey{0, 0}));
}

TEST(SuperGrid, WritesCreateExactlyTheirGrid) {
  SuperGrid sg(49, 0.07);
  sg.set(Cell{-1, 0}, 1.5f);
  EXPECT_EQ(sg.grid_count(), 1u);
  EXPECT_TRUE(sg.has_grid(GridKey{-1, 0}));
  EXPECT_FLOAT_EQ(sg.get(Cell{-1, 0}), 1.5f);
  EXPECT_FLOAT_EQ(sg.find(GridKey{-1, 0})->at(48, 0), 1.5f);
}

TEST(SuperGrid, UpdateClamps) {
  SuperGrid sg;
  for (int i = 0; i < 50; ++i) sg.update(Cell{3, 3}, sg.model().hit());
  EXPECT_FLOAT_EQ(sg.get(Cell{3, 3}), sg.model().clamp_max());
}

TEST(SuperGrid, GridPatchHasTheHaloOfItsNeighbours) {
  SuperGrid sg(5, 1.0);
  sg.set(Cell{-1, 2}, 1.0f);  // in grid (-1, 0), one cell west of grid (0, 0)
  sg.set(Cell{5, 5}, 2.0f);   // grid (1, 1), diagonal neighbour
  sg.set(Cell{2, 2}, 3.0f);
  Patch p = sg.grid_patch(GridKey{0, 0}, 2);
  EXPECT_EQ(p.origin, (Cell{-2, -2}));
  EXPECT_EQ(p.width(), 9);
  EXPECT_EQ(p.height(), 9);
  EXPECT_FLOAT_EQ(p.data(2 + 2, -1 + 2), 1.0f);
  EXPECT_FLOAT_EQ(p.data(5 + 2, 5 + 2), 2.0f);
  EXPECT_FLOAT_EQ(p.data(2 + 2, 2 + 2), 3.0f);
  EXPECT_FLOAT_EQ(p.data(0, 0), 0.0f);
}

TEST(SuperGrid, BoundingBoxAndDenseExportCoverAllGrids) {
  SuperGrid sg(10, 1.0);
  Cell lo, hi;
  EXPECT_FALSE(sg.bounding_box(lo, hi));
  sg.set(Cell{-5, 3}, 1.0f);
  sg.set(Cell{25, -12}, -1.0f);
  ASSERT_TRUE(sg.bounding_box(lo, hi));
  EXPECT_EQ(lo, (Cell{-10, -20}));
  EXPECT_EQ(hi, (Cell{29, 9}));
  Patch d = sg.export_dense();
  EXPECT_EQ(d.origin, lo);
  EXPECT_EQ(d.width(), 40);
  EXPECT_EQ(d.height(), 30);
  EXPECT_FLOAT_EQ(d.data(3 + 20, -5 + 10), 1.0f);
  EXPECT_FLOAT_EQ(d.data(-12 + 20, 25 + 10), -1.0f);
}

TEST(SuperGrid, AddBlockSkipsGridsWithNoUpdate) {
  SuperGrid sg(4, 1.0);
  LogOddsArray block = LogOddsArray::Zero(8, 8);  // covers grids (0..1, 0..1) from origin (0, 0)
  block(1, 1) = 0.5f;                             // only grid (0, 0) gets an update
  sg.add_block(Cell{0, 0}, block.data(), 8, 8, 8);
  EXPECT_EQ(sg.grid_count(), 1u);
  EXPECT_FLOAT_EQ(sg.get(Cell{1, 1}), 0.5f);
}

TEST(SuperGrid, RejectsBadParameters) {
  EXPECT_THROW(SuperGrid(2, 0.07), InvalidArgument);
  EXPECT_THROW(SuperGrid(49, 0.0), InvalidArgument);
  EXPECT_THROW(SuperGrid(49, -1.0), InvalidArgument);
  EXPECT_THROW(SuperGrid(49, std::nan("")), InvalidArgument);
}
