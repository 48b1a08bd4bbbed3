/// @file LaserSimulator.hpp
/// @brief A 2D laser range finder (default: SICK LMS200 as on the paper's Pioneer, 181 beams over
///        180 degrees, capped at 4 m) simulated on a WorldRaster by exact grid traversal.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "hybridmap/WorldRaster.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

/// Parameters of the simulated laser (DESIGN section 2).
struct LaserParams {
  int n_beams = 181;                    ///< number of beams, >= 2
  double fov = 3.14159265358979323846;  ///< field of view in radians, in (0, 2 pi]
  double max_range = 4.0;               ///< range cap in metres, finite and > 0
  double noise_sigma = 0.01;            ///< std. dev. of Gaussian range noise in metres, >= 0
  double dropout = 0.0;                 ///< probability that a beam returns NaN, in [0, 1]
  std::uint64_t seed = 0;               ///< seed of the noise generator
};

/// Simulates scans on a WorldRaster. Beam i points at heading - fov/2 + i * fov/(n_beams - 1).
///
/// Each beam is traced with walk_ray (Amanatides & Woo) in pixel coordinates to the first occupied
/// pixel (the solid border included); its range is the metric distance from the sensor to the point
/// where the beam enters that pixel. A beam that hits nothing within max_range returns exactly
/// max_range, which means "no return". Hits get seeded Gaussian noise and are clamped to
/// [0, max_range); a dropped beam (probability `dropout`) returns NaN.
class LaserSimulator {
 public:
  /// @throws InvalidArgument naming the first bad parameter.
  explicit LaserSimulator(const LaserParams& params = LaserParams());

  /// Simulates one whole scan from the sensor pose (world frame).
  /// @param[in] world the raster to sense
  /// @param[in] sensor_pose position and heading of the sensor; must be finite
  /// @return n_beams ranges in metres, in beam order.
  /// @throws InvalidArgument for a non-finite pose.
  std::vector<double> scan(const WorldRaster& world, const Pose2D& sensor_pose);

  /// As scan(), writing n_beams() ranges into `out` (no allocation).
  void scan_into(const WorldRaster& world, const Pose2D& sensor_pose, double* out);

  /// Exact noise-free range of one ray from (x, y) at world angle `angle`, capped at max_range
  /// (max_range exactly when nothing is hit before it). A start inside an occupied pixel or outside
  /// the raster gives 0.
  /// @throws InvalidArgument for non-finite inputs or max_range <= 0.
  /// The ray jumps across free space by the free run of the pixel it is in
  /// (WorldRaster::free_run()) and is walked with walk_ray pixel by pixel near obstacles: the same
  /// first occupied pixel and entry point as a pixel-by-pixel walk (to rounding), several times
  /// faster in open space.
  static double cast(const WorldRaster& world, double x, double y, double angle, double max_range);

  /// The same range by a plain pixel-by-pixel walk_ray (reference for tests and benchmarks).
  static double cast_pixelwise(const WorldRaster& world, double x, double y, double angle, double max_range);

  /// Beam angles relative to the heading, radians, ascending.
  const std::vector<double>& angles() const { return angles_; }
  const LaserParams& params() const { return params_; }
  int n_beams() const { return params_.n_beams; }
  double fov() const { return params_.fov; }
  double max_range() const { return params_.max_range; }
  double noise_sigma() const { return params_.noise_sigma; }
  double dropout() const { return params_.dropout; }
  std::uint64_t seed() const { return params_.seed; }

  /// Restarts the noise generator: equal seeds give equal noise sequences.
  void reseed(std::uint64_t seed);

 private:
  LaserParams params_;
  std::vector<double> angles_;
  std::vector<double> beam_cos_, beam_sin_;  // of angles_
  std::mt19937_64 rng_;
};

}  // namespace hybridmap
