// Local planner: optimality against an exhaustive Bellman-Ford over (cell, direction) states,
// traversability, the three penalties, A* == Dijkstra.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hybridmap/LocalPlanner.hpp"

using namespace hybridmap;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const SensorModel kModel;
const LogOdds kFree = kModel.clamp_min();
const LogOdds kOcc = kModel.clamp_max();
const LogOdds kUncertain = 0.01f;

constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

Patch make_patch(int w, int h, Cell origin, LogOdds fill = kFree) {
  Patch p;
  p.origin = origin;
  p.data = LogOddsArray::Constant(h, w, fill);
  return p;
}

Patch random_patch(std::mt19937& rng, int w, int h, Cell origin) {
  Patch p = make_patch(w, h, origin);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const double x = u(rng);
      p.data(r, c) = x < 0.07 ? kOcc : x < 0.12 ? 0.0f : x < 0.15 ? kUncertain : kFree;
    }
  return p;
}

/// Exhaustive reference: every rule of the planner re-derived from its documented definition,
/// then Bellman-Ford over all (cell, incoming direction) states with all eight turns allowed.
DoubleArray brute_force_costs(const Patch& p, double cell, const PlannerParams& prm, std::optional<Rect> rect,
                              Cell start) {
  const int w = static_cast<int>(p.width()), h = static_cast<int>(p.height());
  auto occupied = [&](int c, int r) { return kModel.is_occupied(p.data(r, c)); };
  std::vector<double> clr(static_cast<std::size_t>(w * h), kInf), fac(static_cast<std::size_t>(w * h), 1.0);
  std::vector<char> pass(static_cast<std::size_t>(w * h), 0);
  const int sc = static_cast<int>(start.x - p.origin.x), sr = static_cast<int>(start.y - p.origin.y);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      double best = kInf;
      for (int r2 = 0; r2 < h; ++r2)
        for (int c2 = 0; c2 < w; ++c2)
          if (occupied(c2, r2)) best = std::min(best, cell * std::hypot(c - c2, r - r2));
      const int i = r * w + c;
      clr[i] = best;
      const LogOdds v = p.data(r, c);
      const bool open = kModel.is_free(v) || (prm.allow_unknown && v == 0.0f);
      const bool escape = !occupied(c, r) && cell * std::hypot(c - sc, r - sr) <= prm.start_escape_radius + 1e-9;
      pass[i] = (open && best > prm.robot_radius) || escape;
      double f = 1.0 + prm.w_obstacle * std::max(0.0, (prm.obstacle_influence - best) / prm.obstacle_influence);
      if (rect) {
        double d = std::min({c + 0.5 - rect->x0, rect->x0 + rect->width - c - 0.5, r + 0.5 - rect->y0,
                             rect->y0 + rect->height - r - 0.5});
        d = std::max(d, 0.0) * cell;
        f += prm.w_edge * std::clamp((prm.edge_margin - d) / prm.edge_margin, 0.0, 1.0);
      }
      fac[i] = f;
    }
  // State 8 * i + d; the start cell also has a direction-less state, index 8 * w * h.
  const std::size_t ns = static_cast<std::size_t>(8 * w * h) + 1;
  std::vector<double> dist(ns, kInf);
  const std::size_t start_state = ns - 1;
  dist[start_state] = 0.0;
  for (bool changed = true; changed;) {
    changed = false;
    for (std::size_t s = 0; s < ns; ++s) {
      if (dist[s] == kInf) continue;
      const int i = s == start_state ? sr * w + sc : static_cast<int>(s / 8);
      const int d_in = s == start_state ? -1 : static_cast<int>(s % 8);
      const int c = i % w, r = i / w;
      for (int d = 0; d < 8; ++d) {
        const int c2 = c + kDx[d], r2 = r + kDy[d];
        if (c2 < 0 || r2 < 0 || c2 >= w || r2 >= h || !pass[r2 * w + c2]) continue;
        if (d % 2 && (occupied(c + kDx[d], r) || occupied(c, r + kDy[d]))) continue;
        int turn = 0;
        if (d_in >= 0) {
          turn = std::abs(d - d_in);
          turn = std::min(turn, 8 - turn);
        }
        const double step = (d % 2 ? std::sqrt(2.0) : 1.0) * cell;
        const double nd = dist[s] + step * fac[r2 * w + c2] + prm.w_turn * turn;
        const std::size_t s2 = static_cast<std::size_t>(8 * (r2 * w + c2) + d);
        if (nd < dist[s2] - 1e-12) {
          dist[s2] = nd;
          changed = true;
        }
      }
    }
  }
  DoubleArray out(h, w);
  for (int i = 0; i < w * h; ++i) {
    double best = (i == sr * w + sc) ? 0.0 : kInf;
    for (int d = 0; d < 8; ++d) best = std::min(best, dist[static_cast<std::size_t>(8 * i + d)]);
    out(i / w, i % w) = best;
  }
  return out;
}

