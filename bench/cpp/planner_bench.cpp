// Local planner benchmarks: Dijkstra (with and without the direction state) on a grid patch with
// halo (49x49 + 5), on 358x286 (the paper's 25 x 20 m world at 7 cm) and on 1000x1000; the
// planner's set-up (distance transform + cost factors); A* against Dijkstra for one goal.
// Anchors (DESIGN §6, plain 8-connected binary-heap Dijkstra): 0.13 ms, 7.8 ms, 83 ms.
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <random>

#include "hybridmap/DistanceTransform.hpp"
#include "hybridmap/LocalPlanner.hpp"

using namespace hybridmap;

namespace {

const SensorModel kModel;

/// A free map with random axis-aligned wall segments (about one 2 m wall per 4 m^2).
Patch random_map(int w, int h, unsigned seed) {
  std::mt19937 rng(seed);
  Patch p;
  p.origin = Cell{-w / 2, -h / 2};
  p.data = LogOddsArray::Constant(h, w, kModel.clamp_min());
  const int walls = std::max(1, w * h / 800);
  for (int k = 0; k < walls; ++k) {
    const int len = 5 + static_cast<int>(rng() % 25);
    const int x = static_cast<int>(rng() % w), y = static_cast<int>(rng() % h);
    const bool horizontal = rng() % 2;
    for (int t = 0; t < len; ++t) {
      const int c = horizontal ? x + t : x, r = horizontal ? y : y + t;
      if (c < w && r < h) p.data(r, c) = kModel.clamp_max();
    }
  }
  return p;
}

/// Traversable cell nearest the patch centre (spiral-free: scan by growing square).
Cell central_start(const LocalPlanner& pl) {
  const CellIndex cx = pl.width() / 2, cy = pl.height() / 2;
  for (CellIndex rad = 0; rad < std::max(pl.width(), pl.height()); ++rad)
    for (CellIndex dy = -rad; dy <= rad; ++dy)
      for (CellIndex dx = -rad; dx <= rad; ++dx) {
        const CellIndex c = cx + dx, r = cy + dy;
        if (c >= 0 && r >= 0 && c < pl.width() && r < pl.height() && pl.traversable()(r, c))
          return Cell{pl.origin().x + c, pl.origin().y + r};
      }
  return Cell{pl.origin().x + cx, pl.origin().y + cy};
}

void size_of(int which, int& w, int& h) {
  static const int sizes[3][2] = {{59, 59}, {358, 286}, {1000, 1000}};
  w = sizes[which][0];
  h = sizes[which][1];
}

PlannerParams params_for(bool directional) {
  PlannerParams prm;
  if (!directional) prm.w_turn = 0.0;
  return prm;
}

std::optional<Rect> rect_for(int which) {
  if (which == 0) return Rect{5, 5, 49, 49};
  return std::nullopt;
}

void BM_Dijkstra(benchmark::State& state) {
  int w, h;
  size_of(static_cast<int>(state.range(0)), w, h);
  const bool directional = state.range(1) != 0;
  const Patch p = random_map(w, h, 1);
  LocalPlanner pl(p, kModel, 0.07, params_for(directional), rect_for(static_cast<int>(state.range(0))));
  const Cell start = central_start(pl);
  for (auto _ : state) {
    pl.search(start);
    benchmark::DoNotOptimize(pl.cost(start));
  }
  const DoubleArray c = pl.costs();
  state.counters["cells"] = static_cast<double>(w) * h;
  state.counters["reached"] = static_cast<double>((c < std::numeric_limits<double>::infinity()).count());
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + (directional ? " (cell,dir)" : " plain"));
}
BENCHMARK(BM_Dijkstra)->ArgsProduct({{0, 1, 2}, {0, 1}})->ArgNames({"size", "dir"})->Unit(benchmark::kMillisecond);

void BM_PlannerSetup(benchmark::State& state) {
  int w, h;
  size_of(static_cast<int>(state.range(0)), w, h);
  const Patch p = random_map(w, h, 1);
  for (auto _ : state) {
    LocalPlanner pl(p, kModel, 0.07, PlannerParams(), rect_for(static_cast<int>(state.range(0))));
    benchmark::DoNotOptimize(pl.clearance().data());
  }
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + " distance transform + cost factors");
}
BENCHMARK(BM_PlannerSetup)->DenseRange(0, 2)->ArgName("size")->Unit(benchmark::kMillisecond);

void BM_DistanceTransform(benchmark::State& state) {
  int w, h;
  size_of(static_cast<int>(state.range(0)), w, h);
  const Patch p = random_map(w, h, 1);
  StateArray occ = (p.data > kModel.occupied_threshold()).cast<std::uint8_t>();
  for (auto _ : state) benchmark::DoNotOptimize(distance_transform(occ, 0.07, 0.07, false).data());
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h));
}
BENCHMARK(BM_DistanceTransform)->DenseRange(0, 2)->ArgName("size")->Unit(benchmark::kMillisecond);

/// One start, one goal far across the map: A* against a full Dijkstra search.
void BM_OneGoal(benchmark::State& state) {
  int w, h;
  size_of(static_cast<int>(state.range(0)), w, h);
  const bool astar = state.range(1) != 0;
  const bool directional = state.range(2) != 0;
  const Patch p = random_map(w, h, 1);
  LocalPlanner pl(p, kModel, 0.07, params_for(directional), rect_for(static_cast<int>(state.range(0))));
  const Cell start = central_start(pl);
  // The reachable cell with the largest cost from the start: a worst case for A*.
  pl.search(start);
  const DoubleArray c = pl.costs();
  Eigen::Index br = 0, bc = 0;
  double best = -1.0;
  for (Eigen::Index r = 0; r < c.rows(); ++r)
    for (Eigen::Index k = 0; k < c.cols(); ++k)
      if (c(r, k) < std::numeric_limits<double>::infinity() && c(r, k) > best) {
        best = c(r, k);
        br = r;
        bc = k;
      }
  // ... and one at a quarter of the map, the typical local-planning case.
  const Cell far_goal{pl.origin().x + bc, pl.origin().y + br};
  Cell goal = far_goal;
  if (!state.range(3)) {
    const CellIndex mc = (start.x + far_goal.x) / 2 - pl.origin().x, mr = (start.y + far_goal.y) / 2 - pl.origin().y;
    double nearest = std::numeric_limits<double>::infinity();
    for (Eigen::Index r = 0; r < c.rows(); ++r)
      for (Eigen::Index k = 0; k < c.cols(); ++k) {
        const double d = std::hypot(static_cast<double>(k - mc), static_cast<double>(r - mr));
        if (c(r, k) < std::numeric_limits<double>::infinity() && d < nearest) {
          nearest = d;
          goal = Cell{pl.origin().x + k, pl.origin().y + r};
        }
      }
  }
  double cost = 0.0;
  for (auto _ : state) {
    if (astar) {
      benchmark::DoNotOptimize(pl.plan_astar(start, goal, &cost).size());
    } else {
      pl.search(start);
      cost = pl.cost(goal);
      benchmark::DoNotOptimize(pl.path(goal).size());
    }
  }
  state.counters["cost"] = cost;
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + (astar ? " A*" : " Dijkstra") +
                 (directional ? " (cell,dir)" : " plain") + (state.range(3) ? " farthest goal" : " halfway goal"));
}
BENCHMARK(BM_OneGoal)
    ->ArgsProduct({{0, 1, 2}, {0, 1}, {1}, {0, 1}})
    ->ArgNames({"size", "astar", "dir", "far"})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
