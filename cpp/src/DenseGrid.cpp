#include "hybridmap/DenseGrid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "hybridmap/RayWalker.hpp"

namespace hybridmap {

DenseGrid::DenseGrid(double cell_size, SensorModel model, int growth_cells)
    : cell_(cell_size), model_(model), growth_(growth_cells) {
  if (!(std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream os;
    os << "cell_size = " << cell_size << " is invalid; accepted: a finite number of metres > 0";
    throw InvalidArgument(os.str());
  }
  if (growth_cells < 0) {
    throw InvalidArgument("growth_cells = " + std::to_string(growth_cells) + " is invalid; accepted: an integer >= 0");
  }
}

Cell DenseGrid::world_to_cell(double x, double y) const {
  return Cell{static_cast<CellIndex>(std::floor(x / cell_)), static_cast<CellIndex>(std::floor(y / cell_))};
}

LogOdds DenseGrid::get(Cell c) const {
  const CellIndex x = c.x - origin_.x, y = c.y - origin_.y;
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return 0.0f;
  return data_[static_cast<std::size_t>(y * width_ + x)];
}

void DenseGrid::ensure(Cell lo, Cell hi) {
  if (width_ > 0 && lo.x >= origin_.x && lo.y >= origin_.y && hi.x < origin_.x + width_ && hi.y < origin_.y + height_) {
    return;
  }
  Cell nlo = lo, nhi = hi;
  if (width_ > 0) {
    nlo = Cell{std::min(lo.x, origin_.x), std::min(lo.y, origin_.y)};
    nhi = Cell{std::max(hi.x, origin_.x + width_ - 1), std::max(hi.y, origin_.y + height_ - 1)};
  }
  // Grow by a margin on the sides that needed it, so a moving robot reallocates rarely.
  if (width_ == 0 || lo.x < origin_.x) nlo.x -= growth_;
  if (width_ == 0 || lo.y < origin_.y) nlo.y -= growth_;
  if (width_ == 0 || hi.x >= origin_.x + width_) nhi.x += growth_;
  if (width_ == 0 || hi.y >= origin_.y + height_) nhi.y += growth_;
  const CellIndex nw = nhi.x - nlo.x + 1, nh = nhi.y - nlo.y + 1;
  std::vector<float> nd(static_cast<std::size_t>(nw * nh), 0.0f);
  std::vector<std::uint32_t> ns(static_cast<std::size_t>(nw * nh), 0u);
  for (CellIndex y = 0; y < height_; ++y) {
    const std::size_t src = static_cast<std::size_t>(y * width_);
    const std::size_t dst = static_cast<std::size_t>((y + origin_.y - nlo.y) * nw + (origin_.x - nlo.x));
    std::memcpy(&nd[dst], &data_[src], sizeof(float) * static_cast<std::size_t>(width_));
    std::memcpy(&ns[dst], &stamp_[src], sizeof(std::uint32_t) * static_cast<std::size_t>(width_));
  }
  data_.swap(nd);
  stamp_.swap(ns);
  origin_ = nlo;
  width_ = nw;
  height_ = nh;
}

std::size_t DenseGrid::integrate(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy) {
  validate_scan(sensor, scan, policy);
  validate_extent(sensor, scan.max_range, cell_);
  const double sx = sensor.x / cell_, sy = sensor.y / cell_;
  const CellIndex reach = static_cast<CellIndex>(std::ceil(scan.max_range / cell_)) + 1;
  const CellIndex cx = static_cast<CellIndex>(std::floor(sx)), cy = static_cast<CellIndex>(std::floor(sy));
  ensure(Cell{cx - reach, cy - reach}, Cell{cx + reach, cy + reach});
  if (++scan_id_ == 0) {  // wrapped: stamps from 2^32 scans ago must not alias
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    scan_id_ = 1;
  }
  const std::uint32_t id = scan_id_;
  const CellIndex ox = origin_.x, oy = origin_.y;
  const double inv_cell = 1.0 / cell_;
  const float hit = model_.hit(), miss = model_.miss();
  const float lo = model_.clamp_min(), hi = model_.clamp_max();
  float* d = data_.data();
  std::uint32_t* st = stamp_.data();
  const CellIndex w = width_;
  auto apply = [&](std::size_t k, float u) {
    const float v = d[k] + u;
    d[k] = v < lo ? lo : (v > hi ? hi : v);
  };
  dirs_.compute(scan, sensor.theta, cx_, cy_);
  // Pass 1: endpoint hits (a hit wins over any pass-through of the same scan).
  std::size_t used = 0;
  for (std::size_t i = 0; i < scan.size; ++i) {
    const double r = scan.ranges[i];
    if (!beam_valid(r)) continue;
    ++used;
    if (r >= scan.max_range) continue;
    const double len = model_.hit_length(r, scan.max_range) * inv_cell;
    const CellIndex ex = static_cast<CellIndex>(std::floor(sx + len * cx_[i])) - ox;
    const CellIndex ey = static_cast<CellIndex>(std::floor(sy + len * cy_[i])) - oy;
    const std::size_t k = static_cast<std::size_t>(ey * w + ex);
    if (st[k] != id) {
      st[k] = id;
      apply(k, hit);
    }
  }
  // Pass 2: pass-throughs, each cell once.
  for (std::size_t i = 0; i < scan.size; ++i) {
    const double r = scan.ranges[i];
    if (!beam_valid(r)) continue;
    const bool is_hit = r < scan.max_range;
    const double len = (is_hit ? model_.hit_length(r, scan.max_range) : scan.max_range) * inv_cell;
    walk_line(sx, sy, sx + len * cx_[i], sy + len * cy_[i], [&](std::int64_t gx, std::int64_t gy, double) {
      const std::size_t k = static_cast<std::size_t>((gy - oy) * w + (gx - ox));
      if (st[k] != id) {
        st[k] = id;
        apply(k, miss);
      }
      return true;
    });
  }
  return used;
}

Patch DenseGrid::patch(Cell o, CellIndex pw, CellIndex ph) const {
  if (pw < 0 || ph < 0) {
    throw InvalidArgument("patch size " + std::to_string(pw) + " x " + std::to_string(ph) +
                          " is invalid; accepted: non-negative width and height");
  }
  Patch p;
  p.origin = o;
  p.data = LogOddsArray::Zero(ph, pw);
  const CellIndex x0 = std::max(o.x, origin_.x), x1 = std::min(o.x + pw, origin_.x + width_);
  if (x1 <= x0) return p;
  for (CellIndex y = std::max(o.y, origin_.y); y < std::min(o.y + ph, origin_.y + height_); ++y) {
    std::memcpy(&p.data(y - o.y, x0 - o.x),
                &data_[static_cast<std::size_t>((y - origin_.y) * width_ + (x0 - origin_.x))],
                sizeof(float) * static_cast<std::size_t>(x1 - x0));
  }
  return p;
}

}  // namespace hybridmap