int count_turns(const std::vector<Cell>& path) {
  int turns = 0;
  for (std::size_t k = 2; k < path.size(); ++k) {
    const CellIndex dx0 = path[k - 1].x - path[k - 2].x, dy0 = path[k - 1].y - path[k - 2].y;
    const CellIndex dx1 = path[k].x - path[k - 1].x, dy1 = path[k].y - path[k - 1].y;
    if (dx0 != dx1 || dy0 != dy1) ++turns;
  }
  return turns;
}

void expect_well_formed(const std::vector<Cell>& path, Cell start, Cell goal) {
  ASSERT_FALSE(path.empty());
  EXPECT_EQ(path.front(), start);
  EXPECT_EQ(path.back(), goal);
  for (std::size_t k = 1; k < path.size(); ++k) {
    const CellIndex dx = std::abs(path[k].x - path[k - 1].x), dy = std::abs(path[k].y - path[k - 1].y);
    EXPECT_TRUE(dx <= 1 && dy <= 1 && dx + dy >= 1) << "step " << k;
  }
}

struct Config {
  const char* name;
  double cell;
  PlannerParams prm;
  bool rect;
};

std::vector<Config> configs() {
  std::vector<Config> out;
  PlannerParams a;
  a.robot_radius = 0.1;
  out.push_back({"default weights, r = 0.1", 0.07, a, true});
  PlannerParams b = a;
  b.w_turn = 0.0;
  out.push_back({"plain (w_turn = 0)", 0.07, b, true});
  PlannerParams c = a;
  c.w_turn = 0.3;
  c.w_obstacle = 3.0;
  c.allow_unknown = true;
  c.start_escape_radius = 0.0;
  out.push_back({"strong turns, unknown allowed, no escape", 0.07, c, false});
  PlannerParams d;
  d.robot_radius = 1.2;
  d.w_turn = 0.5;
  d.obstacle_influence = 3.0;
  d.edge_margin = 2.0;
  d.start_escape_radius = 2.0;
  out.push_back({"unit cells, big robot, big escape zone", 1.0, d, true});
  PlannerParams e;
  e.robot_radius = 0.0;
  e.w_obstacle = 0.0;
  e.w_edge = 0.0;
  e.w_turn = 0.01;
  out.push_back({"radius 0, only turns", 0.07, e, false});
  PlannerParams f;
  f.robot_radius = 0.0;
  f.w_turn = 2.0;
  f.w_edge = 3.0;
  out.push_back({"turns dominate", 0.07, f, true});
  PlannerParams g = f;
  g.w_turn = 1e-4;
  g.w_obstacle = 10.0;
  out.push_back({"tiny turn weight, obstacles dominate", 0.07, g, true});
  return out;
}

}  // namespace

TEST(LocalPlanner, DijkstraCostsEqualExhaustiveOptimumOnRandomGrids) {
  std::mt19937 rng(2024);
  int reachable = 0;
  for (const Config& cfg : configs()) {
    for (int trial = 0; trial < 12; ++trial) {
      const int w = 5 + static_cast<int>(rng() % 8), h = 5 + static_cast<int>(rng() % 8);
      const Cell origin{static_cast<CellIndex>(rng() % 200) - 100, static_cast<CellIndex>(rng() % 200) - 100};
      const Patch p = random_patch(rng, w, h, origin);
      const std::optional<Rect> rect = cfg.rect ? std::optional<Rect>(Rect{1, 1, w - 2, h - 2}) : std::nullopt;
      const Cell start{origin.x + static_cast<CellIndex>(rng() % w), origin.y + static_cast<CellIndex>(rng() % h)};
      SCOPED_TRACE(testing::Message() << cfg.name << ", trial " << trial);
      LocalPlanner planner(p, kModel, cfg.cell, cfg.prm, rect);
      planner.search(start);
      const DoubleArray want = brute_force_costs(p, cfg.cell, cfg.prm, rect, start);
      const DoubleArray got = planner.costs();
      for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
          const Cell goal{origin.x + c, origin.y + r};
          if (want(r, c) == kInf) {
            EXPECT_EQ(got(r, c), kInf) << "cell " << c << "," << r;
            EXPECT_TRUE(planner.path(goal).empty());
            continue;
          }
          ++reachable;
          EXPECT_NEAR(got(r, c), want(r, c), 1e-9) << "cell " << c << "," << r;
          EXPECT_DOUBLE_EQ(planner.cost(goal), got(r, c));
          // The returned path realises the reported cost.
          const auto path = planner.path(goal);
          expect_well_formed(path, start, goal);
          EXPECT_NEAR(planner.path_cost(path), want(r, c), 1e-9) << "cell " << c << "," << r;
        }
    }
  }
  EXPECT_GT(reachable, 500);  // the random maps are not trivially blocked
}

