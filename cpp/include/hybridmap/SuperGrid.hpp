/// @file SuperGrid.hpp
/// @brief The paper's "super grid" (§II-A/B): fixed-size occupancy grids in a hash map,
///        created on first write, seen as one unbounded global grid.
#pragma once

#include <memory>
#include <unordered_map>
#include <vector>

#include "hybridmap/OccupancyGrid.hpp"
#include "hybridmap/SensorModel.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

class SuperGrid {
 public:
  /// @param[in] grid_cells side N of each grid in cells (>= 3)
  /// @param[in] cell_size  metres per cell (> 0, finite)
  /// @throws InvalidArgument naming the bad value.
  explicit SuperGrid(int grid_cells = 49, double cell_size = 0.07, SensorModel model = SensorModel());

  int grid_cells() const { return n_; }
  double cell_size() const { return cell_; }
  const SensorModel& model() const { return model_; }

  // --- coordinates (floor semantics everywhere) ---
  Cell world_to_cell(double x, double y) const;
  /// World coordinates of the centre of a cell.
  void cell_center(Cell c, double& x, double& y) const;
  GridKey key_of(Cell c) const;
  /// Local coordinates of a global cell inside its grid, each in [0, N).
  Cell local_of(Cell c) const;
  /// Global cell of local (0, 0) of a grid.
  Cell grid_origin(GridKey k) const {
    return Cell{static_cast<CellIndex>(k.ix) * n_, static_cast<CellIndex>(k.iy) * n_};
  }
  GridKey key_of_world(double x, double y) const { return key_of(world_to_cell(x, y)); }

  // --- cells ---
  /// Log-odds of a cell; 0 (unknown) when its grid does not exist. Never allocates.
  LogOdds get(Cell c) const;
  CellState state(Cell c) const { return model_.classify(get(c)); }
  /// Overwrites a cell, creating its grid.
  void set(Cell c, LogOdds value);
  /// Adds a log-odds update with clamping, creating the grid.
  void update(Cell c, LogOdds delta);

  // --- grids ---
  bool has_grid(GridKey k) const { return grids_.count(k) != 0; }
  const OccupancyGrid* find(GridKey k) const;
  OccupancyGrid* find(GridKey k);
  /// The grid of a key, created (all unknown) if absent.
  OccupancyGrid& grid(GridKey k);
  std::size_t grid_count() const { return grids_.size(); }
  /// Keys of all allocated grids, sorted by (ix, iy).
  std::vector<GridKey> keys() const;

  /// Adds a dense block of updates onto the map with clamping, walking the grids the block
  /// overlaps and adding row segments (not one hash lookup per cell). Grids whose part of the
  /// block is all zero are neither created nor touched.
  /// @param[in] origin global cell of data[0]; @param[in] stride floats between rows.
  void add_block(Cell origin, const float* data, CellIndex width, CellIndex height, CellIndex stride);
  /// As add_block, for a block of small marks whose update is lut[mark] (lut[0] must be 0).
  void add_marks(Cell origin, const std::uint8_t* marks, CellIndex width, CellIndex height, CellIndex stride,
                 const float* lut);

  // --- dense views ---
  /// A dense copy of any rectangle; absent grids read as 0 (unknown).
  Patch patch(Cell origin, CellIndex width, CellIndex height) const;
  /// One grid plus `halo` cells of its neighbours on every side ((N + 2 halo)^2 cells).
  Patch grid_patch(GridKey k, int halo) const;
  /// Inclusive cell bounds of all allocated grids; false when the map is empty.
  bool bounding_box(Cell& min_cell, Cell& max_cell) const;
  /// Dense copy of the bounding box of all grids (empty patch when nothing was allocated).
  Patch export_dense() const;

  std::size_t memory_bytes() const;
  void clear() { grids_.clear(); }

 private:
  int n_;
  double cell_;
  SensorModel model_;
  std::unordered_map<GridKey, std::unique_ptr<OccupancyGrid>, GridKeyHash> grids_;
};

}  // namespace hybridmap
