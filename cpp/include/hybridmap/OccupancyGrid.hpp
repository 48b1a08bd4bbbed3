/// @file OccupancyGrid.hpp
/// @brief One fixed N x N block of log-odds cells that knows its grid key.
#pragma once

#include <vector>

#include "hybridmap/types.hpp"

namespace hybridmap {

/// A fixed-size occupancy grid: N x N float log-odds, row-major (row = local y, column = local x),
/// all 0 (unknown) when created. Local cell (lx, ly) is global cell (ix * N + lx, iy * N + ly).
class OccupancyGrid {
 public:
  /// @throws InvalidArgument if n < 3.
  OccupancyGrid(GridKey key, int n);

  GridKey key() const { return key_; }
  int size() const { return n_; }
  /// Global cell of local (0, 0).
  Cell origin() const { return Cell{static_cast<CellIndex>(key_.ix) * n_, static_cast<CellIndex>(key_.iy) * n_}; }

  LogOdds at(int lx, int ly) const { return data_[static_cast<std::size_t>(ly) * n_ + lx]; }
  LogOdds& at(int lx, int ly) { return data_[static_cast<std::size_t>(ly) * n_ + lx]; }
  float* data() { return data_.data(); }
  const float* data() const { return data_.data(); }
  float* row(int ly) { return data_.data() + static_cast<std::size_t>(ly) * n_; }
  const float* row(int ly) const { return data_.data() + static_cast<std::size_t>(ly) * n_; }

  /// Number of cells with log-odds != 0.
  std::size_t observed_cells() const;

 private:
  GridKey key_;
  int n_;
  std::vector<float> data_;
};

}  // namespace hybridmap
