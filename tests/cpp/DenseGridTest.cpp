// Tests of the global-grid baseline: per-scan semantics, growth, reads outside the stored area,
// patches and argument checks.
#include "hybridmap/DenseGrid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "hybridmap/Angles.hpp"

using namespace hybridmap;

namespace {

struct Scan {
  std::vector<double> ranges, angles;
  double max_range = 4.0;
  ScanView view() const { return ScanView{ranges.data(), angles.data(), ranges.size(), max_range}; }
};

// Cell size 0.1 m; a sensor at the centre of cell (0, 0).
constexpr double kCell = 0.1;
const Pose2D kCentre{0.05, 0.05, 0.0};

}  // namespace

TEST(DenseGrid, AHitMarksItsEndCellOccupiedAndTheCellsBeforeItFree) {
  DenseGrid g(kCell);
  Scan s{{1.0}, {0.0}};
  EXPECT_EQ(g.integrate(kCentre, s.view()), 1u);
  EXPECT_FLOAT_EQ(g.get(Cell{10, 0}), g.model().hit());  // x = 1.05 m
  for (CellIndex x = 0; x < 10; ++x) EXPECT_FLOAT_EQ(g.get(Cell{x, 0}), g.model().miss()) << x;
  EXPECT_FLOAT_EQ(g.get(Cell{11, 0}), 0.0f);  // beyond the hit: never observed
  EXPECT_FLOAT_EQ(g.get(Cell{0, 1}), 0.0f);
}

TEST(DenseGrid, EachCellIsUpdatedOncePerScanAndAHitWins) {
  DenseGrid g(kCell);
  // Two beams along +x: one ends at x = 0.55 m (cell 5), the other passes through it to 1.05 m.
  Scan s{{0.5, 1.0}, {0.0, 0.0}};
  g.integrate(kCentre, s.view());
  EXPECT_FLOAT_EQ(g.get(Cell{5, 0}), g.model().hit());   // hit wins over the pass-through
  EXPECT_FLOAT_EQ(g.get(Cell{3, 0}), g.model().miss());  // two pass-throughs, one update
  EXPECT_FLOAT_EQ(g.get(Cell{10, 0}), g.model().hit());
}

TEST(DenseGrid, MaxRangeBeamsMarkFreeSpaceOnly) {
  DenseGrid g(kCell);
  Scan s{{4.0}, {kPi / 2}, 4.0};  // no return, straight up
  g.integrate(kCentre, s.view());
  for (CellIndex y = 0; y <= 40; ++y) EXPECT_NE(g.get(Cell{0, y}), g.model().hit()) << y;
  EXPECT_FLOAT_EQ(g.get(Cell{0, 20}), g.model().miss());
}

TEST(DenseGrid, RepeatedScansClampAtTheModelBounds) {
  DenseGrid g(kCell);
  Scan s{{1.0}, {0.0}};
  for (int i = 0; i < 200; ++i) g.integrate(kCentre, s.view());
  EXPECT_FLOAT_EQ(g.get(Cell{10, 0}), g.model().clamp_max());
  EXPECT_FLOAT_EQ(g.get(Cell{4, 0}), g.model().clamp_min());
}

TEST(DenseGrid, GrowsByTheMarginOnlyOnTheSidesThatNeedIt) {
  DenseGrid g(kCell, SensorModel(), 8);
  EXPECT_EQ(g.width(), 0);
  g.ensure(Cell{0, 0}, Cell{9, 9});
  EXPECT_EQ(g.origin(), (Cell{-8, -8}));
  EXPECT_EQ(g.width(), 10 + 16);
  EXPECT_EQ(g.height(), 10 + 16);
  g.ensure(Cell{-5, -5}, Cell{5, 5});  // already stored: nothing changes
  EXPECT_EQ(g.origin(), (Cell{-8, -8}));
  EXPECT_EQ(g.width(), 26);
  g.ensure(Cell{0, 0}, Cell{30, 0});  // needs room in +x only
  EXPECT_EQ(g.origin(), (Cell{-8, -8}));
  EXPECT_EQ(g.width(), 30 + 8 + 1 + 8);
  EXPECT_EQ(g.height(), 26);
}

