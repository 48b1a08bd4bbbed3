/// @file WorldRaster.hpp
/// @brief The simulated world: a binary occupancy raster with a solid border, as Stage reads a
///        bitmap (dark pixels are obstacles; the bitmap is stretched to the world size, so the
///        pixels may be anisotropic).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <utility>

#include "hybridmap/types.hpp"

namespace hybridmap {

/// Immutable binary raster of W x H pixels: occupancy(py, px) != 0 means pixel (px, py) is occupied.
/// Row 0 is the bottom (lowest y), column 0 the left (lowest x). Pixel (px, py) covers the world
/// rectangle [x0 + px * res_x, x0 + (px + 1) * res_x) x [y0 + py * res_y, y0 + (py + 1) * res_y).
/// Everything outside the raster is occupied (a solid border around the world).
///
/// The raster is kept at its image's resolution, one byte a pixel for the occupancy and one for the
/// free run; nothing is upsampled. The metric clearance is a whole array of doubles only when asked
/// for (clearance()); the start, reachability and coverage queries stream it row by row instead.
/// Copies share the lazily computed clearance map (the raster never changes after construction).
class WorldRaster {
 public:
  /// @param[in] occupancy H x W array, row 0 = lowest y; nonzero = occupied (stored as 0/1).
  /// @param[in] res_x     pixel width in metres, finite and > 0
  /// @param[in] res_y     pixel height in metres, finite and > 0
  /// @param[in] x0        world x of the left edge of column 0, finite
  /// @param[in] y0        world y of the bottom edge of row 0, finite
  /// @throws InvalidArgument for an empty raster or a bad resolution/origin, naming the value.
  WorldRaster(const StateArray& occupancy, double res_x, double res_y, double x0 = 0.0, double y0 = 0.0);
  /// The same, taking the array over instead of copying it.
  WorldRaster(StateArray&& occupancy, double res_x, double res_y, double x0 = 0.0, double y0 = 0.0);

  std::int64_t width() const { return occ_.cols(); }   ///< pixels along x
  std::int64_t height() const { return occ_.rows(); }  ///< pixels along y
  double res_x() const { return res_x_; }              ///< pixel width, metres
  double res_y() const { return res_y_; }              ///< pixel height, metres
  double origin_x() const { return x0_; }              ///< world x of the raster's left edge
  double origin_y() const { return y0_; }              ///< world y of the raster's bottom edge
  double width_m() const { return static_cast<double>(width()) * res_x_; }
  double height_m() const { return static_cast<double>(height()) * res_y_; }
  /// The 0/1 occupancy array, row 0 = lowest y.
  const StateArray& occupancy() const { return occ_; }
  /// Number of occupied pixels inside the raster.
  std::int64_t occupied_count() const { return occupied_count_; }

  /// Largest value of free_run().
  static constexpr int kMaxFreeRun = 255;
  /// H x W array, in pixel units: from any point of pixel (px, py) (its boundary included), a
  /// straight segment of length free_run()(py, px) in any direction meets no occupied pixel and
  /// does not leave the raster. It is floor(D - sqrt(2)) clamped to [0, kMaxFreeRun], D being the
  /// distance between the pixel's centre and the nearest occupied (or outside) pixel centre, in
  /// pixel units. Rays cast through the world jump by it across free space.
  const StateArray& free_run() const { return free_run_; }

  /// True if pixel (px, py) is occupied or lies outside the raster.
  bool occupied(std::int64_t px, std::int64_t py) const {
    if (px < 0 || py < 0 || px >= width() || py >= height()) return true;
    return occ_(py, px) != 0;
  }
  /// True if the world point (x, y) lies in an occupied pixel or outside the raster (NaN: true).
  bool occupied_at(double x, double y) const;

  /// Pixel column containing world x (may be outside [0, W)).
  std::int64_t pixel_x(double x) const;
  /// Pixel row containing world y (may be outside [0, H)).
  std::int64_t pixel_y(double y) const;
  /// World x of the centre of column px.
  double center_x(std::int64_t px) const { return x0_ + (static_cast<double>(px) + 0.5) * res_x_; }
  /// World y of the centre of row py.
  double center_y(std::int64_t py) const { return y0_ + (static_cast<double>(py) + 0.5) * res_y_; }

  /// Euclidean distance in metres from every pixel centre to the centre of the nearest occupied
  /// pixel, the solid border counting as occupied (occupied pixels: 0). Computed on first use,
  /// then cached (8 bytes a pixel: the queries below do not need it). H x W, row 0 = lowest y.
  const DoubleArray& clearance() const;

  /// Hands the clearance to `emit` row by row (row 0 first), bit for bit as clearance(): from the
  /// cache when it exists, else streamed from the distance transform without caching.
  void for_each_clearance_row(const std::function<void(std::int64_t, const double*)>& emit) const;

