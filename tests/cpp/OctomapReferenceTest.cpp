// Tests of the OctoMap reference: cell alignment with our lattice, per-scan semantics (hits,
// pass-throughs, no-returns, invalid beams), clamping, slices, export, and agreement with the
// window + super grid on whole simulated scans.
#include "hybridmap/OctomapReference.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "hybridmap/Angles.hpp"
#include "hybridmap/LaserSimulator.hpp"
#include "hybridmap/RayWalker.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Window.hpp"
#include "hybridmap/WorldRaster.hpp"

namespace hm = hybridmap;

namespace {

using hm::kPi;
constexpr double kCell = 0.07;
using CellSet = std::set<std::pair<std::int64_t, std::int64_t>>;

// Cells a single beam marks according to walk_ray: every visited cell but the last is free; the
// last is occupied for a hit and left alone for a no-return (OctoMap's ray excludes its end voxel).
void walk_beam(double x0, double y0, double angle, double range, double max_range, CellSet& free_cells,
               CellSet& occupied_cells) {
  const bool hit = range < max_range;
  const double len = hit ? range : max_range;
  std::vector<std::pair<std::int64_t, std::int64_t>> cells;
  hm::walk_ray(x0 / kCell, y0 / kCell, (x0 + len * std::cos(angle)) / kCell, (y0 + len * std::sin(angle)) / kCell,
               [&](std::int64_t ix, std::int64_t iy, double) {
                 cells.emplace_back(ix, iy);
                 return true;
               });
  for (std::size_t i = 0; i + 1 < cells.size(); ++i) free_cells.insert(cells[i]);
  if (hit) occupied_cells.insert(cells.back());
}

// States of a rectangle read from the reference, as sets.
void read_states(const hm::OctomapReference& ref, hm::Cell origin, hm::CellIndex w, hm::CellIndex h,
                 CellSet& free_cells, CellSet& occupied_cells, CellSet& other_observed) {
  const hm::StateArray s = ref.states(origin, w, h);
  for (hm::CellIndex r = 0; r < h; ++r) {
    for (hm::CellIndex c = 0; c < w; ++c) {
      const auto cell = std::make_pair(origin.x + c, origin.y + r);
      const auto st = static_cast<hm::CellState>(s(r, c));
      if (st == hm::CellState::Free)
        free_cells.insert(cell);
      else if (st == hm::CellState::Occupied)
        occupied_cells.insert(cell);
      else if (st == hm::CellState::Uncertain)
        other_observed.insert(cell);
    }
  }
}

std::string temp_path(const std::string& name) { return ::testing::TempDir() + name; }

}  // namespace

TEST(OctomapReference, KeyOfEveryCellCentreIsTheCellIndexPlusTwoToTheFifteen) {
  const octomap::OcTree tree(kCell);
  for (std::int64_t g : {-1000, -31, -2, -1, 0, 1, 2, 13, 14, 15, 999}) {
    const double centre = (static_cast<double>(g) + 0.5) * kCell;
    EXPECT_EQ(static_cast<std::int64_t>(tree.coordToKey(centre)), g + 32768) << "cell " << g;
    EXPECT_DOUBLE_EQ(tree.keyToCoord(static_cast<octomap::key_type>(g + 32768)), centre) << "cell " << g;
    // Points just inside both edges of the cell fall in the same key.
    EXPECT_EQ(static_cast<std::int64_t>(tree.coordToKey(g * kCell + 1e-6)), g + 32768) << "cell " << g;
    EXPECT_EQ(static_cast<std::int64_t>(tree.coordToKey((g + 1) * kCell - 1e-6)), g + 32768) << "cell " << g;
  }
  EXPECT_EQ(tree.coordToKey(0.0), 32768);  // z = 0 lies in the z-voxel [0, res)
}

