/// @file ScanIntegration.hpp
/// @brief Validation of a laser scan and the per-scan cell update shared by the window and the
///        dense baseline: one update per cell per scan, an endpoint hit wins over a pass-through,
///        beams at max range mark free space only.
#pragma once

#include <cstddef>
#include <vector>

#include "hybridmap/types.hpp"

namespace hybridmap {

/// What to do with a beam whose range is NaN, infinite, zero or negative.
enum class InvalidBeams : std::uint8_t {
  Reject = 0,  ///< throw InvalidArgument naming the beam and its value
  Drop = 1,    ///< skip the beam (a dropped reading of a real sensor)
};

/// One laser scan in the sensor frame: beam i has range ranges[i] at angle angles[i] relative to
/// the sensor heading. A range >= max_range means "no return".
struct ScanView {
  const double* ranges = nullptr;
  const double* angles = nullptr;
  std::size_t size = 0;
  double max_range = 4.0;
};

/// Checks the pose, the max range and every beam.
/// @return the number of usable beams.
/// @throws InvalidArgument naming the bad value (a beam by index) and what is accepted.
std::size_t validate_scan(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy);

/// Largest |coordinate| / cell_size (in cells) a sensor pose plus its max range may reach: every
/// touched cell index and grid key then fits the integer types of the core (GridKey is int32).
inline constexpr double kMaxCellCoordinate = 1073741824.0;  // 2^30 cells (75,000 km at 7 cm)

/// Checks that the scan stays inside the representable lattice of cells of size cell_size:
/// (|x| + max_range) / cell_size and (|y| + max_range) / cell_size <= kMaxCellCoordinate.
/// Call after validate_scan (pose and max_range finite).
/// @throws InvalidArgument naming the pose or the max range and the accepted extent.
void validate_extent(const Pose2D& sensor, double max_range, double cell_size);

/// Unit direction vectors of a scan's beam angles, recomputed only when the angles change
/// (a laser's angles are fixed, so the trigonometry is paid once, not per scan).
class BeamDirections {
 public:
  /// Directions of beams at sensor heading theta: (cos(theta + a_i), sin(theta + a_i)).
  void compute(const ScanView& scan, double theta, std::vector<double>& cx, std::vector<double>& cy);

 private:
  std::vector<double> angles_, cos_, sin_;
};

/// True when a beam's range is usable (finite and > 0).
inline bool beam_valid(double r) { return r > 0.0 && r < 1e300 && r == r; }

}  // namespace hybridmap
