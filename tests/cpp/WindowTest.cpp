#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hybridmap/DenseGrid.hpp"
#include "hybridmap/RayWalker.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Window.hpp"

using namespace hybridmap;

namespace {

struct Scan {
  std::vector<double> ranges, angles;
  double max_range = 4.0;
  ScanView view() const { return ScanView{ranges.data(), angles.data(), ranges.size(), max_range}; }
};

Scan random_scan(std::mt19937& rng, double max_range = 4.0, int n = 181) {
  Scan s;
  s.max_range = max_range;
  std::uniform_real_distribution<double> r(0.2, max_range * 1.2);
  for (int i = 0; i < n; ++i) {
    s.angles.push_back(-M_PI / 2 + i * M_PI / (n - 1));
    s.ranges.push_back(std::min(r(rng), max_range));
  }
  return s;
}

// What transfer_against_dense found: cells compared and observed, grids allocated, and the
// first cell where the super grid and the dense grid differ ("" if none).
struct TransferCheck {
  std::size_t compared = 0, observed = 0, grids = 0;
  std::string first_mismatch;
};

// `scans` random scans (seed `seed`) from poses near a grid corner (49 * 0.07 = 3.43 m, so one
// window spans four grids or more, negative grid keys included) go into a super grid through the
// window and into a dense grid, both with `model`; every cell of the super grid's bounding box
// and 3 cells round it is compared.
TransferCheck transfer_against_dense(const SensorModel& model, unsigned seed, int scans) {
  std::mt19937 rng(seed);
  SuperGrid sg(49, 0.07, model);
  DenseGrid dense(0.07, model);
  Window win(Window::min_side(4.0, 0.07), 0.07, model);
  std::uniform_real_distribution<double> off(-0.5, 0.5), th(-M_PI, M_PI);
  for (int i = 0; i < scans; ++i) {
    Pose2D p{3.43 * (i % 3 - 1) + off(rng), 3.43 * ((i / 3) % 3 - 1) + off(rng), th(rng)};
    Scan s = random_scan(rng);
    win.integrate(p, s.view());
    win.transfer(sg);
    dense.integrate(p, s.view());
  }
  TransferCheck c;
  c.grids = sg.grid_count();
  Cell lo, hi;
  if (!sg.bounding_box(lo, hi)) return c;
  for (CellIndex y = lo.y - 3; y <= hi.y + 3; ++y) {
    for (CellIndex x = lo.x - 3; x <= hi.x + 3; ++x) {
      const LogOdds a = sg.get(Cell{x, y}), b = dense.get(Cell{x, y});
      if (a != b && c.first_mismatch.empty()) c.first_mismatch = "cell " + std::to_string(x) + "," + std::to_string(y);
      ++c.compared;
      c.observed += a != 0.0f;
    }
  }
  return c;
}

}  // namespace

TEST(RayWalker, EndsInTheEndPointsCellAndStepsToNeighbours) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int t = 0; t < 2000; ++t) {
    double x0 = u(rng), y0 = u(rng), x1 = u(rng), y1 = u(rng);
    if (t % 7 == 0) x1 = std::floor(x1);  // exact boundaries
    std::int64_t px = 0, py = 0, n = 0;
    walk_ray(x0, y0, x1, y1, [&](std::int64_t ix, std::int64_t iy, double) {
      if (n == 0) {
        EXPECT_EQ(ix, static_cast<std::int64_t>(std::floor(x0)));
        EXPECT_EQ(iy, static_cast<std::int64_t>(std::floor(y0)));
      } else {
        EXPECT_EQ(std::abs(ix - px) + std::abs(iy - py), 1);
      }
      px = ix;
      py = iy;
      ++n;
      return true;
    });
    EXPECT_EQ(px, static_cast<std::int64_t>(std::floor(x1)));
    EXPECT_EQ(py, static_cast<std::int64_t>(std::floor(y1)));
  }
}

