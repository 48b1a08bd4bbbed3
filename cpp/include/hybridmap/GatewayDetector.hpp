/// @file GatewayDetector.hpp
/// @brief Metric gateway detection on the four edges of a grid (paper §II-C).
#pragma once

#include <string>
#include <vector>

#include "hybridmap/SensorModel.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

class SuperGrid;

/// A metric gateway (paper §II-C): a maximal run of edge cells that are free with clearance on
/// both sides of the edge.
struct Gateway {
  GridKey key;            ///< grid the gateway belongs to
  Edge edge;              ///< edge of that grid it lies on
  int first = 0;          ///< first cell of the run along the edge, local coordinate (x for N/S, y for E/W)
  int last = 0;           ///< last cell of the run (inclusive)
  double center_x = 0.0;  ///< world x of the centre of the run on the line between the two grids
  double center_y = 0.0;  ///< world y of the centre of the run on the line between the two grids
  double width = 0.0;     ///< (last - first + 1) * cell size, metres

  int cells() const { return last - first + 1; }
  bool operator==(const Gateway& o) const {
    return key == o.key && edge == o.edge && first == o.first && last == o.last;
  }
};

/// Parameters of gateway detection.
struct GatewayParams {
  /// Cells checked perpendicular to the edge on each side of it (paper: 0.35 m = 5 cells of 7 cm).
  int lookahead_cells = 5;
  /// Shortest run that counts as a gateway (0.56 m / 0.07 m = 8 cells).
  int min_width_cells = 8;

  /// @throws InvalidArgument unless lookahead_cells is in [1, N - 1] and min_width_cells in [1, N].
  void validate(int grid_cells) const;
};

/// Detects the gateways of grid `key` of a super grid.
///
/// Reads the grid with a halo of `lookahead_cells` (SuperGrid::grid_patch), so cells of absent
/// neighbour grids read unknown and block gateways, as the paper requires.
/// @return gateways ordered by edge (N, E, S, W), then by `first`.
/// @throws InvalidArgument for invalid params.
std::vector<Gateway> detect_gateways(const SuperGrid& sg, GridKey key, const GatewayParams& params = GatewayParams());

/// Detects the gateways of grid `key` from a dense patch holding the grid and its surroundings.
///
/// An edge cell is "free with clearance" iff it and the `lookahead_cells` cells perpendicular to
/// the edge on each side — inward inside this grid, outward inside the adjacent grid — are all
/// free (SensorModel::is_free). Maximal runs of such cells of at least `min_width_cells` are
/// gateways.
/// @param[in] patch  log-odds; must cover the grid plus `lookahead_cells` beyond each edge
///                   (e.g. SuperGrid::grid_patch(key, halo) with halo >= lookahead_cells)
/// @param[in] key    grid key; the grid's local (0, 0) is global cell (key.ix * N, key.iy * N)
/// @param[in] grid_cells N (>= 3)
/// @param[in] cell_size metres per cell (> 0, finite), for centres and widths
/// @param[in] model  decides which cells are free
/// @param[in] params lookahead and minimum width
/// @return gateways ordered by edge (N, E, S, W), then by `first`.
/// @throws InvalidArgument for invalid arguments or a patch that does not cover the region.
std::vector<Gateway> detect_gateways(const Patch& patch, GridKey key, int grid_cells, double cell_size,
                                     const SensorModel& model, const GatewayParams& params = GatewayParams());

}  // namespace hybridmap
