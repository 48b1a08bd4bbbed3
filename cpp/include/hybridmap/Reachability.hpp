/// @file Reachability.hpp
/// @brief The ground truth of exploration coverage: the free space a disc robot can reach from its
///        start, resampled to the map's cells (DESIGN §7, "coverage_reachable").
#pragma once

#include <cstdint>

#include "hybridmap/WorldRaster.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

/// Map-resolution mask of the reachable free space and where it sits in the global cell frame.
struct ReachableReference {
  StateArray mask;            ///< rows = y; 1 = a reference cell the map should mark free
  std::int64_t origin_x = 0;  ///< global cell x of mask(0, 0): floor(x0 / cell)
  std::int64_t origin_y = 0;  ///< global cell y of mask(0, 0): floor(y0 / cell)
  std::int64_t count = 0;     ///< number of reference cells
};

/// Reference cells for a disc robot of `radius` starting at (x, y): the map cells (edge `cell`,
/// global frame, cell (i, j) = [i cell, (i+1) cell) x [j cell, (j+1) cell)) that cover the world
/// raster, of which a cell counts if its 3 x 3 sample points at fractions 0.1, 0.5, 0.9 of its
/// edge all lie in free pixels and its centre sample's pixel lies within `radius` (Euclidean,
/// between pixel centres) of the centre of a pixel the disc can reach
/// (WorldRaster::disc_reachable_mask: only through gaps the disc fits through, by the exact
/// footprint test). The disc's own radius, not radius + safety: what it can touch.
///
/// The sweep test is band-limited (only the pixels within `radius` are looked at) and evaluated
/// only at the centre samples, so memory stays at one byte and one 16-bit distance per pixel.
/// The squared distances are formed as the exact distance transform forms them, so the result
/// equals thresholding distance_transform(disc_reachable_mask) at `radius`.
///
/// @param[in] world  the world raster
/// @param[in] cell   map cell edge in metres, finite and > 0
/// @param[in] radius robot radius in metres, finite and >= 0
/// @param[in] x,y    start of the disc's centre, inside the raster
/// @throws InvalidArgument for a bad cell or radius, or a start outside the raster.
ReachableReference reachable_reference(const WorldRaster& world, double cell, double radius, double x, double y);

}  // namespace hybridmap
