/// @file Frontier.hpp
/// @brief Frontier extraction for local exploration (paper §II-E, after Yamauchi 1997):
///        frontier cells, their 8-connected groups and K-means representatives.
#pragma once

#include <vector>

#include "hybridmap/SensorModel.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

class SuperGrid;

/// Parameters of frontier extraction.
struct FrontierParams {
  /// Groups with fewer cells than this are dropped (noise, slivers); >= 1.
  int min_size = 3;
  /// Representatives per group (paper: 1 worked best); a group gets min(k, size) centres; >= 1.
  int k = 1;
  /// Upper bound on Lloyd iterations of K-means; 0 keeps the initial centres; >= 0.
  int kmeans_iterations = 20;

  /// @throws InvalidArgument naming the first bad field and what is accepted.
  void validate() const;
};

/// One frontier: a maximal 8-connected set of frontier cells. All cells are global cells
/// (patch origin + (column, row)).
struct FrontierGroup {
  /// The group's cells in row-major order (by y, then by x).
  std::vector<Cell> cells;
  /// Up to k distinct cells of the group: the K-means centres, each snapped to the nearest cell
  /// of the group, in centre order (two centres snapping to one cell give one representative).
  std::vector<Cell> representatives;
  /// Mean of the cells' indices (global cell units; the world point is (mean + 0.5) * cell size).
  double mean_x = 0.0;
  double mean_y = 0.0;

  std::size_t size() const { return cells.size(); }
};

/// Frontier cells of a region of a patch as a mask.
///
/// A cell is a frontier cell iff it lies inside `region`, is free (SensorModel::is_free) and at
/// least one of its 8 neighbours is unknown (log-odds exactly 0). Neighbours may lie outside the
/// region (in the patch's halo) and are read there; neighbours outside the patch are treated as
/// NOT unknown, so the patch border never produces frontiers by itself — give the patch a halo
/// of at least one cell (e.g. SuperGrid::grid_patch(key, 1)) to see unknown cells beyond the
/// region's edge.
/// @param[in] data   log-odds, data(r, c) is column c, row r
/// @param[in] model  decides which cells are free
/// @param[in] region rectangle of `data` to search; must lie inside it (empty is allowed)
/// @return a mask of region.height x region.width: 1 for frontier cells, 0 elsewhere.
/// @throws InvalidArgument if the region does not lie inside the patch.
StateArray frontier_mask(const Eigen::Ref<const LogOddsArray>& data, const SensorModel& model, const Rect& region);

/// Extracts the frontiers of a region of a patch (paper §II-E).
///
/// Frontier cells (see frontier_mask) are grouped by 8-connectivity (only cells inside the
/// region join a group); groups smaller than params.min_size are dropped; each group gets
/// representatives by K-means over its cells' indices with min(k, size) centres, initialised
/// deterministically at evenly spaced cells of the group's breadth-first order (from its first
/// row-major cell), ties in assignment going to the lower centre, then each centre is snapped to
/// the nearest cell of the group (ties to the first in row-major order).
/// Runs in time linear in the region size plus kmeans_iterations * k * (frontier cells).
/// @param[in] data   log-odds, data(r, c) is global cell (origin.x + c, origin.y + r)
/// @param[in] origin global cell of data(0, 0)
/// @param[in] model  decides which cells are free
/// @param[in] region rectangle of `data` (column/row coordinates) to search; must lie inside it
/// @param[in] params minimum size and K-means settings
/// @return the groups ordered by their first cell in row-major order (lowest y, then lowest x).
/// @throws InvalidArgument for invalid params or a region outside the patch.
std::vector<FrontierGroup> extract_frontiers(const Eigen::Ref<const LogOddsArray>& data, Cell origin,
                                             const SensorModel& model, const Rect& region,
                                             const FrontierParams& params = FrontierParams());

/// extract_frontiers over a region of a Patch.
std::vector<FrontierGroup> extract_frontiers(const Patch& patch, const SensorModel& model, const Rect& region,
                                             const FrontierParams& params = FrontierParams());

/// extract_frontiers over a whole Patch (its border cells see no unknown beyond the patch).
std::vector<FrontierGroup> extract_frontiers(const Patch& patch, const SensorModel& model,
                                             const FrontierParams& params = FrontierParams());

/// Frontiers of one grid of a super grid (the paper's "current grid"): searches the grid's
/// N x N cells, reading a one-cell halo of its neighbours, where absent grids read unknown, so a
/// free cell on the grid's edge next to an unobserved neighbour is a frontier. Uses the super
/// grid's sensor model.
std::vector<FrontierGroup> extract_grid_frontiers(const SuperGrid& sg, GridKey key,
                                                  const FrontierParams& params = FrontierParams());

}  // namespace hybridmap