TEST(OctomapReference, SingleBeamAlongXMarksTheCellsWalkRayGives) {
  hm::OctomapReference ref(kCell);
  const std::vector<double> ranges{1.0}, angles{0.0};
  EXPECT_EQ(ref.insert_scan(hm::Pose2D{0.035, 0.035, 0.0}, ranges, angles, 4.0), 1u);
  CellSet want_free, want_occ;
  walk_beam(0.035, 0.035, 0.0, 1.0, 4.0, want_free, want_occ);
  CellSet got_free, got_occ, got_other;
  read_states(ref, hm::Cell{-5, -5}, 30, 11, got_free, got_occ, got_other);
  EXPECT_EQ(got_free, want_free);
  EXPECT_EQ(got_occ, want_occ);
  EXPECT_TRUE(got_other.empty());
  // Concretely: cells 0..13 of row 0 free, cell 14 (x in [0.98, 1.05)) occupied.
  ASSERT_EQ(want_free.size(), 14u);
  EXPECT_EQ(*want_free.begin(), std::make_pair(std::int64_t{0}, std::int64_t{0}));
  EXPECT_EQ(*want_free.rbegin(), std::make_pair(std::int64_t{13}, std::int64_t{0}));
  EXPECT_EQ(want_occ, (CellSet{{14, 0}}));
  EXPECT_EQ(ref.leaf_count(), 15u);
}

TEST(OctomapReference, DiagonalAndNegativeBeamsMatchWalkRay) {
  const std::vector<std::pair<hm::Pose2D, double>> beams{
      {{0.035, 0.035, 0.0}, 0.7}, {{-0.31, 0.52, 2.5}, 2.3}, {{1.234, -0.77, -2.0}, 3.1}, {{-2.0, -2.0, 0.3}, 1.7}};
  for (const auto& [pose, angle] : beams) {
    hm::OctomapReference ref(kCell);
    const std::vector<double> ranges{2.2}, angles{angle};
    ref.insert_scan(pose, ranges, angles, 4.0);
    CellSet want_free, want_occ;
    walk_beam(pose.x, pose.y, pose.theta + angle, 2.2, 4.0, want_free, want_occ);
    CellSet got_free, got_occ, got_other;
    read_states(ref, hm::Cell{-80, -80}, 160, 160, got_free, got_occ, got_other);
    EXPECT_EQ(got_free, want_free) << "beam from (" << pose.x << ", " << pose.y << ")";
    EXPECT_EQ(got_occ, want_occ) << "beam from (" << pose.x << ", " << pose.y << ")";
  }
}

TEST(OctomapReference, NoReturnBeamsMarkFreeSpaceOnlyUpToMaxRange) {
  hm::OctomapReference ref(kCell);
  const double max_range = 2.0;
  std::vector<double> ranges, angles;
  for (int i = 0; i < 181; ++i) {
    angles.push_back(-kPi / 2 + i * kPi / 180.0);
    ranges.push_back(i % 3 == 0 ? max_range : (i % 3 == 1 ? max_range + 0.5 : 80.0));  // all no-returns
  }
  const hm::Pose2D pose{0.4, -0.3, 0.7};
  EXPECT_EQ(ref.insert_scan(pose, ranges, angles, max_range), 181u);
  const hm::Cell origin{-40, -40};
  const hm::LogOddsArray l = ref.slice(origin, 80, 80);
  int free_count = 0;
  for (hm::CellIndex r = 0; r < l.rows(); ++r) {
    for (hm::CellIndex c = 0; c < l.cols(); ++c) {
      const float v = l(r, c);
      EXPECT_FALSE(ref.model().is_occupied(v)) << "cell " << origin.x + c << ", " << origin.y + r;
      if (v == 0.0f) continue;
      ++free_count;
      EXPECT_EQ(v, ref.model().miss());
      // Every marked cell is crossed by a ray of length max_range: its centre lies within it.
      const double cx = (origin.x + c + 0.5) * kCell - pose.x, cy = (origin.y + r + 0.5) * kCell - pose.y;
      EXPECT_LE(std::hypot(cx, cy), max_range + kCell * std::sqrt(0.5));
    }
  }
  EXPECT_GT(free_count, 1000);
}