TEST(LocalPlanner, AStarFindsPathsOfDijkstraCost) {
  std::mt19937 rng(99);
  for (const Config& cfg : configs()) {
    for (int trial = 0; trial < 6; ++trial) {
      const int w = 20 + static_cast<int>(rng() % 20), h = 20 + static_cast<int>(rng() % 20);
      const Patch p = random_patch(rng, w, h, Cell{-7, 3});
      const std::optional<Rect> rect = cfg.rect ? std::optional<Rect>(Rect{2, 2, w - 4, h - 4}) : std::nullopt;
      LocalPlanner planner(p, kModel, cfg.cell, cfg.prm, rect);
      const Cell start{-7 + static_cast<CellIndex>(rng() % w), 3 + static_cast<CellIndex>(rng() % h)};
      planner.search(start);
      for (int q = 0; q < 25; ++q) {
        const Cell goal{-7 + static_cast<CellIndex>(rng() % w), 3 + static_cast<CellIndex>(rng() % h)};
        SCOPED_TRACE(testing::Message() << cfg.name << ", trial " << trial << ", goal " << goal.x << "," << goal.y);
        double c = -1.0;
        const auto path = planner.plan_astar(start, goal, &c);
        const double want = planner.cost(goal);
        if (want == kInf) {
          EXPECT_EQ(c, kInf);
          EXPECT_TRUE(path.empty());
          continue;
        }
        EXPECT_NEAR(c, want, 1e-9);
        expect_well_formed(path, start, goal);
        EXPECT_NEAR(planner.path_cost(path), want, 1e-9);
      }
    }
  }
}

TEST(LocalPlanner, AStarLeavesTheDijkstraResultsUntouched) {
  std::mt19937 rng(5);
  const Patch p = random_patch(rng, 30, 30, Cell{0, 0});
  PlannerParams prm;
  prm.robot_radius = 0.05;
  LocalPlanner planner(p, kModel, 0.07, prm);
  planner.search(Cell{3, 3});
  const DoubleArray before = planner.costs();
  planner.plan_astar(Cell{20, 20}, Cell{1, 28});
  EXPECT_TRUE((planner.costs() == before).all());
  EXPECT_EQ(planner.start(), (Cell{3, 3}));
}

TEST(LocalPlanner, PathsNeverEnterCellsWithinTheRobotRadiusOutsideTheEscapeZone) {
  std::mt19937 rng(7);
  PlannerParams prm;  // radius 0.25 m, escape 0.35 m
  for (int trial = 0; trial < 10; ++trial) {
    Patch p = make_patch(60, 60, Cell{100, -50});
    for (int k = 0; k < 30; ++k) p.data(static_cast<int>(rng() % 60), static_cast<int>(rng() % 60)) = kOcc;
    LocalPlanner planner(p, kModel, 0.07, prm);
    const DoubleArray& clr = planner.clearance();
    const Cell start{100 + static_cast<CellIndex>(rng() % 60), -50 + static_cast<CellIndex>(rng() % 60)};
    planner.search(start);
    int checked = 0;
    for (int q = 0; q < 40; ++q) {
      const Cell goal{100 + static_cast<CellIndex>(rng() % 60), -50 + static_cast<CellIndex>(rng() % 60)};
      for (const Cell& c : planner.path(goal)) {
        const double from_start =
            0.07 * std::hypot(static_cast<double>(c.x - start.x), static_cast<double>(c.y - start.y));
        if (from_start <= prm.start_escape_radius + 1e-9 || c == start) continue;
        EXPECT_GT(clr(c.y + 50, c.x - 100), prm.robot_radius);
        EXPECT_EQ(planner.traversable()(c.y + 50, c.x - 100), 1);
        ++checked;
      }
    }
    (void)checked;
  }
}

