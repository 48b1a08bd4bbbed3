#include "hybridmap/Window.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "hybridmap/RayWalker.hpp"

namespace hybridmap {

Window::Window(int side, double cell_size, SensorModel model) : side_(side), cell_(cell_size), model_(model) {
  if (side < 3 || side % 2 == 0) {
    throw InvalidArgument("window side = " + std::to_string(side) + " is invalid; accepted: an odd integer >= 3");
  }
  if (!(std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream os;
    os << "cell_size = " << cell_size << " is invalid; accepted: a finite number of metres > 0";
    throw InvalidArgument(os.str());
  }
  data_.assign(static_cast<std::size_t>(side) * side, 0.0f);
}

int Window::min_side(double max_range, double cell_size) {
  if (!(std::isfinite(max_range) && max_range > 0.0 && std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream os;
    os << "max_range = " << max_range << ", cell_size = " << cell_size << " are invalid; accepted: finite values > 0";
    throw InvalidArgument(os.str());
  }
  return 2 * static_cast<int>(std::ceil(max_range / cell_size)) + 1;
}

std::size_t Window::integrate(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy) {
  validate_scan(sensor, scan, policy);
  if (min_side(scan.max_range, cell_) > side_) {
    std::ostringstream os;
    os << "max_range = " << scan.max_range << " does not fit a window of " << side_ << " cells of " << cell_
       << " m; accepted: max_range <= " << (side_ / 2) * cell_ << " m";
    throw InvalidArgument(os.str());
  }
  // Clear only what the previous scan touched.
  if (tx1_ >= tx0_) {
    const std::size_t len = static_cast<std::size_t>(tx1_ - tx0_ + 1);
    for (int y = ty0_; y <= ty1_; ++y) std::memset(&data_[static_cast<std::size_t>(y) * side_ + tx0_], 0, len * sizeof(float));
  }
  const int half = side_ / 2;
  const double sx = sensor.x / cell_;
  const double sy = sensor.y / cell_;
  const CellIndex cx = static_cast<CellIndex>(std::floor(sx));
  const CellIndex cy = static_cast<CellIndex>(std::floor(sy));
  origin_ = Cell{cx - half, cy - half};
  // Rays are walked in global cell units so that the window and the dense baseline see the
  // very same floating-point end points (and so the very same cells).
  const CellIndex ox = origin_.x, oy = origin_.y;
  const float hit = model_.hit();
  const float miss = model_.miss();
  float* d = data_.data();
  const int side = side_;
  int x0 = side, y0 = side, x1 = -1, y1 = -1;
  std::size_t used = 0;
  const double inv_cell = 1.0 / cell_;
  for (std::size_t i = 0; i < scan.size; ++i) {
    const double r = scan.ranges[i];
    if (!beam_valid(r)) continue;
    ++used;
    const bool is_hit = r < scan.max_range;
    const double len = (is_hit ? r : scan.max_range) * inv_cell;
    const double a = sensor.theta + scan.angles[i];
    const double ex = sx + len * std::cos(a);
    const double ey = sy + len * std::sin(a);
    CellIndex lastx = 0, lasty = 0;
    walk_ray(sx, sy, ex, ey, [&](std::int64_t gx, std::int64_t gy, double) {
      const std::int64_t ix = gx - ox, iy = gy - oy;
      if (ix < 0 || iy < 0 || ix >= side || iy >= side) return false;
      float& c = d[iy * side + ix];
      if (c == 0.0f) c = miss;
      lastx = ix;
      lasty = iy;
      return true;
    });
    if (is_hit) d[lasty * side + lastx] = hit;
    const int ex0 = static_cast<int>(static_cast<CellIndex>(std::floor(std::min(sx, ex))) - ox);
    const int ex1 = static_cast<int>(static_cast<CellIndex>(std::floor(std::max(sx, ex))) - ox);
    const int ey0 = static_cast<int>(static_cast<CellIndex>(std::floor(std::min(sy, ey))) - oy);
    const int ey1 = static_cast<int>(static_cast<CellIndex>(std::floor(std::max(sy, ey))) - oy);
    x0 = std::min(x0, ex0);
    x1 = std::max(x1, ex1);
    y0 = std::min(y0, ey0);
    y1 = std::max(y1, ey1);
  }
  tx0_ = std::max(0, x0);
  ty0_ = std::max(0, y0);
  tx1_ = std::min(side - 1, x1);
  ty1_ = std::min(side - 1, y1);
  return used;
}

void Window::transfer(SuperGrid& map) const {
  if (tx1_ < tx0_ || ty1_ < ty0_) return;
  if (map.cell_size() != cell_) {
    std::ostringstream os;
    os << "super grid cell_size = " << map.cell_size() << " differs from the window's " << cell_
       << "; accepted: the same cell size";
    throw InvalidArgument(os.str());
  }
  map.add_block(Cell{origin_.x + tx0_, origin_.y + ty0_}, data_.data() + static_cast<std::size_t>(ty0_) * side_ + tx0_,
                tx1_ - tx0_ + 1, ty1_ - ty0_ + 1, side_);
}

}  // namespace hybridmap
