/// @file CostMatrix.cpp
/// @brief Snapping tour candidates to traversable cells; bounded Dijkstra searches between them.
#include "hybridmap/CostMatrix.hpp"

#include <limits>
#include <string>

namespace hybridmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// The nearest traversable patch cell within `radius` of `c` (row-major first on ties), if any.
bool nearest_traversable(const LocalPlanner& planner, Cell c, int radius, Cell* out) {
  const StateArray& trav = planner.traversable();
  const Cell o = planner.origin();
  const CellIndex cx = c.x - o.x, cy = c.y - o.y;
  const CellIndex r = radius;
  const CellIndex y0 = std::max<CellIndex>(0, cy - r), y1 = std::min<CellIndex>(planner.height() - 1, cy + r);
  const CellIndex x0 = std::max<CellIndex>(0, cx - r), x1 = std::min<CellIndex>(planner.width() - 1, cx + r);
  CellIndex best = r * r + 1;  // squared centre distance; beyond the disc
  for (CellIndex y = y0; y <= y1; ++y) {
    for (CellIndex x = x0; x <= x1; ++x) {
      const CellIndex d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
      if (d2 < best && trav(y, x) != 0) {
        best = d2;
        *out = Cell{x + o.x, y + o.y};
      }
    }
  }
  return best <= r * r;
}

}  // namespace

std::vector<Cell> snap_to_traversable(const LocalPlanner& planner, const std::vector<Cell>& cells, int radius,
                                      std::vector<std::uint8_t>* found) {
  if (radius < 0) {
    throw InvalidArgument("snap radius = " + std::to_string(radius) + " is invalid; accepted: an integer >= 0 (cells)");
  }
  std::vector<Cell> out(cells);
  if (found != nullptr) found->assign(cells.size(), 0);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const bool ok = nearest_traversable(planner, cells[k], radius, &out[k]);
    if (found != nullptr) (*found)[k] = ok ? 1 : 0;
  }
  return out;
}

DoubleArray cost_matrix(LocalPlanner& planner, const std::vector<Cell>& sources, const std::vector<Cell>& targets) {
  const auto n_src = static_cast<Eigen::Index>(sources.size());
  const auto n_tgt = static_cast<Eigen::Index>(targets.size());
  DoubleArray costs = DoubleArray::Constant(n_src, n_tgt, kInf);
  // Only targets inside the patch may bound a search (search() rejects the others).
  std::vector<Cell> inside;
  std::vector<Eigen::Index> column;
  for (Eigen::Index j = 0; j < n_tgt; ++j) {
    if (planner.contains(targets[static_cast<std::size_t>(j)])) {
      inside.push_back(targets[static_cast<std::size_t>(j)]);
      column.push_back(j);
    }
  }
  if (inside.empty()) return costs;
  for (Eigen::Index i = 0; i < n_src; ++i) {
    const Cell s = sources[static_cast<std::size_t>(i)];
    if (!planner.contains(s)) continue;
    const std::vector<double> row = planner.costs_from(s, inside);
    for (std::size_t k = 0; k < inside.size(); ++k) costs(i, column[k]) = row[k];
  }
  return costs;
}

}  // namespace hybridmap