TEST(LocalPlanner, StartEscapeLetsARobotTooCloseToAWallLeave) {
  Patch p = make_patch(40, 40, Cell{0, 0});
  for (int r = 0; r < 40; ++r) p.data(r, 0) = kOcc;  // wall along x = 0
  const Cell start{2, 20};                           // 0.14 m from the wall: clearance < radius
  const Cell goal{30, 20};
  PlannerParams prm;
  LocalPlanner with_escape(p, kModel, 0.07, prm);
  EXPECT_EQ(with_escape.traversable()(20, 2), 0);
  with_escape.search(start);
  EXPECT_LT(with_escape.cost(goal), kInf);
  expect_well_formed(with_escape.path(goal), start, goal);
  prm.start_escape_radius = 0.0;
  LocalPlanner without(p, kModel, 0.07, prm);
  without.search(start);
  EXPECT_EQ(without.cost(goal), kInf);
  EXPECT_TRUE(without.path(goal).empty());
}

TEST(LocalPlanner, EscapeZoneNeverIncludesOccupiedCells) {
  Patch p = make_patch(20, 20, Cell{0, 0});
  for (int r = 0; r < 20; ++r) p.data(r, 10) = kOcc;  // a full wall at x = 10
  PlannerParams prm;
  prm.start_escape_radius = 1.0;  // the zone reaches across the wall
  LocalPlanner planner(p, kModel, 0.07, prm);
  planner.search(Cell{8, 10});
  for (int y = 0; y < 20; ++y)
    for (int x = 11; x < 20; ++x) EXPECT_EQ(planner.cost(Cell{x, y}), kInf);
}

TEST(LocalPlanner, OpenedCellsLetAPathThroughAGapNarrowerThanTheDisc) {
  // A wall at x = 20 with a gap of 5 free cells (y 18..22): 3 cells = 0.21 m from its centre to
  // the wall, less than the radius, so the far side is unreachable until the gap's centre row
  // is opened (the cells the robot's centre has been in). Occupied cells and cells outside the
  // patch are not opened.
  Patch p = make_patch(40, 40, Cell{0, 0});
  for (int r = 0; r < 40; ++r)
    if (r < 18 || r > 22) p.data(r, 20) = kOcc;
  const Cell start{5, 20}, goal{35, 20};
  PlannerParams prm;
  LocalPlanner closed(p, kModel, 0.07, prm);
  closed.search(start);
  ASSERT_EQ(closed.cost(goal), kInf);

  LocalPlanner opened(p, kModel, 0.07, prm);
  std::vector<Cell> trail;
  for (int x = 14; x <= 26; ++x) trail.push_back(Cell{x, 20});
  trail.push_back(Cell{20, 10});   // occupied: stays closed
  trail.push_back(Cell{100, 20});  // outside the patch: ignored
  const int traversable_before = static_cast<int>(opened.traversable().sum());
  const int n = opened.open_cells(trail);
  EXPECT_GT(n, 0);
  EXPECT_EQ(static_cast<int>(opened.traversable().sum()), traversable_before + n);
  EXPECT_EQ(opened.traversable()(10, 20), 0);
  opened.search(start);
  EXPECT_LT(opened.cost(goal), kInf);
  const auto path = opened.path(goal);
  expect_well_formed(path, start, goal);
  EXPECT_TRUE(std::any_of(path.begin(), path.end(), [](const Cell& c) { return c.x == 20 && c.y == 20; }));
  // Opening is idempotent.
  EXPECT_EQ(opened.open_cells(trail), 0);
}

TEST(LocalPlanner, ZigzagPenaltyGivesFewerTurnsOnAnOpenGrid) {
  const Patch p = make_patch(41, 41, Cell{0, 0});
  const Cell start{5, 5}, goal{35, 17};  // 12 diagonal and 18 straight steps in some order
  PlannerParams off;
  off.w_turn = 0.0;
  off.w_obstacle = 0.0;
  off.w_edge = 0.0;
  PlannerParams on = off;
  on.w_turn = 0.05;
  LocalPlanner a(p, kModel, 0.07, off), b(p, kModel, 0.07, on);
  a.search(start);
  b.search(start);
  const auto pa = a.path(goal), pb = b.path(goal);
  expect_well_formed(pa, start, goal);
  expect_well_formed(pb, start, goal);
  EXPECT_EQ(count_turns(pb), 1);  // the fewest any path to a non-aligned goal can have
  EXPECT_GT(count_turns(pa), count_turns(pb));
  // Both are shortest in length: the penalty reorders steps, it does not lengthen the path.
  EXPECT_NEAR(a.cost(goal), 0.07 * (18 + 12 * std::sqrt(2.0)), 1e-9);
  EXPECT_NEAR(b.cost(goal), a.cost(goal) + 0.05, 1e-9);
}

