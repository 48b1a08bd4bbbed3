#include "hybridmap/LaserSimulator.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "hybridmap/RayWalker.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

constexpr double kTwoPi = 6.28318530717958647692;

// Pixel coordinates of a ray: pixel (i, j) is the unit square [i, i+1) x [j, j+1). The map from
// world to pixel coordinates is affine, so the fraction t of the segment at which the ray enters a
// pixel is the same in both frames: the metric range is t * max_range even with anisotropic pixels.
struct PixelRay {
  double u0, v0, u1, v1;
};

PixelRay to_pixels(const WorldRaster& world, double x, double y, double angle, double max_range) {
  return {(x - world.origin_x()) / world.res_x(), (y - world.origin_y()) / world.res_y(),
          (x + max_range * std::cos(angle) - world.origin_x()) / world.res_x(),
          (y + max_range * std::sin(angle) - world.origin_y()) / world.res_y()};
}

double range_of(double t_hit, double max_range) {
  // No hit, or a hit only at the very end of the segment: nothing before the cap ("no return").
  return (t_hit < 0.0 || t_hit >= 1.0) ? max_range : t_hit * max_range;
}

// Reference traversal: every pixel along the ray.
double trace_pixels(const WorldRaster& world, double x, double y, double angle, double max_range) {
  const PixelRay r = to_pixels(world, x, y, angle, max_range);
  const std::int64_t w = world.width();
  const std::int64_t h = world.height();
  const std::uint8_t* occ = world.occupancy().data();
  double t_hit = -1.0;
  walk_ray(r.u0, r.v0, r.u1, r.v1, [&](std::int64_t ix, std::int64_t iy, double t_enter) {
    if (ix < 0 || iy < 0 || ix >= w || iy >= h || occ[iy * w + ix] != 0) {
      t_hit = t_enter;
      return false;
    }
    return true;
  });
  return range_of(t_hit, max_range);
}

// Two-level traversal (same result): walk_ray over blocks of kBlockSide^2 pixels, skipping blocks
// that are entirely free, and walk_ray over the pixels of the other blocks from where the ray
// enters them. Blocks beyond the raster are solid, and their boundary is the raster's edge.
double trace_blocks(const WorldRaster& world, double x, double y, double angle, double max_range) {
  const PixelRay r = to_pixels(world, x, y, angle, max_range);
  constexpr std::int64_t B = WorldRaster::kBlockSide;
  constexpr double inv_b = 1.0 / static_cast<double>(B);
  const std::int64_t w = world.width();
  const std::int64_t h = world.height();
  const std::int64_t bw = world.blocks().cols();
  const std::int64_t bh = world.blocks().rows();
  const std::uint8_t* occ = world.occupancy().data();
  const std::uint8_t* blocks = world.blocks().data();
  const double du = r.u1 - r.u0;
  const double dv = r.v1 - r.v0;
  double t_hit = -1.0;
  walk_ray(r.u0 * inv_b, r.v0 * inv_b, r.u1 * inv_b, r.v1 * inv_b, [&](std::int64_t bx, std::int64_t by, double tb) {
    if (bx < 0 || by < 0 || bx >= bw || by >= bh) {
      t_hit = tb;  // a block wholly outside: the ray meets the solid border on entering it
      return false;
    }
    if (blocks[by * bw + bx] == 0) return true;
    const std::int64_t px_lo = bx * B, py_lo = by * B;
    const double us = r.u0 + tb * du;
    const double vs = r.v0 + tb * dv;
    const double span = 1.0 - tb;
    bool entered = false;
    bool hit = false;
    walk_ray(us, vs, r.u1, r.v1, [&](std::int64_t ix, std::int64_t iy, double tl) {
      if (ix < px_lo || iy < py_lo || ix >= px_lo + B || iy >= py_lo + B) {
        // Outside the block: either the entry point rounded onto the neighbouring pixel (skip it),
        // or the ray has left the block without a hit.
        return !entered && tl == 0.0;
      }
      entered = true;
      if (ix >= w || iy >= h || occ[iy * w + ix] != 0) {
        t_hit = tb + tl * span;
        hit = true;
        return false;
      }
      return true;
    });
    return !hit;
  });
  return range_of(t_hit, max_range);
}

