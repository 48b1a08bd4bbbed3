/// @file RouteGraph.hpp
/// @brief The sparse level of a hierarchical plan: a weighted directed graph over gateways (and
///        area hubs) in compressed-row form, searched by A* from a virtual start to a virtual goal.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "hybridmap/types.hpp"

namespace hybridmap {

/// A route found by RouteGraph::astar: the nodes from the first one after the virtual start to the
/// last one before the virtual goal, and the route's cost.
struct Route {
  std::vector<std::int64_t> nodes;  ///< empty when the direct start-goal link is the best route
  double cost = 0.0;                ///< +inf (and no nodes) when the goal cannot be reached
  int expanded = 0;                 ///< nodes taken off the queue
};

/// Directed graph with non-negative finite weights: the out-edges of node u are
/// targets[offsets[u] .. offsets[u + 1]) with their weights, in the order given.
class RouteGraph {
 public:
  /// @param[in] offsets n + 1 non-decreasing indices into targets, offsets[0] = 0
  /// @param[in] targets node index of each edge, in [0, n)
  /// @param[in] weights weight of each edge (finite, >= 0)
  /// @throws InvalidArgument for inconsistent arrays or a bad weight.
  RouteGraph(std::vector<std::int64_t> offsets, std::vector<std::int64_t> targets, std::vector<double> weights);

  std::int64_t node_count() const { return static_cast<std::int64_t>(offsets_.size()) - 1; }
  std::int64_t edge_count() const { return static_cast<std::int64_t>(targets_.size()); }

  /// A* from a virtual start (linked to each node of `start_edges` at its weight) to a virtual goal
  /// (linked from each node of `goal_edges`), with `direct` the cost of the start-goal link itself
  /// (+inf: none) and `heuristic[u]` a lower bound of u's remaining cost (finite, >= 0; admissible
  /// bounds give the optimum: a node is reopened when a cheaper way to it turns up).
  ///
  /// The queue orders entries by (f, g, node): among equal keys the lower node index comes first,
  /// so the route is the same on every platform. The search stops when the queue's least f is no
  /// better than the best route found.
  /// @throws InvalidArgument for a node index out of range, a heuristic of the wrong size, or a
  ///         negative or NaN weight.
  Route astar(const std::vector<std::pair<std::int64_t, double>>& start_edges,
              const std::vector<std::pair<std::int64_t, double>>& goal_edges, double direct,
              const std::vector<double>& heuristic) const;

  /// out(i, j) = the least cost from sources[i] to targets[j] (+inf if unreachable): one Dijkstra
  /// per source, stopped once every target is settled. Travel costs among tour candidates.
  /// @throws InvalidArgument for a node index out of range.
  DoubleArray distances(const std::vector<std::int64_t>& sources, const std::vector<std::int64_t>& targets) const;

 private:
  std::vector<std::int64_t> offsets_;
  std::vector<std::int64_t> targets_;
  std::vector<double> weights_;
};

}  // namespace hybridmap