TEST(OctomapReference, NoReturnBeamEndsOneCellShortOfItsEndPointCell) {
  hm::OctomapReference ref(kCell);
  const std::vector<double> ranges{5.0}, angles{0.0};
  ref.insert_scan(hm::Pose2D{0.035, 0.035, 0.0}, ranges, angles, 1.0);
  CellSet want_free, want_occ;
  walk_beam(0.035, 0.035, 0.0, 5.0, 1.0, want_free, want_occ);
  CellSet got_free, got_occ, got_other;
  read_states(ref, hm::Cell{-5, -5}, 100, 11, got_free, got_occ, got_other);
  EXPECT_EQ(got_free, want_free);
  EXPECT_TRUE(want_occ.empty());
  EXPECT_TRUE(got_occ.empty());
  // The ray of 1 m ends in cell 14, which stays unknown: free cells are 0..13.
  EXPECT_EQ(got_free.size(), 14u);
  EXPECT_EQ(ref.log_odds(hm::Cell{14, 0}), 0.0f);
}

TEST(OctomapReference, InvalidBeamsAreSkipped) {
  hm::OctomapReference ref(kCell);
  const double nan = std::nan(""), inf = INFINITY;
  const std::vector<double> ranges{nan, inf, -inf, 0.0, -1.0, 1.0, 1.0};
  const std::vector<double> angles{0.0, 0.0, 0.0, 0.0, 0.0, nan, 0.5};
  EXPECT_EQ(ref.insert_scan(hm::Pose2D{0.0, 0.0, 0.0}, ranges, angles, 4.0), 1u);
  hm::OctomapReference only_valid(kCell);
  only_valid.insert_scan(hm::Pose2D{0.0, 0.0, 0.0}, std::vector<double>{1.0}, std::vector<double>{0.5}, 4.0);
  EXPECT_EQ(ref.leaf_count(), only_valid.leaf_count());
  EXPECT_TRUE((ref.slice(hm::Cell{-30, -30}, 60, 60) == only_valid.slice(hm::Cell{-30, -30}, 60, 60)).all());

  hm::OctomapReference empty(kCell);
  EXPECT_EQ(empty.insert_scan(hm::Pose2D{}, std::vector<double>{nan, 0.0}, std::vector<double>{0.0, 0.0}, 4.0), 0u);
  EXPECT_EQ(empty.leaf_count(), 0u);
  hm::Cell lo, hi;
  EXPECT_FALSE(empty.bounds(lo, hi));
}

TEST(OctomapReference, EndPointWinsOverPassThroughWithinOneScan) {
  hm::OctomapReference ref(kCell);
  // Beam 0 ends in cell (14, 0); beam 1 runs along it and passes through that cell.
  ref.insert_scan(hm::Pose2D{0.035, 0.035, 0.0}, std::vector<double>{1.0, 2.0}, std::vector<double>{0.0, 0.0}, 4.0);
  EXPECT_EQ(ref.log_odds(hm::Cell{14, 0}), ref.model().hit());
  EXPECT_EQ(ref.log_odds(hm::Cell{5, 0}), ref.model().miss());  // two rays, one update
  EXPECT_EQ(ref.log_odds(hm::Cell{29, 0}), ref.model().hit());
}

TEST(OctomapReference, LogOddsFollowTheSensorModelAndStayClamped) {
  const hm::SensorModel model;
  hm::OctomapReference ref(kCell, model);
  const hm::Pose2D pose{0.035, 0.035, 0.0};
  const std::vector<double> ranges{1.0}, angles{0.0};
  ref.insert_scan(pose, ranges, angles, 4.0);
  EXPECT_EQ(ref.log_odds(hm::Cell{14, 0}), model.hit());
  EXPECT_EQ(ref.log_odds(hm::Cell{3, 0}), model.miss());
  ref.insert_scan(pose, ranges, angles, 4.0);
  EXPECT_EQ(ref.log_odds(hm::Cell{14, 0}), model.apply(model.hit(), model.hit()));
  EXPECT_EQ(ref.log_odds(hm::Cell{3, 0}), model.apply(model.miss(), model.miss()));
  for (int i = 0; i < 50; ++i) ref.insert_scan(pose, ranges, angles, 4.0);
  EXPECT_EQ(ref.log_odds(hm::Cell{14, 0}), model.clamp_max());
  EXPECT_EQ(ref.log_odds(hm::Cell{3, 0}), model.clamp_min());
  EXPECT_EQ(ref.state(hm::Cell{14, 0}), hm::CellState::Occupied);
  EXPECT_EQ(ref.state(hm::Cell{3, 0}), hm::CellState::Free);
  EXPECT_EQ(ref.state(hm::Cell{3, 1}), hm::CellState::Unknown);
  EXPECT_EQ(ref.tree().getClampingThresMaxLog(), model.clamp_max());
  EXPECT_EQ(ref.tree().getClampingThresMinLog(), model.clamp_min());
  EXPECT_EQ(ref.tree().getProbHitLog(), model.hit());
  EXPECT_EQ(ref.tree().getProbMissLog(), model.miss());
}