void check_ray(double x, double y, double angle, double max_range) {
  if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(angle))) {
    throw InvalidArgument("ray (x = " + format_value(x) + ", y = " + format_value(y) +
                          ", angle = " + format_value(angle) + ") is invalid; accepted: finite values");
  }
  if (!(std::isfinite(max_range) && max_range > 0.0)) {
    throw InvalidArgument("max_range = " + format_value(max_range) + " is invalid; accepted: a finite number > 0");
  }
}

}  // namespace

LaserSimulator::LaserSimulator(const LaserParams& params) : params_(params), rng_(params.seed) {
  if (params.n_beams < 2) {
    throw InvalidArgument("n_beams = " + std::to_string(params.n_beams) + " is invalid; accepted: an integer >= 2");
  }
  if (!(std::isfinite(params.fov) && params.fov > 0.0 && params.fov <= kTwoPi + 1e-12)) {
    throw InvalidArgument("fov = " + format_value(params.fov) + " is invalid; accepted: radians in (0, 2*pi]");
  }
  if (!(std::isfinite(params.max_range) && params.max_range > 0.0)) {
    throw InvalidArgument("max_range = " + format_value(params.max_range) +
                          " is invalid; accepted: a finite number > 0");
  }
  if (!(std::isfinite(params.noise_sigma) && params.noise_sigma >= 0.0)) {
    throw InvalidArgument("noise_sigma = " + format_value(params.noise_sigma) +
                          " is invalid; accepted: a finite number >= 0 (0 = no noise)");
  }
  if (!(params.dropout >= 0.0 && params.dropout <= 1.0)) {
    throw InvalidArgument("dropout = " + format_value(params.dropout) +
                          " is invalid; accepted: a probability in [0, 1]");
  }
  angles_.resize(static_cast<std::size_t>(params.n_beams));
  const double step = params.fov / static_cast<double>(params.n_beams - 1);
  for (int i = 0; i < params.n_beams; ++i) angles_[static_cast<std::size_t>(i)] = -0.5 * params.fov + i * step;
}

void LaserSimulator::reseed(std::uint64_t seed) {
  params_.seed = seed;
  rng_.seed(seed);
}

double LaserSimulator::cast(const WorldRaster& world, double x, double y, double angle, double max_range) {
  check_ray(x, y, angle, max_range);
  return trace_blocks(world, x, y, angle, max_range);
}

double LaserSimulator::cast_pixelwise(const WorldRaster& world, double x, double y, double angle, double max_range) {
  check_ray(x, y, angle, max_range);
  return trace_pixels(world, x, y, angle, max_range);
}

void LaserSimulator::scan_into(const WorldRaster& world, const Pose2D& pose, double* out) {
  if (!(std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta))) {
    throw InvalidArgument("sensor pose (" + format_value(pose.x) + ", " + format_value(pose.y) + ", " +
                          format_value(pose.theta) + ") is invalid; accepted: finite x, y, theta");
  }
  const double R = params_.max_range;
  const double below_cap = std::nextafter(R, 0.0);
  std::normal_distribution<double> noise(0.0, params_.noise_sigma > 0.0 ? params_.noise_sigma : 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (std::size_t i = 0; i < angles_.size(); ++i) {
    double r = trace_blocks(world, pose.x, pose.y, pose.theta + angles_[i], R);
    const bool hit = r < R;
    if (params_.dropout > 0.0 && uniform(rng_) < params_.dropout) {
      out[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (hit && params_.noise_sigma > 0.0) {
      r += noise(rng_);
      r = r < 0.0 ? 0.0 : (r > below_cap ? below_cap : r);
    }
    out[i] = r;
  }
}

std::vector<double> LaserSimulator::scan(const WorldRaster& world, const Pose2D& pose) {
  std::vector<double> out(angles_.size());
  scan_into(world, pose, out.data());
  return out;
}

}  // namespace hybridmap
