#include "hybridmap/WorldRaster.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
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

// Scanline flood fill, 8-connected: every pixel of value `from` joined to (sx, sy) through pixels of
// value `from` becomes `to` (from != to). The stack holds one seed per run of a neighbouring row,
// not one per pixel, so it stays small in open space. Returns the number of pixels changed.
std::int64_t flood(StateArray& marks, std::int64_t sx, std::int64_t sy, std::uint8_t from, std::uint8_t to) {
  const std::int64_t w = marks.cols();
  const std::int64_t h = marks.rows();
  std::uint8_t* m = marks.data();
  std::vector<std::pair<std::int64_t, std::int64_t>> stack{{sx, sy}};
  std::int64_t area = 0;
  while (!stack.empty()) {
    const auto [x, y] = stack.back();
    stack.pop_back();
    std::uint8_t* row = m + y * w;
    if (row[x] != from) continue;
    std::int64_t l = x;
    std::int64_t r = x;
    while (l > 0 && row[l - 1] == from) --l;
    while (r + 1 < w && row[r + 1] == from) ++r;
    std::fill(row + l, row + r + 1, to);
    area += r - l + 1;
    const std::int64_t a = std::max<std::int64_t>(l - 1, 0);
    const std::int64_t b = std::min<std::int64_t>(r + 1, w - 1);
    for (const std::int64_t ny : {y - 1, y + 1}) {
      if (ny < 0 || ny >= h) continue;
      const std::uint8_t* next = m + ny * w;
      for (std::int64_t i = a; i <= b; ++i) {
        if (next[i] != from) continue;
        stack.emplace_back(i, ny);
        while (i <= b && next[i] == from) ++i;
      }
    }
  }
  return area;
}

// Labels every 8-connected region of pixels marked 1 (marking it 2) and returns the first pixel,
// in row-major order, of each region of the largest area.
std::vector<std::int64_t> largest_regions(StateArray& marks) {
  const std::int64_t w = marks.cols();
  const std::int64_t n = marks.size();
  std::vector<std::pair<std::int64_t, std::int64_t>> regions;  // (first pixel, area)
  std::int64_t best_area = 0;
  for (std::int64_t i = 0; i < n; ++i) {
    if (marks.data()[i] != 1) continue;
    const std::int64_t area = flood(marks, i % w, i / w, 1, 2);
    regions.emplace_back(i, area);
    best_area = std::max(best_area, area);
  }
  std::vector<std::int64_t> largest;
  for (const auto& [first, area] : regions)
    if (area == best_area) largest.push_back(first);
  return largest;
}

void require_radius(double radius) {
  if (!(std::isfinite(radius) && radius >= 0.0)) {
    throw InvalidArgument("radius = " + format_value(radius) + " is invalid; accepted: a finite number >= 0");
  }
}

}  // namespace

WorldRaster::WorldRaster(const StateArray& occupancy, double res_x, double res_y, double x0, double y0)
    : WorldRaster(StateArray(occupancy), res_x, res_y, x0, y0) {}

WorldRaster::WorldRaster(StateArray&& occupancy, double res_x, double res_y, double x0, double y0)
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
  // Taken over and made 0/1 in place: a kilometre raster is not copied once more.
  occ_ = std::move(occupancy);
  std::int64_t count = 0;
  for (Eigen::Index i = 0; i < occ_.size(); ++i) {
    const std::uint8_t v = occ_.data()[i] != 0 ? 1 : 0;
    occ_.data()[i] = v;
    count += v;
  }
  occupied_count_ = count;
  // A point p of a pixel lies within sqrt(2)/2 of its centre c, and an occupied pixel square q
  // within sqrt(2)/2 of its own centre: |p - q| >= D - sqrt(2) for the centre distance D. The
  // margin below keeps the run strictly shorter than that bound whatever the rounding.
  free_run_.resize(height(), width());
  const std::int64_t w = width();
  distance_transform_rows(occ_, 1.0, 1.0, true, [this, w](Eigen::Index r, const double* d) {
    std::uint8_t* out = free_run_.data() + r * w;
    for (std::int64_t c = 0; c < w; ++c) {
      const double run = std::floor(d[c] - 1.41421356237309504880 - 1e-6);
      out[c] = static_cast<std::uint8_t>(run <= 0.0 ? 0.0 : std::min(run, double{kMaxFreeRun}));
    }
  });
}

std::int64_t WorldRaster::pixel_x(double x) const { return floor_index((x - x0_) / res_x_); }
std::int64_t WorldRaster::pixel_y(double y) const { return floor_index((y - y0_) / res_y_); }

bool WorldRaster::occupied_at(double x, double y) const {
  if (!(std::isfinite(x) && std::isfinite(y))) return true;
  return occupied(pixel_x(x), pixel_y(y));
}

