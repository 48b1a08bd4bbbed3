/// @file RayWalker.hpp
/// @brief The one ray-walking primitive of the core: an exact grid traversal
///        (Amanatides & Woo, "A Fast Voxel Traversal Algorithm", 1987) used by the window
///        update, the dense baseline and the laser simulator.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#include "hybridmap/types.hpp"

namespace hybridmap {

/// Visits, in order, every cell of a unit lattice that the segment (x0, y0) -> (x1, y1) passes
/// through (coordinates in cell units: cell (i, j) covers [i, i+1) x [j, j+1)).
/// The first visited cell contains the start, the last one the end point.
///
/// @param[in] visit callable `bool(std::int64_t ix, std::int64_t iy, double t_enter)`; t_enter in
///            [0, 1] is the fraction of the segment at which the ray enters the cell. Returning
///            false stops the walk.
/// @return the number of cells visited.
template <class Visit>
inline std::int64_t walk_ray(double x0, double y0, double x1, double y1, Visit&& visit) {
  std::int64_t ix = static_cast<std::int64_t>(std::floor(x0));
  std::int64_t iy = static_cast<std::int64_t>(std::floor(y0));
  const std::int64_t ex = static_cast<std::int64_t>(std::floor(x1));
  const std::int64_t ey = static_cast<std::int64_t>(std::floor(y1));
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0);
  const int sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double tdx = sx != 0 ? std::abs(1.0 / dx) : inf;
  const double tdy = sy != 0 ? std::abs(1.0 / dy) : inf;
  double tmx = sx > 0 ? (static_cast<double>(ix) + 1.0 - x0) * tdx : (sx < 0 ? (x0 - static_cast<double>(ix)) * tdx : inf);
  double tmy = sy > 0 ? (static_cast<double>(iy) + 1.0 - y0) * tdy : (sy < 0 ? (y0 - static_cast<double>(iy)) * tdy : inf);
  // Cells still to cross on each axis: the walk ends exactly in the end point's cell even when
  // rounding makes tmx and tmy tie at a corner.
  std::int64_t nx = ex > ix ? ex - ix : ix - ex;
  std::int64_t ny = ey > iy ? ey - iy : iy - ey;
  double t = 0.0;
  std::int64_t count = 1;
  if (!visit(ix, iy, 0.0)) return count;
  while (nx > 0 || ny > 0) {
    if (ny == 0 || (nx > 0 && tmx < tmy)) {
      t = tmx;
      tmx += tdx;
      ix += sx;
      --nx;
    } else {
      t = tmy;
      tmy += tdy;
      iy += sy;
      --ny;
    }
    ++count;
    if (!visit(ix, iy, t > 1.0 ? 1.0 : t)) return count;
  }
  return count;
}

}  // namespace hybridmap