TEST(OctomapReference, SliceReadsUnknownAsExactlyZeroAndStatesClassifyIt) {
  hm::OctomapReference ref(kCell);
  ref.insert_scan(hm::Pose2D{0.035, 0.035, 0.0}, std::vector<double>{1.0}, std::vector<double>{0.0}, 4.0);
  const hm::Cell origin{-3, -2};
  const hm::LogOddsArray l = ref.slice(origin, 20, 4);
  ASSERT_EQ(l.rows(), 4);
  ASSERT_EQ(l.cols(), 20);
  const hm::StateArray s = ref.states(origin, 20, 4);
  for (hm::CellIndex r = 0; r < 4; ++r) {
    for (hm::CellIndex c = 0; c < 20; ++c) {
      const hm::Cell cell{origin.x + c, origin.y + r};
      const bool on_beam = cell.y == 0 && cell.x >= 0 && cell.x <= 14;
      if (!on_beam) EXPECT_EQ(l(r, c), 0.0f);
      EXPECT_EQ(l(r, c), ref.log_odds(cell));
      EXPECT_EQ(s(r, c), static_cast<std::uint8_t>(ref.model().classify(l(r, c))));
    }
  }
  EXPECT_EQ(l(2, 3), ref.model().miss());  // cell (0, 0): row 2 = y 0, column 3 = x 0
  const hm::Patch p = ref.patch(origin, 20, 4);
  EXPECT_EQ(p.origin, origin);
  EXPECT_TRUE((p.data == l).all());
  EXPECT_EQ(ref.slice(origin, 0, 0).size(), 0);
  EXPECT_THROW(ref.slice(origin, -1, 3), hm::InvalidArgument);
}

TEST(OctomapReference, BoundsCoverExactlyTheObservedCells) {
  hm::OctomapReference ref(kCell);
  ref.insert_scan(hm::Pose2D{0.035, 0.035, 0.0}, std::vector<double>{1.0, 0.5}, std::vector<double>{0.0, kPi}, 4.0);
  hm::Cell lo, hi;
  ASSERT_TRUE(ref.bounds(lo, hi));
  EXPECT_EQ(lo, (hm::Cell{-7, 0}));  // x = 0.035 - 0.5 = -0.465 lies in cell -7
  EXPECT_EQ(hi, (hm::Cell{14, 0}));
  EXPECT_GT(ref.memory_bytes(), 0u);
  EXPECT_GE(ref.node_count(), ref.leaf_count());
  ref.clear();
  EXPECT_EQ(ref.leaf_count(), 0u);
  EXPECT_FALSE(ref.bounds(lo, hi));
}