const DoubleArray& WorldRaster::clearance() const {
  ClearanceCache& cache = *clearance_;
  std::call_once(cache.once, [this, &cache] {
    cache.data = distance_transform(occ_, res_x_, res_y_, true);
    cache.ready.store(true, std::memory_order_release);
  });
  return cache.data;
}

void WorldRaster::for_each_clearance_row(const std::function<void(std::int64_t, const double*)>& emit) const {
  if (clearance_->ready.load(std::memory_order_acquire)) {
    const DoubleArray& cl = clearance_->data;
    for (std::int64_t r = 0; r < height(); ++r) emit(r, cl.data() + r * width());
    return;
  }
  distance_transform_rows(occ_, res_x_, res_y_, true, [&emit](Eigen::Index r, const double* row) { emit(r, row); });
}

StateArray WorldRaster::clear_of(double radius) const {
  require_radius(radius);
  StateArray mask(height(), width());
  const std::int64_t w = width();
  for_each_clearance_row([&mask, w, radius](std::int64_t r, const double* row) {
    std::uint8_t* out = mask.data() + r * w;
    for (std::int64_t c = 0; c < w; ++c) out[c] = row[c] > radius ? 1 : 0;
  });
  return mask;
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

StateArray WorldRaster::disc_fits(double radius) const {
  require_radius(radius);
  if (radius == 0.0) return clear_of(0.0);  // an empty disc fits wherever the pixel is free
  // A pixel counts if the disc fits (disc_free) at one of its 3 x 3 samples, at offsets of
  // -1/3, 0, +1/3 of a pixel: over the raster a lattice a third of a pixel apart. The nearest
  // occupied rectangle lies strictly nearer than the nearest occupied pixel centre (clearance())
  // and at most half a pixel diagonal nearer, and a sample is at most a third of one from the
  // centre: only the pixels between those bounds need the exact test.
  const double third = std::hypot(res_x_, res_y_) / 3.0;
  const double sure = radius + 0.5 * std::hypot(res_x_, res_y_);
  const double none = radius - third;
  const double ox[3] = {0.0, -res_x_ / 3.0, res_x_ / 3.0};
  const double oy[3] = {0.0, -res_y_ / 3.0, res_y_ / 3.0};
  StateArray mask(height(), width());
  const std::int64_t w = width();
  for_each_clearance_row([&](std::int64_t r, const double* row) {
    std::uint8_t* out = mask.data() + r * w;
    const double cy = center_y(r);
    for (std::int64_t c = 0; c < w; ++c) {
      const double v = row[c];
      if (v >= sure) {
        out[c] = 1;
        continue;
      }
      out[c] = 0;
      if (v <= none) continue;
      const double cx = center_x(c);
      for (int k = 0; k < 9 && out[c] == 0; ++k) {
        if (disc_free(cx + ox[k % 3], cy + oy[k / 3], radius)) out[c] = 1;
      }
    }
  });
  return mask;
}

StateArray WorldRaster::flood_from(StateArray mask, double x, double y) const {
  const std::int64_t sx = pixel_x(x);
  const std::int64_t sy = pixel_y(y);
  if (sx < 0 || sy < 0 || sx >= width() || sy >= height()) {
    throw InvalidArgument("start (" + format_value(x) + ", " + format_value(y) +
                          ") is invalid; accepted: a point inside the world [" + format_value(x0_) + ", " +
                          format_value(x0_ + width_m()) + "] x [" + format_value(y0_) + ", " +
                          format_value(y0_ + height_m()) + "]");
  }
  // 1 = a centre may stand here; the flood marks the reachable ones 2.
  if (mask(sy, sx) == 1) {
    flood(mask, sx, sy, 1, 2);
  } else {
    // The start pixel's centre is too close to an obstacle; the disc centre at (x, y) may still be
    // fine, so accept the qualifying neighbours as seeds.
    for (std::int64_t dy = -1; dy <= 1; ++dy)
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        const std::int64_t px = sx + dx;
        const std::int64_t py = sy + dy;
        if (px >= 0 && py >= 0 && px < width() && py < height() && mask(py, px) == 1) flood(mask, px, py, 1, 2);
      }
  }
  for (Eigen::Index i = 0; i < mask.size(); ++i) mask.data()[i] = mask.data()[i] == 2 ? 1 : 0;
  return mask;
}

void WorldRaster::require_start(double x, double y, double radius) const {
  if (!(std::isfinite(x) && std::isfinite(y))) {
    throw InvalidArgument("start (" + format_value(x) + ", " + format_value(y) +
                          ") is invalid; accepted: finite coordinates");
  }
  require_radius(radius);
}

StateArray WorldRaster::reachable_mask(double x, double y, double radius) const {
  require_start(x, y, radius);
  return flood_from(clear_of(radius), x, y);
}

