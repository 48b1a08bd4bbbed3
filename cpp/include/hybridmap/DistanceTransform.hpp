/// @file DistanceTransform.hpp
/// @brief Exact Euclidean distance transform (Felzenszwalb & Huttenlocher, "Distance Transforms
///        of Sampled Functions", Theory of Computing 8, 2012): the squared distance is the lower
///        envelope of parabolas, computed by two separable 1D passes (rows, then columns).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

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

/// Receives one row of distances: (row index, pointer to `cols` values, valid during the call only).
using DistanceRowSink = std::function<void(Eigen::Index, const double*)>;

/// The same distances as distance_transform(), handed to `emit` row by row (row 0 first), bit for
/// bit equal. It keeps one column distance per cell as a 16-bit integer (32-bit when there are
/// 65 534 rows or more) and a few rows of doubles: a kilometre world at image resolution never
/// needs a whole array of doubles for a threshold, a maximum or a narrower copy. `obstacles` is read
/// in full before the first row is emitted: the sink may overwrite it.
/// @throws InvalidArgument if a spacing is not positive and finite.
void distance_transform_rows(const Eigen::Ref<const StateArray>& obstacles, double spacing_x, double spacing_y,
                             bool border_is_obstacle, const DistanceRowSink& emit);

/// The first (column) pass of distance_transform() for a binary input, kept as one integer per cell
/// (16-bit; 32-bit from 65 534 rows): rows of distances at any spacing come from it, all of them or
/// a chosen few again, bit for bit as distance_transform(), without redoing the pass.
class DistanceColumns {
 public:
  /// @param[in] obstacles          any nonzero entry is an obstacle cell (read here only)
  /// @param[in] border_is_obstacle as distance_transform()
  DistanceColumns(const Eigen::Ref<const StateArray>& obstacles, bool border_is_obstacle);

  Eigen::Index rows() const { return rows_; }
  Eigen::Index cols() const { return cols_; }

  /// Every row, row 0 first.
  /// @throws InvalidArgument if a spacing is not positive and finite.
  void emit_all(double spacing_x, double spacing_y, const DistanceRowSink& emit) const;

  /// The rows listed in `which`, in that order.
  /// @throws InvalidArgument for a bad spacing or a row outside [0, rows).
  void emit_rows(double spacing_x, double spacing_y, const std::vector<Eigen::Index>& which,
                 const DistanceRowSink& emit) const;

 private:
  template <typename D, typename RowAt>
  void emit_impl(const std::vector<D>& dist, double spacing_x, double spacing_y, Eigen::Index count, RowAt row_at,
                 const DistanceRowSink& emit) const;

  Eigen::Index rows_, cols_;
  bool border_;
  std::vector<std::uint16_t> d16_;
  std::vector<std::uint32_t> d32_;
};

}  // namespace hybridmap