TEST(LocalPlanner, EdgePenaltyKeepsThePathFartherFromTheGridEdges) {
  // A 49 x 49 grid in a patch with a halo of 5; start and goal both 2 cells from the south edge.
  const int halo = 5, n = 49;
  const Patch p = make_patch(n + 2 * halo, n + 2 * halo, Cell{-halo, -halo});
  const Rect rect{halo, halo, n, n};
  const Cell start{4, 2}, goal{44, 2};
  PlannerParams off;
  off.w_edge = 0.0;
  PlannerParams on = off;
  on.w_edge = 0.5;
  LocalPlanner a(p, kModel, 0.07, off, rect), b(p, kModel, 0.07, on, rect);
  a.search(start);
  b.search(start);
  auto mean_edge_distance = [&](const std::vector<Cell>& path) {
    double sum = 0.0;
    for (const Cell& c : path)
      sum += static_cast<double>(std::min({c.x, c.y, CellIndex{n - 1} - c.x, CellIndex{n - 1} - c.y}));
    return sum / static_cast<double>(path.size());
  };
  const auto pa = a.path(goal), pb = b.path(goal);
  expect_well_formed(pa, start, goal);
  expect_well_formed(pb, start, goal);
  EXPECT_GT(mean_edge_distance(pb), mean_edge_distance(pa) + 1.0);
  EXPECT_GT(pb.size(), 0u);
}

TEST(LocalPlanner, ObstaclePenaltyKeepsThePathFartherFromObstacles) {
  // A wide room with a wall along the bottom; start and goal near it.
  Patch p = make_patch(60, 40, Cell{0, 0});
  for (int c = 0; c < 60; ++c) p.data(0, c) = kOcc;
  const Cell start{5, 5}, goal{55, 5};
  PlannerParams off;
  off.w_obstacle = 0.0;
  PlannerParams on = off;
  on.w_obstacle = 2.0;
  LocalPlanner a(p, kModel, 0.07, off), b(p, kModel, 0.07, on);
  a.search(start);
  b.search(start);
  auto min_mid_clearance = [&](const LocalPlanner& pl, const std::vector<Cell>& path) {
    return pl.clearance()(path[path.size() / 2].y, path[path.size() / 2].x);
  };
  EXPECT_GT(min_mid_clearance(b, b.path(goal)), min_mid_clearance(a, a.path(goal)) + 0.1);
}

TEST(LocalPlanner, DiagonalStepsDoNotCutCornersOfOccupiedCells) {
  // Two occupied cells touching at a corner separate (1,1) from (2,2) diagonally.
  Patch p = make_patch(4, 4, Cell{0, 0});
  p.data(1, 2) = kOcc;  // cell (2, 1)
  p.data(2, 1) = kOcc;  // cell (1, 2)
  PlannerParams prm;
  prm.robot_radius = 0.0;
  LocalPlanner planner(p, kModel, 1.0, prm);
  planner.search(Cell{1, 1});
  const auto path = planner.path(Cell{2, 2});
  // The only routes go around through the patch border cells.
  ASSERT_FALSE(path.empty());
  EXPECT_GT(path.size(), 2u);
  EXPECT_EQ(planner.path_cost({Cell{1, 1}, Cell{2, 2}}), kInf);
}

TEST(LocalPlanner, UnknownCellsAreTraversableOnlyWhenAllowed) {
  Patch p = make_patch(30, 30, Cell{0, 0});
  for (int r = 0; r < 30; ++r)
    for (int c = 14; c < 16; ++c) p.data(r, c) = 0.0f;  // an unknown band splits the patch
  PlannerParams prm;
  LocalPlanner strict(p, kModel, 0.07, prm);
  strict.search(Cell{3, 15});
  EXPECT_EQ(strict.cost(Cell{27, 15}), kInf);
  prm.allow_unknown = true;
  LocalPlanner lax(p, kModel, 0.07, prm);
  lax.search(Cell{3, 15});
  EXPECT_LT(lax.cost(Cell{27, 15}), kInf);
}

TEST(LocalPlanner, StartCostsZeroAndCostsGrowAlongThePath) {
  std::mt19937 rng(11);
  const Patch p = random_patch(rng, 25, 25, Cell{-12, -12});
  PlannerParams prm;
  prm.robot_radius = 0.05;
  LocalPlanner planner(p, kModel, 0.07, prm);
  const Cell start{0, 0};
  planner.search(start);
  EXPECT_EQ(planner.cost(start), 0.0);
  EXPECT_EQ(planner.path(start), (std::vector<Cell>{start}));
  int checked = 0;
  for (CellIndex y = -12; y < 13; ++y)
    for (CellIndex x = -12; x < 13; ++x) {
      const auto path = planner.path(Cell{x, y});
      for (std::size_t k = 1; k < path.size(); ++k) {
        EXPECT_LT(planner.cost(path[k - 1]), planner.cost(path[k]) + 1e-12);
        ++checked;
      }
    }
  EXPECT_GT(checked, 100);
}