TEST(OctomapReference, BinaryFileIsWrittenAndReloadsWithTheSameOccupancy) {
  hm::OctomapReference ref(kCell);
  std::vector<double> ranges, angles;
  for (int i = 0; i < 181; ++i) {
    angles.push_back(-kPi / 2 + i * kPi / 180.0);
    ranges.push_back(i % 4 == 0 ? 4.0 : 1.0 + 0.01 * i);
  }
  ref.insert_scan(hm::Pose2D{0.2, 0.1, 0.3}, ranges, angles, 4.0);
  const double before = ref.tree().getNumLeafNodes();
  const std::string path = temp_path("octomap_reference_test.bt");
  ref.write_bt(path);
  EXPECT_EQ(ref.tree().getNumLeafNodes(), before);  // exporting leaves the tree as it was
  octomap::OcTree loaded(0.1);
  ASSERT_TRUE(loaded.readBinary(path));
  EXPECT_DOUBLE_EQ(loaded.getResolution(), kCell);
  hm::Cell lo, hi;
  ASSERT_TRUE(ref.bounds(lo, hi));
  int compared = 0;
  for (hm::CellIndex gy = lo.y; gy <= hi.y; ++gy) {
    for (hm::CellIndex gx = lo.x; gx <= hi.x; ++gx) {
      const octomap::point3d p(static_cast<float>((gx + 0.5) * kCell), static_cast<float>((gy + 0.5) * kCell),
                               static_cast<float>(0.5 * kCell));
      const octomap::OcTreeNode* a = ref.tree().search(p);
      const octomap::OcTreeNode* b = loaded.search(p);
      ASSERT_EQ(a == nullptr, b == nullptr) << "cell " << gx << ", " << gy;
      if (a == nullptr) continue;
      EXPECT_EQ(ref.tree().isNodeOccupied(a), loaded.isNodeOccupied(b)) << "cell " << gx << ", " << gy;
      ++compared;
    }
  }
  EXPECT_GT(compared, 500);
  std::remove(path.c_str());

  const std::string ot = temp_path("octomap_reference_test.ot");
  ref.write_ot(ot);
  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(ot));
  auto* full = dynamic_cast<octomap::OcTree*>(any.get());
  ASSERT_NE(full, nullptr);
  const octomap::OcTreeNode* sensor_cell = full->search(2.5 * kCell, 1.5 * kCell, 0.5 * kCell);  // holds (0.2, 0.1)
  ASSERT_NE(sensor_cell, nullptr);
  EXPECT_EQ(sensor_cell->getLogOdds(), ref.log_odds(hm::Cell{2, 1}));
  EXPECT_EQ(sensor_cell->getLogOdds(), ref.model().miss());
  std::remove(ot.c_str());
}

TEST(OctomapReference, WritingToAnUnwritablePathThrowsNamingIt) {
  hm::OctomapReference ref(kCell);
  const std::string bad = "/nonexistent-dir-for-octomap-test/map.bt";
  try {
    ref.write_bt(bad);
    FAIL() << "write_bt did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  EXPECT_THROW(ref.write_bt(""), hm::InvalidArgument);
  EXPECT_THROW(ref.write_ot(bad), std::runtime_error);
}

TEST(OctomapReference, InvalidArgumentsAreRejectedWithTheirValue) {
  EXPECT_THROW(hm::OctomapReference(0.0), hm::InvalidArgument);
  EXPECT_THROW(hm::OctomapReference(-0.1), hm::InvalidArgument);
  EXPECT_THROW(hm::OctomapReference(std::nan("")), hm::InvalidArgument);
  hm::OctomapReference ref(kCell);
  const std::vector<double> one{1.0};
  EXPECT_THROW(ref.insert_scan(hm::Pose2D{}, one, one, 0.0), hm::InvalidArgument);
  EXPECT_THROW(ref.insert_scan(hm::Pose2D{}, one, one, INFINITY), hm::InvalidArgument);
  EXPECT_THROW(ref.insert_scan(hm::Pose2D{std::nan(""), 0.0, 0.0}, one, one, 4.0), hm::InvalidArgument);
  EXPECT_THROW(ref.insert_scan(hm::Pose2D{0.0, 0.0, INFINITY}, one, one, 4.0), hm::InvalidArgument);
  EXPECT_THROW(ref.insert_scan(hm::Pose2D{}, one, std::vector<double>{1.0, 2.0}, 4.0), hm::InvalidArgument);
  EXPECT_THROW(ref.insert_scan(hm::Pose2D{}, nullptr, nullptr, 3, 4.0), hm::InvalidArgument);
  try {
    hm::OctomapReference bad(-0.5);
  } catch (const hm::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("resolution = -0.5"), std::string::npos) << e.what();
  }
}

