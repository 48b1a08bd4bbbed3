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
  std::int64_t ix = floor_int(x0);
  std::int64_t iy = floor_int(y0);
  const std::int64_t ex = floor_int(x1);
  const std::int64_t ey = floor_int(y1);
  const double dx = x1 - x0;
  const double dy = y1 - y0;
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0);
  const int sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  constexpr double inf = std::numeric_limits<double>::infinity();
  const double tdx = sx != 0 ? std::abs(1.0 / dx) : inf;
  const double tdy = sy != 0 ? std::abs(1.0 / dy) : inf;
  double tmx =
      sx > 0 ? (static_cast<double>(ix) + 1.0 - x0) * tdx : (sx < 0 ? (x0 - static_cast<double>(ix)) * tdx : inf);
  double tmy =
      sy > 0 ? (static_cast<double>(iy) + 1.0 - y0) * tdy : (sy < 0 ? (y0 - static_cast<double>(iy)) * tdy : inf);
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

/// Which cells a walk visits.
enum class Connectivity : std::uint8_t {
  Four,   ///< every cell the segment passes through (exact, Amanatides–Woo): the laser simulator
  Eight,  ///< one cell per step along the major axis (8-connected line): the map updates
};

namespace detail {
/// Rounds to the nearest integer without a libm call (|v| < 2^62).
inline std::int64_t round_fixed(double v) { return static_cast<std::int64_t>(v >= 0.0 ? v + 0.5 : v - 0.5); }

template <bool XMajor, class Visit>
inline std::int64_t line_steps(std::int64_t ia, std::int64_t sa, std::int64_t steps, std::int64_t b_fp,
                               std::int64_t step_fp, std::int64_t ea, std::int64_t eb, Visit& visit) {
  const double inv = 1.0 / static_cast<double>(steps);
  double t = 0.0;
  for (std::int64_t k = 1; k < steps; ++k) {
    ia += sa;
    t += inv;
    const std::int64_t ib = b_fp >> 32;  // arithmetic shift: floor, also for negative cells
    b_fp += step_fp;
    if (!(XMajor ? visit(ia, ib, t) : visit(ib, ia, t))) return k + 1;
  }
  XMajor ? visit(ea, eb, 1.0) : visit(eb, ea, 1.0);
  return steps + 1;
}
}  // namespace detail

/// 8-connected variant of walk_ray: one cell per column (x-major) or row (y-major), the cell
/// holding the segment at that column's (row's) centre line, from the start point's cell to the
/// end point's cell. A segment running within 2^-32 of a cell boundary can have its cells in
/// between one cell beyond the end points' rows (columns): the rounding of the accumulator. About 1.4x fewer cells than
/// the exact walk, in a branch-free loop (the minor coordinate is a 32.32 fixed-point accumulator), which is what the
/// per-scan map update needs. t_enter is the fraction of the major-axis distance.
template <class Visit>
inline std::int64_t walk_line(double x0, double y0, double x1, double y1, Visit&& visit) {
  const std::int64_t ix0 = floor_int(x0);
  const std::int64_t iy0 = floor_int(y0);
  const std::int64_t ex = floor_int(x1);
  const std::int64_t ey = floor_int(y1);
  const std::int64_t nx = ex > ix0 ? ex - ix0 : ix0 - ex;
  const std::int64_t ny = ey > iy0 ? ey - iy0 : iy0 - ey;
  if (!visit(ix0, iy0, 0.0)) return 1;
  if (nx == 0 && ny == 0) return 1;
  constexpr double kOne = 4294967296.0;  // 2^32
  if (nx >= ny) {
    const std::int64_t sa = x1 > x0 ? 1 : -1;
    const double slope = (y1 - y0) / (x1 - x0);
    // y at the centre line of the first stepped column, then one slope per column.
    const double b_first = y0 + (static_cast<double>(ix0 + sa) + 0.5 - x0) * slope;
    return detail::line_steps<true>(ix0, sa, nx, detail::round_fixed(b_first * kOne),
                                    detail::round_fixed(slope * static_cast<double>(sa) * kOne), ex, ey, visit);
  }
  const std::int64_t sa = y1 > y0 ? 1 : -1;
  const double slope = (x1 - x0) / (y1 - y0);
  const double b_first = x0 + (static_cast<double>(iy0 + sa) + 0.5 - y0) * slope;
  return detail::line_steps<false>(iy0, sa, ny, detail::round_fixed(b_first * kOne),
                                   detail::round_fixed(slope * static_cast<double>(sa) * kOne), ey, ex, visit);
}

}  // namespace hybridmap
