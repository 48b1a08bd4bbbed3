/// @file DistanceTransform.hpp
/// @brief Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, "Distance Transforms
///        of Sampled Functions", Theory of Computing 8, 2012): the squared distance is the lower
///        envelope of parabolas, computed by two separable 1D passes (rows, then columns).
#pragma once

#include "hybridmap/types.hpp"

namespace hybridmap {

/// Distance from each cell centre to the centre of the nearest obstacle cell.
///
/// Rows are y, columns are x (as everywhere in the core): neighbouring columns are `spacing_x`
/// apart, neighbouring rows `spacing_y`. The result is exact (no chamfer approximation) up to
/// floating point: d(r, c) = min over obstacles (r', c') of
/// sqrt((spacing_x (c - c'))^2 + (spacing_y (r - r'))^2). Runs in O(rows * cols).
///
/// @param[in] obstacles          any nonzero entry is an obstacle cell
/// @param[in] spacing_x          distance between the centres of horizontally adjacent cells (> 0, finite)
/// @param[in] spacing_y          distance between the centres of vertically adjacent cells (> 0, finite)
/// @param[in] border_is_obstacle when true, the ring of cells just outside the array (row -1,
///                               row rows, column -1, column cols, corners included) counts as obstacles
/// @return same shape as `obstacles`; 0 on obstacle cells, +inf where there is no obstacle at all.
/// @throws InvalidArgument if a spacing is not positive and finite.
DoubleArray distance_transform(const Eigen::Ref<const StateArray>& obstacles, double spacing_x, double spacing_y,
                               bool border_is_obstacle);

}  // namespace hybridmap
