#include "hybridmap/RouteGraph.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <tuple>

#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

void require_node(std::int64_t u, std::int64_t n, const char* name) {
  if (u < 0 || u >= n) {
    throw InvalidArgument(std::string(name) + " = " + std::to_string(u) +
                          " is invalid; accepted: a node index in [0, " + std::to_string(n) + ")");
  }
}

}  // namespace

RouteGraph::RouteGraph(std::vector<std::int64_t> offsets, std::vector<std::int64_t> targets,
                       std::vector<double> weights)
    : offsets_(std::move(offsets)), targets_(std::move(targets)), weights_(std::move(weights)) {
  require(!offsets_.empty() && offsets_.front() == 0, "offsets[0]", offsets_.empty() ? -1 : offsets_.front(),
          "0 (and offsets of length node count + 1)");
  require(targets_.size() == weights_.size(), "weights size", weights_.size(), "one weight per target");
  require(offsets_.back() == static_cast<std::int64_t>(targets_.size()), "offsets[-1]", offsets_.back(),
          "the number of edges");
  for (std::size_t u = 0; u + 1 < offsets_.size(); ++u) {
    require(offsets_[u] <= offsets_[u + 1], "offsets", offsets_[u + 1], "a non-decreasing sequence");
  }
  const std::int64_t n = node_count();
  for (std::size_t e = 0; e < targets_.size(); ++e) {
    require_node(targets_[e], n, "targets[e]");
    require(std::isfinite(weights_[e]) && weights_[e] >= 0.0, "weight", weights_[e], "a finite value >= 0");
  }
}

Route RouteGraph::astar(const std::vector<std::pair<std::int64_t, double>>& start_edges,
                        const std::vector<std::pair<std::int64_t, double>>& goal_edges, double direct,
                        const std::vector<double>& heuristic) const {
  const std::int64_t n = node_count();
  require(static_cast<std::int64_t>(heuristic.size()) == n, "heuristic size", heuristic.size(), "one value per node");
  require(!std::isnan(direct) && direct >= 0.0, "direct", direct, "a cost >= 0 or +inf");
  std::vector<double> goal_w(static_cast<std::size_t>(n), kInf);
  for (const auto& [u, w] : goal_edges) {
    require_node(u, n, "goal edge node");
    require(!std::isnan(w) && w >= 0.0, "goal edge weight", w, "a cost >= 0");
    goal_w[static_cast<std::size_t>(u)] = w;  // the last one given for a node wins
  }
  std::vector<double> dist(static_cast<std::size_t>(n), kInf);
  std::vector<std::int64_t> parent(static_cast<std::size_t>(n), -1);
  using Entry = std::tuple<double, double, std::int64_t>;  // (f, g, node): ties by g, then node
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  for (const auto& [u, w] : start_edges) {
    require_node(u, n, "start edge node");
    require(!std::isnan(w) && w >= 0.0, "start edge weight", w, "a cost >= 0");
    const auto i = static_cast<std::size_t>(u);
    if (w < dist[i]) {
      dist[i] = w;
      parent[i] = -1;
      queue.emplace(w + heuristic[i], w, u);
    }
  }
  Route route;
  double best = direct;
  std::int64_t best_last = -1;
  while (!queue.empty()) {
    const auto [f, d, u] = queue.top();
    queue.pop();
    if (f >= best) break;
    const auto ui = static_cast<std::size_t>(u);
    if (d > dist[ui]) continue;
    ++route.expanded;
    if (d + goal_w[ui] < best) {
      best = d + goal_w[ui];
      best_last = u;
    }
    for (std::int64_t e = offsets_[ui]; e < offsets_[ui + 1]; ++e) {
      const auto ei = static_cast<std::size_t>(e);
      const double nd = d + weights_[ei];
      const auto vi = static_cast<std::size_t>(targets_[ei]);
      if (nd < dist[vi]) {
        dist[vi] = nd;
        parent[vi] = u;
        queue.emplace(nd + heuristic[vi], nd, targets_[ei]);
      }
    }
  }
  route.cost = best;
  if (!std::isfinite(best)) return route;
  for (std::int64_t u = best_last; u != -1; u = parent[static_cast<std::size_t>(u)]) route.nodes.push_back(u);
  std::reverse(route.nodes.begin(), route.nodes.end());
  return route;
}

DoubleArray RouteGraph::distances(const std::vector<std::int64_t>& sources,
                                  const std::vector<std::int64_t>& targets) const {
  const std::int64_t n = node_count();
  for (const auto s : sources) require_node(s, n, "source");
  for (const auto t : targets) require_node(t, n, "target");
  DoubleArray out =
      DoubleArray::Constant(static_cast<Eigen::Index>(sources.size()), static_cast<Eigen::Index>(targets.size()), kInf);
  std::vector<double> dist(static_cast<std::size_t>(n), kInf);
  std::vector<std::uint8_t> is_target(static_cast<std::size_t>(n), 0), done(static_cast<std::size_t>(n), 0);
  std::size_t distinct = 0;
  for (const auto t : targets) {
    if (!is_target[static_cast<std::size_t>(t)]) ++distinct;
    is_target[static_cast<std::size_t>(t)] = 1;
  }
  using Entry = std::pair<double, std::int64_t>;
  for (std::size_t i = 0; i < sources.size(); ++i) {
    std::fill(dist.begin(), dist.end(), kInf);
    std::fill(done.begin(), done.end(), 0);
    std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
    dist[static_cast<std::size_t>(sources[i])] = 0.0;
    queue.emplace(0.0, sources[i]);
    std::size_t left = distinct;
    while (!queue.empty() && left > 0) {
      const auto [d, u] = queue.top();
      queue.pop();
      const auto ui = static_cast<std::size_t>(u);
      if (done[ui]) continue;
      done[ui] = 1;
      if (is_target[ui]) --left;
      for (std::int64_t e = offsets_[ui]; e < offsets_[ui + 1]; ++e) {
        const auto ei = static_cast<std::size_t>(e);
        const auto vi = static_cast<std::size_t>(targets_[ei]);
        const double nd = d + weights_[ei];
        if (nd < dist[vi]) {
          dist[vi] = nd;
          queue.emplace(nd, targets_[ei]);
        }
      }
    }
    for (std::size_t j = 0; j < targets.size(); ++j) {
      out(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = dist[static_cast<std::size_t>(targets[j])];
    }
  }
  return out;
}

}  // namespace hybridmap