TEST(DenseGrid, GrowingKeepsEveryStoredCell) {
  DenseGrid g(kCell, SensorModel(), 2);
  Scan s{{1.0, 0.7, 0.3}, {0.0, kPi / 2, -2.0}};
  g.integrate(kCentre, s.view());
  const Patch before = g.patch(Cell{-20, -20}, 40, 40);
  g.integrate(Pose2D{-30.0, 40.0, 1.0}, s.view());
  const Patch after = g.patch(Cell{-20, -20}, 40, 40);
  EXPECT_TRUE((before.data == after.data).all());
  EXPECT_LE(g.origin().x, -300);
  EXPECT_GE(g.origin().y + g.height(), 400);
}

TEST(DenseGrid, ReadsOutsideTheStoredAreaAreUnknown) {
  DenseGrid g(kCell);
  EXPECT_FLOAT_EQ(g.get(Cell{0, 0}), 0.0f);  // nothing stored yet
  Scan s{{1.0}, {0.0}};
  g.integrate(kCentre, s.view());
  EXPECT_FLOAT_EQ(g.get(Cell{100000, -100000}), 0.0f);
  // A patch straddling the stored area copies what is stored and reads unknown elsewhere.
  const Cell o{g.origin().x - 3, 0};
  const Patch p = g.patch(o, g.width() + 6, 1);
  for (CellIndex c = 0; c < p.width(); ++c) EXPECT_FLOAT_EQ(p.data(0, c), g.get(Cell{o.x + c, 0})) << c;
  const Patch far = g.patch(Cell{100000, 0}, 4, 4);
  EXPECT_TRUE((far.data == 0.0f).all());
  EXPECT_EQ(g.patch(o, 0, 0).data.size(), 0);
}

TEST(DenseGrid, WorldToCellFloorsNegativeCoordinates) {
  const DenseGrid g(kCell);
  EXPECT_EQ(g.world_to_cell(0.05, 0.05), (Cell{0, 0}));
  EXPECT_EQ(g.world_to_cell(-0.05, -0.15), (Cell{-1, -2}));
  EXPECT_EQ(g.world_to_cell(0.35, -0.35), (Cell{3, -4}));
}

TEST(DenseGrid, MemoryGrowsWithTheStoredArea) {
  DenseGrid g(kCell, SensorModel(), 0);
  const std::size_t empty = g.memory_bytes();
  g.ensure(Cell{0, 0}, Cell{99, 99});
  EXPECT_GE(g.memory_bytes(), empty + 100u * 100u * (sizeof(float) + sizeof(std::uint32_t)));
}

TEST(DenseGrid, InvalidBeamsAreRejectedOrDroppedByPolicy) {
  DenseGrid g(kCell);
  Scan s{{1.0, std::numeric_limits<double>::quiet_NaN(), -1.0}, {0.0, 0.5, 1.0}};
  EXPECT_THROW(g.integrate(kCentre, s.view(), InvalidBeams::Reject), InvalidArgument);
  EXPECT_EQ(g.integrate(kCentre, s.view(), InvalidBeams::Drop), 1u);
  EXPECT_FLOAT_EQ(g.get(Cell{10, 0}), g.model().hit());
}

TEST(DenseGrid, RejectsBadParametersAndScansBeyondTheLattice) {
  EXPECT_THROW(DenseGrid(0.0), InvalidArgument);
  EXPECT_THROW(DenseGrid(-0.1), InvalidArgument);
  EXPECT_THROW(DenseGrid(std::numeric_limits<double>::infinity()), InvalidArgument);
  EXPECT_THROW(DenseGrid(kCell, SensorModel(), -1), InvalidArgument);
  DenseGrid g(kCell);
  EXPECT_THROW(g.patch(Cell{0, 0}, -1, 3), InvalidArgument);
  Scan s{{1.0}, {0.0}};
  EXPECT_THROW(g.integrate(Pose2D{kMaxCellCoordinate * kCell, 0.0, 0.0}, s.view()), InvalidArgument);
  EXPECT_EQ(g.width(), 0);  // a refused scan allocates nothing
}