TEST(RayWalker, LineEndsInTheEndPointsCellWithOneCellPerMajorStep) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int t = 0; t < 2000; ++t) {
    double x0 = u(rng), y0 = u(rng), x1 = u(rng), y1 = u(rng);
    std::int64_t px = 0, py = 0, n = 0;
    const std::int64_t ex = static_cast<std::int64_t>(std::floor(x1)), ey = static_cast<std::int64_t>(std::floor(y1));
    const std::int64_t sx = static_cast<std::int64_t>(std::floor(x0)), sy = static_cast<std::int64_t>(std::floor(y0));
    walk_line(x0, y0, x1, y1, [&](std::int64_t ix, std::int64_t iy, double) {
      if (n == 0) {
        EXPECT_EQ(ix, sx);
        EXPECT_EQ(iy, sy);
      }
      px = ix;
      py = iy;
      ++n;
      return true;
    });
    EXPECT_EQ(px, ex);
    EXPECT_EQ(py, ey);
    EXPECT_EQ(n, std::max(std::abs(ex - sx), std::abs(ey - sy)) + 1);
  }
}

TEST(Window, ABeamAlongACellBoundaryIsTransferredLikeTheDenseGrid) {
  // A hair below 0: both end points lie in row (column) -1, while the walk's fixed-point
  // accumulator rounds the cells in between into row (column) 0. The window's transfer box,
  // spanned by the end points alone, missed them (hypothesis found it); the dense grid has them.
  for (double h : {-2.5443893493302856e-144, -1e-12}) {
    for (double th : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
      const bool along_x = th == 0.0 || th == M_PI;
      const Pose2D p{along_x ? 0.0 : h, along_x ? h : 0.0, th};
      SuperGrid sg(3, 0.03);
      DenseGrid dense(0.03);
      Window win(Window::min_side(1.0, 0.03), 0.03);
      Scan s;
      s.max_range = 1.0;
      s.ranges = {0.9};
      s.angles = {0.0};
      win.integrate(p, s.view());
      win.transfer(sg);
      dense.integrate(p, s.view());
      std::size_t observed = 0;
      for (CellIndex y = -40; y <= 40; ++y) {
        for (CellIndex x = -40; x <= 40; ++x) {
          ASSERT_EQ(sg.get(Cell{x, y}), dense.get(Cell{x, y}))
              << "h " << h << " theta " << th << " cell " << x << "," << y;
          observed += sg.get(Cell{x, y}) != 0.0f;
        }
      }
      EXPECT_GE(observed, 30u);
    }
  }
}

TEST(Window, MinSideHoldsTheRange) {
  EXPECT_EQ(Window::min_side(4.0, 0.07), 2 * 58 + 3);
  EXPECT_THROW(Window(120, 0.07), InvalidArgument);
  EXPECT_THROW(Window::min_side(-1.0, 0.07), InvalidArgument);
}

TEST(Window, BeamsEndingOneRoundingBeyondTheRangeStayInTheWindow) {
  // max_range / cell = 80 exactly; a sensor a hair below a cell boundary puts sy + 80 one cell
  // beyond ceil(range / cell) after rounding. The window must still hold (and the dense grid
  // agree on) every cell; under ASan an overflow of the marks buffer fails here.
  const double cell = 0.05;
  for (double off : {-9.339771730102054e-271, -1e-17, 1e-17}) {
    SuperGrid sg(49, cell);
    DenseGrid dense(cell);
    Window win(Window::min_side(4.0, cell), cell);
    Scan s;
    s.angles = {0.0, M_PI / 2, M_PI, -M_PI / 2};
    s.ranges = {4.0, 4.0, 4.0, 4.0};
    const Pose2D p{off, off, 0.0};
    win.integrate(p, s.view());
    win.transfer(sg);
    dense.integrate(p, s.view());
    for (CellIndex y = -85; y <= 85; ++y) {
      for (CellIndex x = -85; x <= 85; ++x) {
        ASSERT_EQ(sg.get(Cell{x, y}), dense.get(Cell{x, y})) << "cell " << x << "," << y << " off " << off;
      }
    }
    EXPECT_NE(sg.get(Cell{0, 80}) + sg.get(Cell{0, 79}), 0.0f);
  }
}

