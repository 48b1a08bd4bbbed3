/// @file Window.hpp
/// @brief The robot-centred window of the paper (§II-B): each scan is integrated into it with
///        one Bayesian (log-odds) update per cell, then added onto the super grid at its offset.
#pragma once

#include <vector>

#include "hybridmap/ScanIntegration.hpp"
#include "hybridmap/SensorModel.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

class Window {
 public:
  /// @param[in] side odd number of cells per side, >= min_side(max_range, cell_size) of the scans
  /// @throws InvalidArgument for an even side, side < 3, or a bad cell size.
  Window(int side, double cell_size, SensorModel model = SensorModel());

  /// Smallest odd side that holds every beam of a sensor at the centre: 2 * ceil(range / cell) + 3
  /// (2 * ceil(range / cell) + 1 cells, plus one cell on each side for the rounding of the end points).
  static int min_side(double max_range, double cell_size);

  /// Integrates one scan into the (cleared) window, centred on the sensor's cell. Beams are
  /// traced with the 8-connected walk_line (one cell per major-axis step).
  /// Each cell gets at most one update: the hit log-odds if any beam ends in it, else the miss
  /// log-odds if any beam passes through it. Beams with range >= max_range mark free space
  /// only, up to max_range.
  /// @return the number of beams used.
  /// @throws InvalidArgument for a bad pose or beam (policy Reject) or a range the window can't hold.
  std::size_t integrate(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy = InvalidBeams::Reject);

  /// Adds the last scan's updates onto the super grid, block by block, with clamping.
  void transfer(SuperGrid& map) const;

  int side() const { return side_; }
  double cell_size() const { return cell_; }
  /// Global cell of window cell (0, 0).
  Cell origin() const { return origin_; }
  /// The last scan's marks (side x side, row-major, rows = y): bit 0 passed through, bit 1 hit
  /// (0 untouched, 1 pass-through, 2 or 3 hit: a hit wins).
  const std::uint8_t* marks() const { return marks_.data(); }
  /// Log-odds update of a mark: {0, miss, hit, hit}.
  const float* mark_updates() const { return lut_; }
  /// Inclusive window-cell bounds touched by the last scan (empty when x1 < x0).
  void touched(int& x0, int& y0, int& x1, int& y1) const {
    x0 = tx0_;
    y0 = ty0_;
    x1 = tx1_;
    y1 = ty1_;
  }

 private:
  int side_;
  double cell_;
  SensorModel model_;
  Cell origin_;
  std::vector<std::uint8_t> marks_;  // one byte per cell keeps the window in L1 cache
  float lut_[4];
  int tx0_ = 0, ty0_ = 0, tx1_ = -1, ty1_ = -1;
  BeamDirections dirs_;
  std::vector<double> cx_, cy_;
};

}  // namespace hybridmap