StateArray WorldRaster::disc_reachable_mask(double x, double y, double radius) const {
  require_start(x, y, radius);
  return flood_from(disc_fits(radius), x, y);
}

StateArray WorldRaster::reachable_free(double x, double y, double radius) const {
  StateArray centres = disc_reachable_mask(x, y, radius);
  const double reach = radius + 0.5 * std::hypot(res_x_, res_y_);
  const std::int64_t w = width();
  // The transform reads its input before it emits the first row, so the rows are written over
  // `centres`: no second whole-world mask.
  distance_transform_rows(centres, res_x_, res_y_, false, [&](Eigen::Index r, const double* d) {
    const std::uint8_t* occ = occ_.data() + r * w;
    std::uint8_t* o = centres.data() + r * w;
    for (std::int64_t c = 0; c < w; ++c) o[c] = (d[c] <= reach && occ[c] == 0) ? 1 : 0;
  });
  return centres;
}

std::pair<double, double> WorldRaster::max_clearance_point() const {
  if (occupied_count_ == width() * height()) {
    throw InvalidArgument("raster of " + std::to_string(width()) + " x " + std::to_string(height()) +
                          " pixels has no free pixel; accepted: a raster with at least one free pixel");
  }
  std::int64_t best = -1;
  double best_val = -1.0;
  const std::int64_t w = width();
  for_each_clearance_row([&](std::int64_t r, const double* row) {
    const std::uint8_t* occ = occ_.data() + r * w;
    for (std::int64_t c = 0; c < w; ++c) {
      if (occ[c] == 0 && row[c] > best_val) {
        best_val = row[c];
        best = r * w + c;
      }
    }
  });
  return {center_x(best % width()), center_y(best / width())};
}

std::pair<double, double> WorldRaster::default_start(double radius) const {
  require_radius(radius);
  const std::int64_t w = width();
  const std::int64_t n = w * height();
  // One pass of the clearance: where a centre may stand (1) and the clearance to float precision.
  // The exact doubles are recomputed afterwards for the few rows that can hold the maximum.
  std::optional<DistanceColumns> columns;
  if (!clearance_->ready.load(std::memory_order_acquire)) columns.emplace(occ_, true);
  StateArray marks(height(), w);
  std::vector<float> approx(static_cast<std::size_t>(n));
  const auto one_row = [&](Eigen::Index r, const double* row) {
    std::uint8_t* m = marks.data() + r * w;
    float* a = approx.data() + r * w;
    for (std::int64_t c = 0; c < w; ++c) {
      m[c] = row[c] > radius ? 1 : 0;
      a[c] = static_cast<float>(row[c]);
    }
  };
  if (columns) {
    columns->emit_all(res_x_, res_y_, one_row);
  } else {
    for_each_clearance_row(one_row);
  }
  const auto exact_rows = [&](const std::vector<Eigen::Index>& which, const DistanceRowSink& emit) {
    if (columns) {
      columns->emit_rows(res_x_, res_y_, which, emit);
    } else {
      for (const Eigen::Index r : which) emit(r, clearance_->data.data() + r * w);
    }
  };
  const std::vector<std::int64_t> largest = largest_regions(marks);
  if (largest.empty()) return max_clearance_point();
  // Rounding to float is monotonic, so each region's exact maximum is among its pixels whose
  // float equals the region's float maximum; only their rows are computed again, exactly.
  double win_val = -1.0;
  std::int64_t win_idx = -1;
  std::uint8_t* m = marks.data();
  for (const std::int64_t first : largest) {
    flood(marks, first % w, first / w, 2, 3);
    float top = -1.0F;
    for (std::int64_t i = 0; i < n; ++i)
      if (m[i] == 3 && approx[static_cast<std::size_t>(i)] > top) top = approx[static_cast<std::size_t>(i)];
    std::vector<Eigen::Index> rows;
    for (std::int64_t i = 0; i < n; ++i)
      if (m[i] == 3 && approx[static_cast<std::size_t>(i)] == top && (rows.empty() || rows.back() != i / w))
        rows.push_back(i / w);
    double val = -1.0;
    std::int64_t idx = -1;
    exact_rows(rows, [&](Eigen::Index r, const double* row) {
      const std::uint8_t* mr = m + r * w;
      for (std::int64_t c = 0; c < w; ++c) {
        if (mr[c] == 3 && row[c] > val) {
          val = row[c];
          idx = r * w + c;
        }
      }
    });
    if (val > win_val || (val == win_val && idx < win_idx)) {
      win_val = val;
      win_idx = idx;
    }
    flood(marks, first % w, first / w, 3, 2);
  }
  return {center_x(win_idx % w), center_y(win_idx / w)};
}

}  // namespace hybridmap
