// Route graph A*: with a zero heuristic it is Dijkstra (the optimum, checked against Bellman-Ford
// on random graphs); an admissible heuristic gives the same cost; the direct link wins when it is
// cheaper; an unreachable goal gives +inf; bad arrays and indices are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "hybridmap/RouteGraph.hpp"
#include "hybridmap/types.hpp"

using namespace hybridmap;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Edges {
  std::vector<std::vector<std::pair<std::int64_t, double>>> out;
  RouteGraph graph() const {
    std::vector<std::int64_t> offsets{0}, targets;
    std::vector<double> weights;
    for (const auto& a : out) {
      for (const auto& [v, w] : a) {
        targets.push_back(v);
        weights.push_back(w);
      }
      offsets.push_back(static_cast<std::int64_t>(targets.size()));
    }
    return RouteGraph(offsets, targets, weights);
  }
};

/// Least cost from the virtual start to the virtual goal by Bellman-Ford.
double reference_cost(const Edges& e, const std::vector<std::pair<std::int64_t, double>>& starts,
                      const std::vector<std::pair<std::int64_t, double>>& goals, double direct) {
  const std::size_t n = e.out.size();
  std::vector<double> d(n, kInf);
  for (const auto& [u, w] : starts) d[static_cast<std::size_t>(u)] = std::min(d[static_cast<std::size_t>(u)], w);
  for (std::size_t it = 0; it < n; ++it)
    for (std::size_t u = 0; u < n; ++u)
      for (const auto& [v, w] : e.out[u])
        d[static_cast<std::size_t>(v)] = std::min(d[static_cast<std::size_t>(v)], d[u] + w);
  double best = direct;
  for (const auto& [u, w] : goals) best = std::min(best, d[static_cast<std::size_t>(u)] + w);
  return best;
}

/// The cost of a returned route, walked edge by edge.
double route_cost(const Edges& e, const Route& r, const std::vector<std::pair<std::int64_t, double>>& starts,
                  const std::vector<std::pair<std::int64_t, double>>& goals) {
  double c = kInf;
  for (const auto& [u, w] : starts)
    if (u == r.nodes.front()) c = std::min(c, w);
  for (std::size_t k = 0; k + 1 < r.nodes.size(); ++k) {
    double step = kInf;
    for (const auto& [v, w] : e.out[static_cast<std::size_t>(r.nodes[k])])
      if (v == r.nodes[k + 1]) step = std::min(step, w);
    c += step;
  }
  double g = kInf;
  for (const auto& [u, w] : goals)
    if (u == r.nodes.back()) g = w;
  return c + g;
}

}  // namespace

TEST(RouteGraph, AStarFindsTheOptimumOnRandomGraphs) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> weight(0.0, 10.0);
  for (int trial = 0; trial < 50; ++trial) {
    const int n = 2 + trial;
    Edges e;
    e.out.resize(static_cast<std::size_t>(n));
    std::uniform_int_distribution<int> node(0, n - 1);
    for (int k = 0; k < 3 * n; ++k) e.out[static_cast<std::size_t>(node(rng))].emplace_back(node(rng), weight(rng));
    const std::vector<std::pair<std::int64_t, double>> starts{{node(rng), weight(rng)}, {node(rng), weight(rng)}};
    const std::vector<std::pair<std::int64_t, double>> goals{{node(rng), weight(rng)}};
    const double want = reference_cost(e, starts, goals, kInf);
    const Route r = e.graph().astar(starts, goals, kInf, std::vector<double>(static_cast<std::size_t>(n), 0.0));
    if (!std::isfinite(want)) {
      EXPECT_FALSE(std::isfinite(r.cost));
      EXPECT_TRUE(r.nodes.empty());
      continue;
    }
    EXPECT_NEAR(r.cost, want, 1e-9);
    ASSERT_FALSE(r.nodes.empty());
    EXPECT_NEAR(route_cost(e, r, starts, goals), r.cost, 1e-9);
  }
}

TEST(RouteGraph, AnAdmissibleHeuristicKeepsTheOptimumAndExpandsLess) {
  // A line 0 - 1 - ... - 19 with unit weights both ways, and a far branch off node 0.
  Edges e;
  const int n = 30;
  e.out.resize(n);
  for (int u = 0; u + 1 < 20; ++u) {
    e.out[static_cast<std::size_t>(u)].emplace_back(u + 1, 1.0);
    e.out[static_cast<std::size_t>(u + 1)].emplace_back(u, 1.0);
  }
  for (int u = 20; u < n; ++u) e.out[static_cast<std::size_t>(u == 20 ? 0 : u - 1)].emplace_back(u, 1.0);
  std::vector<double> h(n, 0.0), zero(n, 0.0);
  for (int u = 0; u < 20; ++u) h[static_cast<std::size_t>(u)] = 19 - u;
  for (int u = 20; u < n; ++u) h[static_cast<std::size_t>(u)] = 19 + (u - 19);  // exact: back through 0
  const auto g = e.graph();
  const Route informed = g.astar({{0, 0.0}}, {{19, 0.5}}, kInf, h);
  const Route blind = g.astar({{0, 0.0}}, {{19, 0.5}}, kInf, zero);
  EXPECT_DOUBLE_EQ(informed.cost, 19.5);
  EXPECT_DOUBLE_EQ(blind.cost, 19.5);
  EXPECT_EQ(informed.nodes.size(), 20u);
  EXPECT_EQ(informed.nodes.front(), 0);
  EXPECT_EQ(informed.nodes.back(), 19);
  EXPECT_LT(informed.expanded, blind.expanded);
}