TEST(Window, TransferAcrossFourGridsEqualsTheDenseGridCellForCell) {
  const TransferCheck c = transfer_against_dense(SensorModel(), 11, 60);
  EXPECT_EQ(c.first_mismatch, "");
  EXPECT_GE(c.grids, 9u);
  EXPECT_GT(c.observed, 5000u);
  EXPECT_GT(c.compared, c.observed);
}

TEST(Window, EachCellIsUpdatedOncePerScanAndAHitWins) {
  SuperGrid sg(49, 0.1);
  Window win(Window::min_side(4.0, 0.1), 0.1);
  // 50 beams all along +x: the cells they share get one miss, the common end cell one hit.
  Scan s;
  for (int i = 0; i < 50; ++i) {
    s.angles.push_back(0.0);
    s.ranges.push_back(1.0);
  }
  // A second set of beams passing through the endpoint cell of the first.
  for (int i = 0; i < 5; ++i) {
    s.angles.push_back(0.0);
    s.ranges.push_back(2.0);
  }
  win.integrate(Pose2D{0.05, 0.05, 0.0}, s.view());
  win.transfer(sg);
  const SensorModel& m = sg.model();
  EXPECT_FLOAT_EQ(sg.get(Cell{0, 0}), m.miss());
  EXPECT_FLOAT_EQ(sg.get(Cell{5, 0}), m.miss());
  EXPECT_FLOAT_EQ(sg.get(Cell{10, 0}), m.hit());  // end of the 1 m beams, passed by the 2 m beams
  EXPECT_FLOAT_EQ(sg.get(Cell{15, 0}), m.miss());
  EXPECT_FLOAT_EQ(sg.get(Cell{20, 0}), m.hit());
  EXPECT_FLOAT_EQ(sg.get(Cell{21, 0}), 0.0f);
}

TEST(Window, RepeatedScansClampAtTheBounds) {
  SuperGrid sg(49, 0.1);
  Window win(Window::min_side(4.0, 0.1), 0.1);
  Scan s;
  s.angles = {0.0};
  s.ranges = {1.0};
  for (int i = 0; i < 40; ++i) {
    win.integrate(Pose2D{0.05, 0.05, 0.0}, s.view());
    win.transfer(sg);
  }
  EXPECT_FLOAT_EQ(sg.get(Cell{10, 0}), sg.model().clamp_max());
  EXPECT_FLOAT_EQ(sg.get(Cell{3, 0}), sg.model().clamp_min());
}

TEST(Window, MaxRangeBeamsMarkFreeSpaceOnly) {
  SuperGrid sg(49, 0.1);
  Window win(Window::min_side(4.0, 0.1), 0.1);
  Scan s;
  for (int i = 0; i < 181; ++i) {
    s.angles.push_back(-M_PI / 2 + i * M_PI / 180);
    s.ranges.push_back(i % 2 ? 4.0 : 9.0);  // at and beyond max range: no return
  }
  win.integrate(Pose2D{1.0, 1.0, 0.3}, s.view());
  win.transfer(sg);
  Patch d = sg.export_dense();
  EXPECT_TRUE((d.data <= 0.0f).all());
  EXPECT_GT((d.data < 0.0f).count(), 1000);
}

TEST(Window, UntouchedGridsAreNeverAllocated) {
  SuperGrid sg(10, 0.1);  // 1 m grids; a 121-cell window spans 13 x 13 of them
  Window win(Window::min_side(4.0, 0.1), 0.1);
  Scan s;
  s.angles = {0.0};
  s.ranges = {0.5};
  win.integrate(Pose2D{0.25, 0.25, 0.0}, s.view());
  win.transfer(sg);
  EXPECT_EQ(sg.grid_count(), 1u);
}

