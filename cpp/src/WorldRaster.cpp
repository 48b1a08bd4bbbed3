#include "hybridmap/WorldRaster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "hybridmap/DistanceTransform.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

// Floor to a pixel index, saturating far outside so that huge coordinates stay representable.
std::int64_t floor_index(double u) {
  constexpr double lim = 4.0e18;
  if (!(u > -lim)) return std::numeric_limits<std::int64_t>::min() / 2;
  if (!(u < lim)) return std::numeric_limits<std::int64_t>::max() / 2;
  return static_cast<std::int64_t>(std::floor(u));
}

std::int64_t ceil_index(double u) {
  constexpr double lim = 4.0e18;
  if (!(u > -lim)) return std::numeric_limits<std::int64_t>::min() / 2;
  if (!(u < lim)) return std::numeric_limits<std::int64_t>::max() / 2;
  return static_cast<std::int64_t>(std::ceil(u));
}

}  // namespace

WorldRaster::WorldRaster(const StateArray& occupancy, double res_x, double res_y, double x0, double y0)
    : res_x_(res_x), res_y_(res_y), x0_(x0), y0_(y0), clearance_(std::make_shared<ClearanceCache>()) {
  if (occupancy.rows() == 0 || occupancy.cols() == 0) {
    throw InvalidArgument("occupancy of shape (" + std::to_string(occupancy.rows()) + ", " +
                          std::to_string(occupancy.cols()) +
                          ") is invalid; accepted: a raster with at least 1 row and 1 column");
  }
  require_positive("res_x", res_x);
  require_positive("res_y", res_y);
  require_finite("x0", x0);
  require_finite("y0", y0);
  occ_ = (occupancy != 0).cast<std::uint8_t>();
  occupied_count_ = static_cast<std::int64_t>(occ_.cast<std::int64_t>().sum());
  // A point p of a pixel lies within sqrt(2)/2 of its centre c, and an occupied pixel square q
  // within sqrt(2)/2 of its own centre: |p - q| >= D - sqrt(2) for the centre distance D. The
  // margin below keeps the run strictly shorter than that bound whatever the rounding.
  const DoubleArray d = distance_transform(occ_, 1.0, 1.0, true);
  free_run_.resize(height(), width());
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    const double run = std::floor(d.data()[i] - 1.41421356237309504880 - 1e-6);
    free_run_.data()[i] = static_cast<std::uint8_t>(run <= 0.0 ? 0.0 : std::min(run, double{kMaxFreeRun}));
  }
}

std::int64_t WorldRaster::pixel_x(double x) const { return floor_index((x - x0_) / res_x_); }
std::int64_t WorldRaster::pixel_y(double y) const { return floor_index((y - y0_) / res_y_); }

bool WorldRaster::occupied_at(double x, double y) const {
  if (!(std::isfinite(x) && std::isfinite(y))) return true;
  return occupied(pixel_x(x), pixel_y(y));
}

const DoubleArray& WorldRaster::clearance() const {
  ClearanceCache& cache = *clearance_;
  std::call_once(cache.once, [this, &cache] { cache.data = distance_transform(occ_, res_x_, res_y_, true); });
  return cache.data;
}

bool WorldRaster::disc_free(double x, double y, double r) const {
  if (!(std::isfinite(x) && std::isfinite(y))) {
    throw InvalidArgument("disc centre (" + format_value(x) + ", " + format_value(y) +
                          ") is invalid; accepted: finite coordinates");
  }
  if (!(std::isfinite(r) && r >= 0.0)) {
    throw InvalidArgument("radius = " + format_value(r) + " is invalid; accepted: a finite number >= 0");
  }
  if (r == 0.0) return true;  // an empty open disc meets nothing
  // Pixel rows whose band [y0 + py*res_y, y0 + (py+1)*res_y] comes strictly closer than r to y.
  const double v = (y - y0_) / res_y_;
  const double rv = r / res_y_;
  const std::int64_t py_lo = floor_index(v - rv);
  const std::int64_t py_hi = ceil_index(v + rv) - 1;
  if (py_lo < 0 || py_hi >= height()) return false;  // the disc reaches the solid border
  const double u = (x - x0_) / res_x_;
  for (std::int64_t py = py_lo; py <= py_hi; ++py) {
    const double band_lo = y0_ + static_cast<double>(py) * res_y_;
    const double band_hi = band_lo + res_y_;
    const double dy = y < band_lo ? band_lo - y : (y > band_hi ? y - band_hi : 0.0);
    if (dy >= r) continue;
    // Within this band the disc spans |x' - x| < hw.
    const double hw = std::sqrt(r * r - dy * dy) / res_x_;
    const std::int64_t px_lo = floor_index(u - hw);
    const std::int64_t px_hi = ceil_index(u + hw) - 1;
    if (px_lo < 0 || px_hi >= width()) return false;
    const std::uint8_t* row = occ_.data() + py * width();
    for (std::int64_t px = px_lo; px <= px_hi; ++px) {
      if (row[px] != 0) return false;
    }
  }
  return true;
}