TEST(RouteGraph, TheDirectLinkWinsWhenCheaperAndAnUnreachableGoalIsInfinite) {
  Edges e;
  e.out = {{{1, 2.0}}, {}, {}};
  const auto g = e.graph();
  const std::vector<double> h(3, 0.0);
  const Route direct = g.astar({{0, 1.0}}, {{1, 1.0}}, 3.5, h);
  EXPECT_DOUBLE_EQ(direct.cost, 3.5);
  EXPECT_TRUE(direct.nodes.empty());
  const Route via = g.astar({{0, 1.0}}, {{1, 1.0}}, 4.5, h);
  EXPECT_DOUBLE_EQ(via.cost, 4.0);
  EXPECT_EQ(via.nodes, (std::vector<std::int64_t>{0, 1}));
  const Route none = g.astar({{0, 1.0}}, {{2, 1.0}}, kInf, h);
  EXPECT_FALSE(std::isfinite(none.cost));
  EXPECT_TRUE(none.nodes.empty());
}

TEST(RouteGraph, TiesAreBrokenByTheLowerNodeIndex) {
  // Two routes of equal cost 0 -> 1 -> 3 and 0 -> 2 -> 3, 2 pushed first: 1 is taken off the queue
  // first (equal f and g, lower index), reaches 3 first, and 2 finds no cheaper way.
  Edges e;
  e.out = {{{2, 1.0}, {1, 1.0}}, {{3, 1.0}}, {{3, 1.0}}, {}};
  const Route r = e.graph().astar({{0, 0.0}}, {{3, 0.0}}, kInf, std::vector<double>(4, 0.0));
  EXPECT_DOUBLE_EQ(r.cost, 2.0);
  EXPECT_EQ(r.nodes, (std::vector<std::int64_t>{0, 1, 3}));
}

TEST(RouteGraph, DistancesEqualTheRouteCostsBetweenEveryPair) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> weight(0.0, 5.0);
  const int n = 40;
  Edges e;
  e.out.resize(n);
  std::uniform_int_distribution<int> node(0, n - 1);
  for (int k = 0; k < 90; ++k) {
    const int a = node(rng), b = node(rng);
    const double w = weight(rng);
    e.out[static_cast<std::size_t>(a)].emplace_back(b, w);
    e.out[static_cast<std::size_t>(b)].emplace_back(a, w);
  }
  const auto g = e.graph();
  const std::vector<std::int64_t> sources{0, 5, 9, 5}, targets{1, 2, 3, 0, 5, 39, 2};
  const DoubleArray d = g.distances(sources, targets);
  ASSERT_EQ(d.rows(), 4);
  ASSERT_EQ(d.cols(), 7);
  const std::vector<double> zero(n, 0.0);
  int finite = 0;
  for (std::size_t i = 0; i < sources.size(); ++i)
    for (std::size_t j = 0; j < targets.size(); ++j) {
      const double want =
          sources[i] == targets[j] ? 0.0 : g.astar({{sources[i], 0.0}}, {{targets[j], 0.0}}, kInf, zero).cost;
      const double got = d(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      if (std::isfinite(want)) {
        EXPECT_NEAR(got, want, 1e-12);
        ++finite;
      } else {
        EXPECT_FALSE(std::isfinite(got));
      }
    }
  EXPECT_GT(finite, 10);
  EXPECT_THROW(g.distances({n}, {0}), InvalidArgument);
  EXPECT_THROW(g.distances({0}, {-1}), InvalidArgument);
}

TEST(RouteGraph, BadInputIsRefused) {
  EXPECT_THROW(RouteGraph({}, {}, {}), InvalidArgument);
  EXPECT_THROW(RouteGraph({1, 1}, {0}, {1.0}), InvalidArgument);
  EXPECT_THROW(RouteGraph({0, 1}, {0}, {}), InvalidArgument);
  EXPECT_THROW(RouteGraph({0, 1}, {5}, {1.0}), InvalidArgument);
  EXPECT_THROW(RouteGraph({0, 1}, {0}, {-1.0}), InvalidArgument);
  EXPECT_THROW(RouteGraph({0, 1}, {0}, {std::nan("")}), InvalidArgument);
  const RouteGraph g({0, 1, 1}, {1}, {1.0});
  const std::vector<double> h(2, 0.0);
  EXPECT_THROW(g.astar({{2, 0.0}}, {{1, 0.0}}, kInf, h), InvalidArgument);
  EXPECT_THROW(g.astar({{0, 0.0}}, {{-1, 0.0}}, kInf, h), InvalidArgument);
  EXPECT_THROW(g.astar({{0, 0.0}}, {{1, 0.0}}, kInf, std::vector<double>(3, 0.0)), InvalidArgument);
  EXPECT_THROW(g.astar({{0, std::nan("")}}, {{1, 0.0}}, kInf, h), InvalidArgument);
}