// Whole simulated scans in a room with obstacles: the states OctoMap gives and those of the
// window + super grid agree on almost every cell either observed. They differ by construction
// at the end cell of no-return beams (the window marks it free, OctoMap leaves it alone) and,
// rarely, where OctoMap's float end points and ours fall on different sides of a cell boundary.
TEST(OctomapReference, WholeScansAgreeWithTheWindowOnAlmostEveryCell) {
  // 8 x 6 m room at 0.02 m pixels with a wall stub and a box.
  const int w = 400, h = 300;
  hm::StateArray occ = hm::StateArray::Zero(h, w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const bool border = x < 5 || y < 5 || x >= w - 5 || y >= h - 5;
      const bool stub = x >= 200 && x < 206 && y < 180;
      const bool box = x >= 280 && x < 320 && y >= 200 && y < 240;
      occ(y, x) = (border || stub || box) ? 1 : 0;
    }
  const hm::WorldRaster world(occ, 0.02, 0.02, -1.0, -0.5);
  hm::LaserParams params;  // 181 beams over 180 degrees, 4 m, sigma 0.01
  params.seed = 7;
  hm::LaserSimulator laser(params);
  const hm::SensorModel model;
  hm::SuperGrid map(49, kCell, model);
  hm::Window window(hm::Window::min_side(params.max_range, kCell), kCell, model);
  hm::OctomapReference ref(kCell, model);
  std::size_t no_return_beams = 0;
  for (int k = 0; k < 30; ++k) {
    // A loop in the left part of the room; beams reach the right part through the gap above the stub.
    const hm::Pose2D pose{1.0 + 1.2 * std::cos(0.2 * k), 2.5 + 1.8 * std::sin(0.2 * k), 0.2 * k + kPi / 2};
    const std::vector<double> ranges = laser.scan(world, pose);
    for (double r : ranges) no_return_beams += r >= params.max_range;
    window.integrate(pose, hm::ScanView{ranges.data(), laser.angles().data(), ranges.size(), params.max_range});
    window.transfer(map);
    ref.insert_scan(pose, ranges, laser.angles(), params.max_range);
  }
  hm::Cell lo, hi, olo, ohi;
  ASSERT_TRUE(map.bounding_box(lo, hi));
  ASSERT_TRUE(ref.bounds(olo, ohi));
  lo = hm::Cell{std::min(lo.x, olo.x), std::min(lo.y, olo.y)};
  hi = hm::Cell{std::max(hi.x, ohi.x), std::max(hi.y, ohi.y)};
  const hm::CellIndex W = hi.x - lo.x + 1, H = hi.y - lo.y + 1;
  const hm::LogOddsArray ours = map.patch(lo, W, H).data;
  const hm::LogOddsArray theirs = ref.slice(lo, W, H);
  std::size_t observed = 0, agree = 0, equal_log_odds = 0;
  std::map<std::pair<int, int>, std::size_t> confusion;
  for (Eigen::Index i = 0; i < ours.size(); ++i) {
    const float a = ours.data()[i], b = theirs.data()[i];
    if (a == 0.0f && b == 0.0f) continue;
    ++observed;
    const auto sa = model.classify(a), sb = model.classify(b);
    agree += sa == sb;
    equal_log_odds += a == b;
    ++confusion[{static_cast<int>(sa), static_cast<int>(sb)}];
  }
  const double agreement = static_cast<double>(agree) / static_cast<double>(observed);
  std::cout << "[ measured ] " << observed << " cells observed by either, state agreement " << agreement
            << ", equal log-odds " << static_cast<double>(equal_log_odds) / observed << ", no-return beams "
            << no_return_beams << "\n[ measured ] confusion (window state, octomap state) -> cells:";
  for (const auto& [k, n] : confusion) std::cout << " (" << k.first << "," << k.second << ")=" << n;
  std::cout << "  [0 unknown, 1 free, 2 occupied, 3 uncertain]\n";
  ::testing::Test::RecordProperty("state_agreement", std::to_string(agreement));
  EXPECT_GT(observed, 5000u);
  EXPECT_GE(agreement, 0.99);
}
