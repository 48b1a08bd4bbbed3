#include "hybridmap/Window.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "hybridmap/RayWalker.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

Window::Window(int side, double cell_size, SensorModel model) : side_(side), cell_(cell_size), model_(model) {
  if (side < 3 || side % 2 == 0 || side > kMaxGridCells) {
    throw InvalidArgument("window side = " + std::to_string(side) + " is invalid; accepted: an odd integer in [3, " +
                          std::to_string(kMaxGridCells) + "]");
  }
  if (!(std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream os;
    os << "cell_size = " << cell_size << " is invalid; accepted: a finite number of metres > 0";
    throw InvalidArgument(os.str());
  }
  marks_.assign(static_cast<std::size_t>(side) * side, 0);
  // Marks are bit sets: 1 = passed through, 2 = a beam ended here; a hit wins (3 -> hit).
  lut_[0] = 0.0f;
  lut_[1] = model_.miss();
  lut_[2] = model_.hit();
  lut_[3] = model_.hit();
}

int Window::min_side(double max_range, double cell_size) {
  if (!(std::isfinite(max_range) && max_range > 0.0 && std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream os;
    os << "max_range = " << max_range << ", cell_size = " << cell_size << " are invalid; accepted: finite values > 0";
    throw InvalidArgument(os.str());
  }
  // Bounded before the cast: a larger ratio would overflow int (and a window that big could not
  // be allocated anyway).
  constexpr double kMaxHalfSide = 1.0e8;
  const double half = std::ceil(max_range / cell_size);
  if (!(half <= kMaxHalfSide)) {
    std::ostringstream os;
    os << "max_range = " << max_range << " is " << half << " cells of " << cell_size
       << " m; accepted: max_range / cell_size <= " << kMaxHalfSide;
    throw InvalidArgument(os.str());
  }
  // One cell of margin on each side: an end point sx + len * c is rounded, and when
  // max_range / cell_size is (nearly) an integer it can land one cell beyond ceil(range / cell)
  // (e.g. a sensor a hair below a cell boundary and a beam of exactly max_range).
  return 2 * static_cast<int>(half) + 3;
}

std::size_t Window::integrate(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy) {
  validate_scan(sensor, scan, policy);
  validate_extent(sensor, scan.max_range, cell_);
  if (min_side(scan.max_range, cell_) > side_) {
    std::ostringstream os;
    os << "max_range = " << scan.max_range << " does not fit a window of " << side_ << " cells of " << cell_
       << " m; accepted: max_range <= " << (side_ / 2 - 1) * cell_ << " m";
    throw InvalidArgument(os.str());
  }
  // Clear only what the previous scan touched.
  if (tx1_ >= tx0_) {
    const std::size_t len = static_cast<std::size_t>(tx1_ - tx0_ + 1);
    for (int y = ty0_; y <= ty1_; ++y) std::memset(&marks_[static_cast<std::size_t>(y) * side_ + tx0_], 0, len);
  }
  const int half = side_ / 2;
  const double sx = sensor.x / cell_;
  const double sy = sensor.y / cell_;
  const CellIndex cx = floor_int(sx);
  const CellIndex cy = floor_int(sy);
  origin_ = Cell{cx - half, cy - half};
  // Rays are walked in global cell units so that the window and the dense baseline see the
  // very same floating-point end points (and so the very same cells).
  const CellIndex ox = origin_.x, oy = origin_.y;
  std::uint8_t* d = marks_.data();
  const int side = side_;
  int x0 = side, y0 = side, x1 = -1, y1 = -1;
  std::size_t used = 0;
  const double inv_cell = 1.0 / cell_;
  dirs_.compute(scan, sensor.theta, cx_, cy_);
  for (std::size_t i = 0; i < scan.size; ++i) {
    const double r = scan.ranges[i];
    if (!beam_valid(r)) continue;
    ++used;
    const bool is_hit = r < scan.max_range;
    const double len = (is_hit ? model_.hit_length(r, scan.max_range) : scan.max_range) * inv_cell;
    const double ex = sx + len * cx_[i];
    const double ey = sy + len * cy_[i];
    CellIndex lastx = 0, lasty = 0;
    walk_line(sx, sy, ex, ey, [&](std::int64_t gx, std::int64_t gy, double) {
      // In the window by construction: |end - sensor| <= max_range, rounded, and side >=
      // min_side(max_range) leaves a cell of margin for that rounding.
      const std::int64_t ix = gx - ox, iy = gy - oy;
      d[iy * side + ix] |= 1;
      lastx = ix;
      lasty = iy;
      return true;
    });
    if (is_hit) d[lasty * side + lastx] |= 2;
    // The cells between the end points may lie one cell beyond their box on the minor axis: the
    // walk's fixed-point coordinate rounds by 2^-32 of a cell, which crosses a cell boundary the
    // segment runs along (see walk_line). The box grows by that cell.
    const int ex0 = static_cast<int>(floor_int(std::min(sx, ex)) - ox) - 1;
    const int ex1 = static_cast<int>(floor_int(std::max(sx, ex)) - ox) + 1;
    const int ey0 = static_cast<int>(floor_int(std::min(sy, ey)) - oy) - 1;
    const int ey1 = static_cast<int>(floor_int(std::max(sy, ey)) - oy) + 1;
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
  map.add_marks(Cell{origin_.x + tx0_, origin_.y + ty0_}, marks_.data() + static_cast<std::size_t>(ty0_) * side_ + tx0_,
                tx1_ - tx0_ + 1, ty1_ - ty0_ + 1, side_, lut_);
}

}  // namespace hybridmap