TEST(LocalPlanner, ClearanceIsDistanceToTheNearestOccupiedCellInMetres) {
  Patch p = make_patch(10, 8, Cell{0, 0});
  p.data(2, 3) = kOcc;
  LocalPlanner planner(p, kModel, 0.07, PlannerParams());
  EXPECT_EQ(planner.clearance()(2, 3), 0.0);
  EXPECT_NEAR(planner.clearance()(6, 7), 0.07 * std::hypot(4.0, 4.0), 1e-12);
  Patch empty = make_patch(5, 5, Cell{0, 0});
  EXPECT_TRUE(LocalPlanner(empty, kModel, 0.07).clearance().isInf().all());
}

TEST(LocalPlanner, BucketQueueAndBinaryHeapGiveTheSameCosts) {
  // Dial's buckets settle one cell length of cost at a time in any order; the heap in cost
  // order. Both are exact: the same cost for every cell, with and without the heading state.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 10 + static_cast<int>(rng() % 30), h = 10 + static_cast<int>(rng() % 30);
    const Cell origin{static_cast<CellIndex>(rng() % 40) - 20, static_cast<CellIndex>(rng() % 40) - 20};
    const Patch p = random_patch(rng, w, h, origin);
    PlannerParams bucket, heap;
    bucket.w_turn = heap.w_turn = trial % 2 ? 0.0 : 0.05;
    heap.bucket_queue = false;
    const std::optional<Rect> rect = Rect{2, 2, w - 4, h - 4};
    LocalPlanner a(p, kModel, 0.07, bucket, rect), b(p, kModel, 0.07, heap, rect);
    const Cell start{origin.x + w / 2, origin.y + h / 2};
    a.search(start);
    b.search(start);
    const DoubleArray ca = a.costs(), cb = b.costs();
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        if (cb(r, c) == kInf) {
          EXPECT_EQ(ca(r, c), kInf);
        } else {
          EXPECT_NEAR(ca(r, c), cb(r, c), 1e-12) << "trial " << trial << ", cell " << c << "," << r;
        }
      }
  }
}

TEST(LocalPlanner, SearchBestFindsTheLeastCostPlusOffsetAsAWholeSearchDoes) {
  // A line of targets across the patch (a gateway's span) with distance-like offsets: the index
  // returned is the first argmin of whole-search cost + offset, with that search's cost and path;
  // the search usually stops long before the patch is done.
  std::mt19937 rng(11);
  int stopped_early = 0, found = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 40 + static_cast<int>(rng() % 20), h = 40 + static_cast<int>(rng() % 20);
    const Cell origin{-5, 7};
    const Patch p = trial % 4 == 0 ? make_patch(w, h, origin) : random_patch(rng, w, h, origin);
    PlannerParams prm;
    prm.w_turn = trial % 2 ? 0.0 : 0.05;
    prm.robot_radius = 0.05;  // a small robot: the random obstacles leave the patch connected
    LocalPlanner whole(p, kModel, 0.07, prm), part(p, kModel, 0.07, prm);
    const Cell start{origin.x + w / 2, origin.y + 3};
    std::vector<Cell> targets;
    std::vector<double> offsets;
    for (int c = 0; c < w; ++c) {
      targets.push_back(Cell{origin.x + c, origin.y + h / 2});
      offsets.push_back(0.07 * std::abs(c - static_cast<int>(rng() % w)) + (trial % 3 == 0 ? 0.0 : 0.5));
    }
    whole.search(start);
    const int k = part.search_best(start, targets, offsets);
    int want = -1;
    double best = kInf;
    for (std::size_t j = 0; j < targets.size(); ++j) {
      const double s = whole.cost(targets[j]) + offsets[j];
      if (s < best) {
        best = s;
        want = static_cast<int>(j);
      }
    }
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    ASSERT_EQ(k, want);
    if (k < 0) continue;
    ++found;
    EXPECT_EQ(part.cost(targets[static_cast<std::size_t>(k)]), whole.cost(targets[static_cast<std::size_t>(k)]));
    EXPECT_EQ(part.path(targets[static_cast<std::size_t>(k)]), whole.path(targets[static_cast<std::size_t>(k)]));
    const DoubleArray cw = whole.costs(), cp = part.costs();
    bool unfinished = false;
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c)
        if (cw(r, c) < kInf && cp(r, c) == kInf) unfinished = true;
    if (unfinished) ++stopped_early;
  }
  EXPECT_GT(found, 20);
  EXPECT_GT(stopped_early, 10);
}

