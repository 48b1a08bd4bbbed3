/// @file CostMatrix.hpp
/// @brief Travel costs among many cells of one patch, for a travelling-salesman tour over a dense
///        map's frontiers (DESIGN §7, strategy `tour`; as FUEL, Zhou et al. RA-L 2021, keeps a
///        table of costs between frontier viewpoints): one Dijkstra per source, each stopped as
///        soon as every target's cost is final.
#pragma once

#include <cstdint>
#include <vector>

#include "hybridmap/LocalPlanner.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

/// Moves each of `cells` (global cells; they may lie outside the patch) to the nearest traversable
/// cell of the planner's patch (LocalPlanner::traversable, without any start escape zone) within
/// `radius` cells, by centre distance (a disc); ties go to the first cell in row-major order.
///
/// A frontier's representative is a free cell next to unknown space and may sit where the robot
/// cannot stand (at a door jamb): searches from and to it would all read +inf.
/// @param[out] found if not null, resized to cells.size(): 1 where a traversable cell was found
///                   (the returned cell), 0 where none was (the returned cell is the given one)
/// @return one cell per input cell.
/// @throws InvalidArgument for radius < 0.
std::vector<Cell> snap_to_traversable(const LocalPlanner& planner, const std::vector<Cell>& cells, int radius,
                                      std::vector<std::uint8_t>* found = nullptr);

/// costs(i, j) = the planner's least cost from sources[i] to targets[j] (LocalPlanner::search(start,
/// targets), then cost()), +inf where unreachable. A source or a target outside the patch gives an
/// all-inf row or column; every other entry equals what a whole-patch search from that source reads.
///
/// Each search stops once all targets inside the patch are final, so it explores only as far as
/// the dearest reachable target (a target that cannot be reached makes it cover the source's
/// whole reachable region). Costs are not symmetric in general: a step is charged by the cell it
/// enters, and the start of a search has no heading and its own escape zone.
/// The planner's last search is left as it was (LocalPlanner::costs_from).
/// @return a sources.size() x targets.size() array (rows = sources).
DoubleArray cost_matrix(LocalPlanner& planner, const std::vector<Cell>& sources, const std::vector<Cell>& targets);

}  // namespace hybridmap
