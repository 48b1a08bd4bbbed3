/// @file DenseGrid.hpp
/// @brief The global-grid baseline: one dense log-odds grid grown over what is observed, with the
///        same sensor model and per-scan semantics as the window (see Window::integrate).
#pragma once

#include <vector>

#include "hybridmap/ScanIntegration.hpp"
#include "hybridmap/SensorModel.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

class DenseGrid {
 public:
  /// @param[in] cell_size metres per cell (> 0)
  /// @param[in] growth_cells extra cells added on each side when the grid must grow (>= 0)
  explicit DenseGrid(double cell_size = 0.07, SensorModel model = SensorModel(), int growth_cells = 64);

  /// Integrates a scan directly into the grid: same result as Window::integrate followed by
  /// Window::transfer (one update per cell per scan, hit wins, max-range beams free only).
  std::size_t integrate(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy = InvalidBeams::Reject);

  /// Makes sure the inclusive cell rectangle is stored (reallocating and copying if needed).
  void ensure(Cell min_cell, Cell max_cell);

  double cell_size() const { return cell_; }
  const SensorModel& model() const { return model_; }
  Cell origin() const { return origin_; }
  CellIndex width() const { return width_; }
  CellIndex height() const { return height_; }
  const float* data() const { return data_.data(); }
  float* data() { return data_.data(); }
  LogOdds get(Cell c) const;
  Cell world_to_cell(double x, double y) const;
  /// Dense copy of any rectangle (cells outside the stored area read as unknown).
  Patch patch(Cell origin, CellIndex width, CellIndex height) const;
  std::size_t memory_bytes() const {
    return sizeof(*this) + data_.capacity() * (sizeof(float) + sizeof(std::uint32_t));
  }

 private:
  double cell_;
  SensorModel model_;
  int growth_;
  Cell origin_{0, 0};
  CellIndex width_ = 0, height_ = 0;
  std::vector<float> data_;
  std::vector<std::uint32_t> stamp_;
  std::uint32_t scan_id_ = 0;
  BeamDirections dirs_;
  std::vector<double> cx_, cy_;
};

}  // namespace hybridmap