TEST(LocalPlanner, CostsFromEqualASearchAndLeaveTheLastSearchAsItWas) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 30 + static_cast<int>(rng() % 20), h = 30 + static_cast<int>(rng() % 20);
    const Patch p = random_patch(rng, w, h, Cell{3, -4});
    PlannerParams prm;
    prm.w_turn = trial % 2 ? 0.0 : 0.05;
    prm.robot_radius = 0.05;
    LocalPlanner planner(p, kModel, 0.07, prm), fresh(p, kModel, 0.07, prm);
    const Cell start{3 + w / 3, -4 + h / 3}, source{3 + 2 * w / 3, -4 + 2 * h / 3};
    std::vector<Cell> targets;
    for (int k = 0; k < 6; ++k)
      targets.push_back(Cell{3 + static_cast<CellIndex>(rng() % w), -4 + static_cast<CellIndex>(rng() % h)});
    planner.search(start);
    const DoubleArray before = planner.costs();
    const auto path_before = planner.path(targets[0]);
    const std::vector<double> got = planner.costs_from(source, targets);
    fresh.search(source);
    for (std::size_t k = 0; k < targets.size(); ++k) EXPECT_EQ(got[k], fresh.cost(targets[k])) << "trial " << trial;
    EXPECT_EQ(planner.start(), start);
    const DoubleArray after = planner.costs();
    EXPECT_TRUE((after == before).all()) << "trial " << trial;
    EXPECT_EQ(planner.path(targets[0]), path_before);
    // and a later search from the old start still sees its own escape zone
    planner.search(start);
    EXPECT_TRUE((planner.costs() == before).all());
  }
}

TEST(LocalPlanner, SearchBestRefusesBadOffsets) {
  const Patch p = make_patch(10, 10, Cell{0, 0});
  LocalPlanner planner(p, kModel, 0.07);
  const std::vector<Cell> targets{{5, 5}, {6, 6}};
  EXPECT_THROW(planner.search_best(Cell{1, 1}, targets, {0.0}), InvalidArgument);
  EXPECT_THROW(planner.search_best(Cell{1, 1}, targets, {0.0, -1.0}), InvalidArgument);
  EXPECT_THROW(planner.search_best(Cell{1, 1}, targets, {0.0, std::nan("")}), InvalidArgument);
  EXPECT_EQ(planner.search_best(Cell{1, 1}, targets, {1.0, 0.0}), 1);
}

TEST(LocalPlanner, SearchWithTargetsStopsEarlyWithTheTargetsCostsAndPaths) {
  // The targets' costs and paths equal a whole search's; so does every cell no dearer than the
  // dearest reachable target; the search stops before the patch is done (some cell left at inf).
  std::mt19937 rng(5);
  int stopped_early = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int w = 30 + static_cast<int>(rng() % 20), h = 30 + static_cast<int>(rng() % 20);
    const Cell origin{0, 0};
    const Patch p = trial % 3 == 0 ? make_patch(w, h, origin) : random_patch(rng, w, h, origin);
    PlannerParams prm;
    prm.w_turn = trial % 2 ? 0.0 : 0.05;
    LocalPlanner whole(p, kModel, 0.07, prm), part(p, kModel, 0.07, prm);
    const Cell start{w / 4, h / 4};
    std::vector<Cell> targets;
    for (int k = 0; k < 3; ++k) targets.push_back(Cell{w / 4 + static_cast<CellIndex>(rng() % 8), h / 4 + k});
    whole.search(start);
    part.search(start, targets);
    double dearest = 0.0;
    for (const Cell& t : targets) {
      EXPECT_EQ(part.cost(t), whole.cost(t));
      EXPECT_EQ(part.path(t), whole.path(t));
      if (whole.cost(t) < kInf) dearest = std::max(dearest, whole.cost(t));
    }
    const DoubleArray cw = whole.costs(), cp = part.costs();
    bool unfinished = false;
    for (int r = 0; r < h; ++r)
      for (int c = 0; c < w; ++c) {
        if (cw(r, c) <= dearest) EXPECT_EQ(cp(r, c), cw(r, c)) << "trial " << trial << ", cell " << c << "," << r;
        if (cw(r, c) < kInf && cp(r, c) == kInf) unfinished = true;
      }
    if (dearest < kInf && unfinished) ++stopped_early;
  }
  EXPECT_GT(stopped_early, 10);
}