  /// H x W mask, 1 where clearance() > radius: where a disc of that radius may put its centre.
  StateArray clear_of(double radius) const;

  /// The default start: the centre of the pixel of greatest clearance (first in row-major order on
  /// ties) within the largest region reachable_mask() gives for this radius (ties between regions:
  /// the one of greatest clearance, then the one whose best pixel comes first). When no pixel has
  /// clearance > radius, max_clearance_point(). A Stage bitmap often has free space outside the
  /// building too: the largest region is the environment.
  /// @throws InvalidArgument for a bad radius or a raster without a free pixel.
  std::pair<double, double> default_start(double radius) const;

  /// Exact footprint test: true iff no occupied pixel rectangle and no point outside the raster
  /// lies strictly inside the disc of radius r around (x, y) (touching is allowed).
  /// @param[in] r disc radius in metres, finite and >= 0
  /// @throws InvalidArgument for NaN centre or a bad radius.
  bool disc_free(double x, double y, double r) const;

  /// Pixels whose centre the centre of a disc of the given radius can reach from (x, y):
  /// an 8-connected flood fill over pixels whose clearance() exceeds the radius, seeded at the pixel
  /// containing (x, y) (or, if that pixel does not qualify, at its qualifying 8-neighbours).
  /// The explorer's cell convention (a map cell's clearance is measured between cell centres);
  /// the coverage denominator uses disc_reachable_mask().
  /// @return H x W mask, 1 = reachable; all zero if nothing qualifies near the start.
  /// @throws InvalidArgument if (x, y) is not finite or outside the raster, or radius < 0 / not finite.
  StateArray reachable_mask(double x, double y, double radius) const;

  /// H x W mask, 1 where a disc of that radius fits, by the exact footprint test the simulator's
  /// collisions use (disc_free), at one of the pixel's 3 x 3 samples (its centre and the points a
  /// third of a pixel from it along x, y or both): over the raster a lattice a third of a pixel
  /// apart, so a gap counts as passable when it is at least 2 r wide and the band of centres the
  /// disc fits in there meets the lattice (always from a sixth of a pixel of slack each side).
  /// clear_of(radius) measures the clearance between pixel centres instead, and so also passes
  /// gaps up to half a pixel diagonal narrower than the disc. The exact test runs only where the
  /// clearance leaves the answer open. Radius 0: the free pixels.
  /// @throws InvalidArgument for a bad radius.
  StateArray disc_fits(double radius) const;

  /// reachable_mask() over disc_fits(radius) instead of clear_of(radius): the pixels a disc of
  /// that radius can reach from (x, y) through gaps it truly fits through (8-connected, as
  /// reachable_mask()). A closed gap stays closed: every point of a gap narrower than 2 r lies
  /// nearer than r to a jamb, so no pixel across it counts. Between the samples of two
  /// neighbouring pixels the disc's path may pass up to (2 res)^2 / (8 r) nearer to a corner
  /// than at either end. The ground truth of coverage_reachable.
  /// @throws InvalidArgument as reachable_mask().
  StateArray disc_reachable_mask(double x, double y, double radius) const;

  /// Free pixels that the footprint of a disc robot starting at (x, y) can sweep: free pixels whose
  /// centre lies within radius + half a pixel diagonal of a centre in disc_reachable_mask(x, y, radius).
  /// This is the "reachable free space" that coverage is measured against: it includes the free
  /// band along walls that the disc centre itself cannot enter.
  /// @return H x W mask, 1 = reachable free pixel.
  /// @throws InvalidArgument as reachable_mask().
  StateArray reachable_free(double x, double y, double radius) const;

  /// World coordinates of the centre of the free pixel with the greatest clearance (the first such
  /// pixel in row-major order on ties): a safe default start.
  /// @return (x, y) in world metres.
  /// @throws InvalidArgument if the raster has no free pixel.
  std::pair<double, double> max_clearance_point() const;

 private:
  /// Validates a start's coordinates and a radius (InvalidArgument naming the value).
  void require_start(double x, double y, double radius) const;
  /// The 8-connected flood of `mask`'s 1s from the pixel holding (x, y) (or its qualifying
  /// neighbours): 1 = reached. @throws InvalidArgument for a start outside the raster.
  StateArray flood_from(StateArray mask, double x, double y) const;

  struct ClearanceCache {
    std::once_flag once;
    std::atomic<bool> ready{false};
    DoubleArray data;
  };
  StateArray occ_;
  double res_x_, res_y_, x0_, y0_;
  std::int64_t occupied_count_ = 0;
  StateArray free_run_;
  std::shared_ptr<ClearanceCache> clearance_;
};

}  // namespace hybridmap