TEST(Window, InvalidBeamsAreRejectedOrDroppedByPolicy) {
  Window win(Window::min_side(4.0, 0.1), 0.1);
  Scan s;
  s.angles = {0.0, 0.1, 0.2, 0.3};
  s.ranges = {1.0, std::nan(""), 0.0, -1.0};
  EXPECT_THROW(win.integrate(Pose2D{0, 0, 0}, s.view()), InvalidArgument);
  EXPECT_EQ(win.integrate(Pose2D{0, 0, 0}, s.view(), InvalidBeams::Drop), 1u);
  s.ranges = {1.0, 1.0, 1.0, 1.0};
  EXPECT_THROW(win.integrate(Pose2D{std::nan(""), 0, 0}, s.view()), InvalidArgument);
  s.max_range = 9.0;  // does not fit a window built for 4 m
  EXPECT_THROW(win.integrate(Pose2D{0, 0, 0}, s.view()), InvalidArgument);
}

TEST(DenseGrid, GrowsToHoldEveryScanAndKeepsOldCells) {
  DenseGrid g(0.1, SensorModel(), 8);
  Scan s;
  s.angles = {0.0};
  s.ranges = {1.0};
  g.integrate(Pose2D{0.05, 0.05, 0.0}, s.view());
  const float before = g.get(Cell{10, 0});
  g.integrate(Pose2D{-30.0, 40.0, 0.0}, s.view());
  EXPECT_FLOAT_EQ(g.get(Cell{10, 0}), before);
  EXPECT_FLOAT_EQ(g.get(Cell{-290, 400}), g.model().hit());
  EXPECT_LE(g.origin().x, -300);
}

namespace {

// 20 scans of 4 beams (a laser's 1 degree spacing at 1 m puts about that many in one cell) at a
// wall on the cell boundary x = 1.0 (cells of 0.1 m), straight ahead of a sensor at x = 0.05,
// with seeded range noise of sigma 1 cm: the free cell in front of the wall is cell 9 and the
// wall's is cell 10. Returns the two cells' final log-odds.
std::pair<LogOdds, LogOdds> wall_on_a_boundary(const SensorModel& model) {
  SuperGrid sg(49, 0.1, model);
  Window win(Window::min_side(4.0, 0.1), 0.1, model);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int k = 0; k < 20; ++k) {
    Scan s;
    for (int i = 0; i < 4; ++i) {
      const double a = (i - 1.5) * 0.017;  // every beam ends in row 0
      s.angles.push_back(a);
      s.ranges.push_back((1.0 - 0.05) / std::cos(a) + noise(rng));
    }
    win.integrate(Pose2D{0.05, 0.05, 0.0}, s.view());
    win.transfer(sg);
  }
  return {sg.get(Cell{9, 0}), sg.get(Cell{10, 0})};
}

}  // namespace

TEST(Window, WithAHitDepthAWallOnACellBoundaryKeepsTheFreeCellInFrontFree) {
  const SensorModel plain;  // the end point's own cell
  const auto [front0, wall0] = wall_on_a_boundary(plain);
  EXPECT_EQ(plain.classify(front0), CellState::Occupied);  // noise puts hits in front: the wall grows
  EXPECT_EQ(plain.classify(wall0), CellState::Occupied);
  const SensorModel deep(0.7, 0.4, 0.12, 0.97, 0.45, 0.55, 0.02);  // twice the noise
  const auto [front, wall] = wall_on_a_boundary(deep);
  EXPECT_EQ(deep.classify(front), CellState::Free);
  EXPECT_EQ(deep.classify(wall), CellState::Occupied);
}

TEST(Window, WithAHitDepthTheTransferStillEqualsTheDenseGrid) {
  const TransferCheck c = transfer_against_dense(SensorModel(0.7, 0.4, 0.12, 0.97, 0.45, 0.55, 0.03), 17, 40);
  EXPECT_EQ(c.first_mismatch, "");
  EXPECT_GT(c.observed, 3000u);
}