TEST(LocalPlanner, BestNearIsTheBruteForceMinimumOfCostPlusTwiceTheDistance) {
  // Against a direct scan of costs(): the disc, the region, centres outside the patch, and the
  // first cell in row-major order on ties (a uniform open patch has many equal scores).
  std::mt19937 rng(7);
  int found = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 8 + static_cast<int>(rng() % 10), h = 8 + static_cast<int>(rng() % 10);
    const Cell origin{static_cast<CellIndex>(rng() % 50) - 25, static_cast<CellIndex>(rng() % 50) - 25};
    const Patch p = trial % 4 == 0 ? make_patch(w, h, origin) : random_patch(rng, w, h, origin);
    LocalPlanner planner(p, kModel, 0.07, PlannerParams());
    planner.search(Cell{origin.x + w / 2, origin.y + h / 2});
    const DoubleArray costs = planner.costs();
    for (int q = 0; q < 30; ++q) {
      const Cell center{origin.x - 3 + static_cast<CellIndex>(rng() % (w + 6)),
                        origin.y - 3 + static_cast<CellIndex>(rng() % (h + 6))};
      const int radius = static_cast<int>(rng() % 5);
      std::optional<Rect> region;
      if (q % 3 == 0) region = Rect{1, 2, w - 3, h - 4};
      double want = kInf;
      Cell want_cell{};
      for (int r = 0; r < h; ++r)
        for (int c = 0; c < w; ++c) {
          if (region &&
              (c < region->x0 || c >= region->x0 + region->width || r < region->y0 || r >= region->y0 + region->height))
            continue;
          const double dx = static_cast<double>(origin.x + c - center.x);
          const double dy = static_cast<double>(origin.y + r - center.y);
          if (std::hypot(dx, dy) > radius) continue;
          const double score = costs(r, c) + 2.0 * std::hypot(dx, dy) * 0.07;
          if (score < want) {
            want = score;
            want_cell = Cell{origin.x + c, origin.y + r};
          }
        }
      Cell got_cell{-999, -999};
      const double got = planner.best_near(center, radius, region, &got_cell);
      SCOPED_TRACE(testing::Message() << "trial " << trial << ", query " << q);
      EXPECT_EQ(got, want);
      if (want < kInf) {
        ++found;
        EXPECT_EQ(got_cell, want_cell);
      } else {
        EXPECT_EQ(got_cell, (Cell{-999, -999}));  // left alone
      }
    }
  }
  EXPECT_GT(found, 300);
  LocalPlanner planner(make_patch(5, 5, Cell{0, 0}), kModel, 0.07);
  EXPECT_THROW(planner.best_near(Cell{0, 0}, 1, std::nullopt, nullptr), std::logic_error);
  planner.search(Cell{2, 2});
  EXPECT_THROW(planner.best_near(Cell{0, 0}, -1, std::nullopt, nullptr), InvalidArgument);
}

TEST(LocalPlanner, RejectsInvalidArguments) {
  const Patch p = make_patch(10, 10, Cell{0, 0});
  PlannerParams bad;
  bad.robot_radius = -1.0;
  EXPECT_THROW(LocalPlanner(p, kModel, 0.07, bad), InvalidArgument);
  bad = PlannerParams();
  bad.edge_margin = 0.0;
  EXPECT_THROW(LocalPlanner(p, kModel, 0.07, bad), InvalidArgument);
  bad = PlannerParams();
  bad.w_turn = std::nan("");
  EXPECT_THROW(LocalPlanner(p, kModel, 0.07, bad), InvalidArgument);
  EXPECT_THROW(LocalPlanner(p, kModel, 0.0), InvalidArgument);
  EXPECT_THROW(LocalPlanner(make_patch(0, 0, Cell{0, 0}), kModel, 0.07), InvalidArgument);
  EXPECT_THROW(LocalPlanner(p, kModel, 0.07, PlannerParams(), Rect{5, 5, 6, 2}), InvalidArgument);
  LocalPlanner planner(p, kModel, 0.07);
  EXPECT_THROW(planner.cost(Cell{1, 1}), std::logic_error);
  EXPECT_THROW(planner.search(Cell{10, 0}), InvalidArgument);
  planner.search(Cell{5, 5});
  EXPECT_THROW(planner.cost(Cell{-1, 0}), InvalidArgument);
  EXPECT_THROW(planner.plan_astar(Cell{5, 5}, Cell{0, 11}), InvalidArgument);
  try {
    planner.search(Cell{10, 0});
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("start = (10, 0)"), std::string::npos);
  }
}
