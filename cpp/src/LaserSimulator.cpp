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

PixelRay to_pixels(const WorldRaster& world, double x, double y, double cos_a, double sin_a, double max_range) {
  return {(x - world.origin_x()) / world.res_x(), (y - world.origin_y()) / world.res_y(),
          (x + max_range * cos_a - world.origin_x()) / world.res_x(),
          (y + max_range * sin_a - world.origin_y()) / world.res_y()};
}

double range_of(double t_hit, double max_range) {
  // No hit, or a hit only at the very end of the segment: nothing before the cap ("no return").
  return (t_hit < 0.0 || t_hit >= 1.0) ? max_range : t_hit * max_range;
}

// Reference traversal: every pixel along the ray.
double trace_pixels(const WorldRaster& world, double x, double y, double cos_a, double sin_a, double max_range) {
  const PixelRay r = to_pixels(world, x, y, cos_a, sin_a, max_range);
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

// A run shorter than this is walked pixel by pixel; a walk hands back to jumping on entering a
// pixel with at least kResumeRun of free run (so every jump-walk round advances >= 1 pixel).
constexpr unsigned kMinRun = 2;
constexpr unsigned kResumeRun = 3;

// Fast traversal (the same first occupied pixel): jump along the ray by the free run of the pixel
// the ray is in (WorldRaster::free_run(): no occupied pixel within that distance), and walk_ray
// pixel by pixel where the run is short, i.e. next to obstacles and the border.
double trace_free_runs(const WorldRaster& world, double x, double y, double cos_a, double sin_a, double max_range) {
  const PixelRay r = to_pixels(world, x, y, cos_a, sin_a, max_range);
  const std::int64_t w = world.width();
  const std::int64_t h = world.height();
  const std::uint8_t* occ = world.occupancy().data();
  const std::uint8_t* run = world.free_run().data();
  const double du = r.u1 - r.u0;
  const double dv = r.v1 - r.v0;
  const double t_per_pixel = 1.0 / std::sqrt(du * du + dv * dv);  // finite: max_range > 0
  double t = 0.0;
  for (;;) {
    for (;;) {
      const double u = r.u0 + t * du;
      const double v = r.v0 + t * dv;
      if (!(u >= 0.0 && v >= 0.0)) break;            // outside (or NaN): the walk reports the border
      const auto ix = static_cast<std::int64_t>(u);  // floor, as u, v >= 0
      const auto iy = static_cast<std::int64_t>(v);
      if (ix >= w || iy >= h) break;
      const unsigned jump = run[iy * w + ix];
      if (jump < kMinRun) break;
      t += jump * t_per_pixel;
      if (t >= 1.0) return max_range;
    }
    const double span = 1.0 - t;
    double t_hit = -1.0;
    double t_resume = -1.0;
    unsigned jump = 0;
    bool first = true;
    walk_ray(r.u0 + t * du, r.v0 + t * dv, r.u1, r.v1, [&](std::int64_t ix, std::int64_t iy, double tl) {
      if (ix < 0 || iy < 0 || ix >= w || iy >= h || occ[iy * w + ix] != 0) {
        t_hit = t + tl * span;
        return false;
      }
      const unsigned j = run[iy * w + ix];
      if (!first && j >= kResumeRun) {
        // The entry point lies on this pixel's boundary, where its run still holds.
        t_resume = t + tl * span;
        jump = j;
        return false;
      }
      first = false;
      return true;
    });
    if (t_hit >= 0.0) return range_of(t_hit, max_range);
    if (t_resume < 0.0) return max_range;  // walked to the end of the segment
    t = t_resume + jump * t_per_pixel;
    if (t >= 1.0) return max_range;
  }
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
  // The first angle and the step are float32 values, as sensor_msgs/LaserScan keeps them, so a
  // reader of a recorded bag (angle_min + i * angle_increment) gets exactly these angles.
  const double first = static_cast<float>(-0.5 * params.fov);
  const double step = static_cast<float>(params.fov / static_cast<double>(params.n_beams - 1));
  for (int i = 0; i < params.n_beams; ++i) angles_[static_cast<std::size_t>(i)] = first + i * step;
  beam_cos_.resize(angles_.size());
  beam_sin_.resize(angles_.size());
  for (std::size_t i = 0; i < angles_.size(); ++i) {
    beam_cos_[i] = std::cos(angles_[i]);
    beam_sin_[i] = std::sin(angles_[i]);
  }
}

void LaserSimulator::reseed(std::uint64_t seed) {
  params_.seed = seed;
  rng_.seed(seed);
}

double LaserSimulator::cast(const WorldRaster& world, double x, double y, double angle, double max_range) {
  check_ray(x, y, angle, max_range);
  return trace_free_runs(world, x, y, std::cos(angle), std::sin(angle), max_range);
}

double LaserSimulator::cast_pixelwise(const WorldRaster& world, double x, double y, double angle, double max_range) {
  check_ray(x, y, angle, max_range);
  return trace_pixels(world, x, y, std::cos(angle), std::sin(angle), max_range);
}

namespace {

/// A hit's range as the float32 a LaserScan stores (so a recorded run maps identically),
/// kept below the cap so that it still reads as a hit.
double as_float32_below(double r, double cap) {
  float f = static_cast<float>(r);
  while (static_cast<double>(f) >= cap) f = std::nextafter(f, 0.0f);
  return static_cast<double>(f);
}

}  // namespace

void LaserSimulator::scan_into(const WorldRaster& world, const Pose2D& pose, double* out) {
  if (!(std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.theta))) {
    throw InvalidArgument("sensor pose (" + format_value(pose.x) + ", " + format_value(pose.y) + ", " +
                          format_value(pose.theta) + ") is invalid; accepted: finite x, y, theta");
  }
  const double R = params_.max_range;
  const double below_cap = std::nextafter(R, 0.0);
  std::normal_distribution<double> noise(0.0, params_.noise_sigma > 0.0 ? params_.noise_sigma : 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  // Beam directions: the fixed beam offsets rotated by the heading (one sin/cos per scan).
  const double ch = std::cos(pose.theta);
  const double sh = std::sin(pose.theta);
  for (std::size_t i = 0; i < angles_.size(); ++i) {
    const double c = ch * beam_cos_[i] - sh * beam_sin_[i];
    const double s = sh * beam_cos_[i] + ch * beam_sin_[i];
    double r = trace_free_runs(world, pose.x, pose.y, c, s, R);
    const bool hit = r < R;
    if (params_.dropout > 0.0 && uniform(rng_) < params_.dropout) {
      out[i] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    if (hit && params_.noise_sigma > 0.0) {
      r += noise(rng_);
      r = r < 0.0 ? 0.0 : (r > below_cap ? below_cap : r);
    }
    out[i] = hit ? as_float32_below(r, R) : R;
  }
}

std::vector<double> LaserSimulator::scan(const WorldRaster& world, const Pose2D& pose) {
  std::vector<double> out(angles_.size());
  scan_into(world, pose, out.data());
  return out;
}

}  // namespace hybridmap