StateArray WorldRaster::reachable_mask(double x, double y, double radius) const {
  if (!(std::isfinite(x) && std::isfinite(y))) {
    throw InvalidArgument("start (" + format_value(x) + ", " + format_value(y) +
                          ") is invalid; accepted: finite coordinates");
  }
  if (!(std::isfinite(radius) && radius >= 0.0)) {
    throw InvalidArgument("radius = " + format_value(radius) + " is invalid; accepted: a finite number >= 0");
  }
  const std::int64_t sx = pixel_x(x);
  const std::int64_t sy = pixel_y(y);
  if (sx < 0 || sy < 0 || sx >= width() || sy >= height()) {
    throw InvalidArgument("start (" + format_value(x) + ", " + format_value(y) +
                          ") is invalid; accepted: a point inside the world [" + format_value(x0_) + ", " +
                          format_value(x0_ + width_m()) + "] x [" + format_value(y0_) + ", " +
                          format_value(y0_ + height_m()) + "]");
  }
  const DoubleArray& cl = clearance();
  const std::int64_t w = width();
  const std::int64_t h = height();
  StateArray mask = StateArray::Zero(h, w);
  std::vector<std::int64_t> stack;
  auto passable = [&](std::int64_t px, std::int64_t py) {
    return px >= 0 && py >= 0 && px < w && py < h && cl(py, px) > radius;
  };
  auto push = [&](std::int64_t px, std::int64_t py) {
    if (passable(px, py) && mask(py, px) == 0) {
      mask(py, px) = 1;
      stack.push_back(py * w + px);
    }
  };
  push(sx, sy);
  if (stack.empty()) {
    // The start pixel's centre is too close to an obstacle; the disc centre at (x, y) may still be
    // fine, so accept the qualifying neighbours as seeds.
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) push(sx + dx, sy + dy);
  }
  while (!stack.empty()) {
    const std::int64_t idx = stack.back();
    stack.pop_back();
    const std::int64_t px = idx % w;
    const std::int64_t py = idx / w;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx != 0 || dy != 0) push(px + dx, py + dy);
  }
  return mask;
}

StateArray WorldRaster::reachable_free(double x, double y, double radius) const {
  const StateArray centres = reachable_mask(x, y, radius);
  const DoubleArray d = distance_transform(centres, res_x_, res_y_, false);
  const double reach = radius + 0.5 * std::hypot(res_x_, res_y_);
  return ((d <= reach) && (occ_ == 0)).cast<std::uint8_t>();
}

std::pair<double, double> WorldRaster::max_clearance_point() const {
  if (occupied_count_ == width() * height()) {
    throw InvalidArgument("raster of " + std::to_string(width()) + " x " + std::to_string(height()) +
                          " pixels has no free pixel; accepted: a raster with at least one free pixel");
  }
  const DoubleArray& cl = clearance();
  std::int64_t best = -1;
  double best_val = -1.0;
  const double* data = cl.data();
  const std::int64_t n = width() * height();
  for (std::int64_t i = 0; i < n; ++i) {
    if (occ_.data()[i] == 0 && data[i] > best_val) {
      best_val = data[i];
      best = i;
    }
  }
  return {center_x(best % width()), center_y(best / width())};
}

}  // namespace hybridmap
