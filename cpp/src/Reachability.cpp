/// @file Reachability.cpp
/// @brief Reachable free space at map resolution, band-limited sweep of the disc's footprint.
#include "hybridmap/Reachability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

constexpr double kSamples[3] = {0.1, 0.5, 0.9};

/// For every pixel, the row distance to the nearest reachable pixel centre of the same column,
/// capped at cap (no such pixel within cap rows: cap).
std::vector<std::uint16_t> column_distances(const StateArray& reach, std::int64_t cap) {
  const std::int64_t h = reach.rows();
  const std::int64_t w = reach.cols();
  const auto capped = static_cast<std::uint16_t>(cap);
  std::vector<std::uint16_t> d(static_cast<std::size_t>(h * w), capped);
  std::vector<std::int64_t> last(static_cast<std::size_t>(w), -cap - 1);
  for (std::int64_t r = 0; r < h; ++r) {
    for (std::int64_t c = 0; c < w; ++c) {
      if (reach(r, c) != 0) last[c] = r;
      d[r * w + c] = static_cast<std::uint16_t>(std::min(cap, r - last[c]));
    }
  }
  std::fill(last.begin(), last.end(), h + cap + 1);
  for (std::int64_t r = h - 1; r >= 0; --r) {
    for (std::int64_t c = 0; c < w; ++c) {
      if (reach(r, c) != 0) last[c] = r;
      const auto v = static_cast<std::uint16_t>(std::min(cap, last[c] - r));
      if (v < d[r * w + c]) d[r * w + c] = v;
    }
  }
  return d;
}

/// True if pixel (px, py) lies within radius of a reachable pixel centre; `col` from
/// column_distances with cap ky + 1, kx the column reach of the radius.
bool swept(const std::vector<std::uint16_t>& col, std::int64_t w, std::int64_t px, std::int64_t py, std::int64_t kx,
           std::int64_t ky, double sx2, double sy2, double radius) {
  const std::int64_t c0 = std::max<std::int64_t>(0, px - kx);
  const std::int64_t c1 = std::min<std::int64_t>(w - 1, px + kx);
  const std::uint16_t* row = col.data() + py * w;
  double best = std::numeric_limits<double>::infinity();
  for (std::int64_t c = c0; c <= c1; ++c) {
    if (row[c] > ky) continue;
    // Same evaluation order as distance_transform: sx2 * d * d + sy2 * e * e.
    const auto dx = static_cast<double>(c - px);
    const auto dy = static_cast<double>(row[c]);
    const double v = sx2 * dx * dx + sy2 * dy * dy;
    best = std::min(best, v);
  }
  return std::sqrt(best) <= radius;
}

}  // namespace

ReachableReference reachable_reference(const WorldRaster& world, double cell, double radius, double x, double y) {
  require_positive("cell", cell);
  const StateArray reach = world.disc_reachable_mask(x, y, radius);  // validates radius and start
  const double x0 = world.origin_x();
  const double y0 = world.origin_y();
  ReachableReference ref;
  ref.origin_x = static_cast<std::int64_t>(std::floor(x0 / cell));
  ref.origin_y = static_cast<std::int64_t>(std::floor(y0 / cell));
  const auto gx1 = static_cast<std::int64_t>(std::ceil((x0 + world.width_m()) / cell));
  const auto gy1 = static_cast<std::int64_t>(std::ceil((y0 + world.height_m()) / cell));
  const std::int64_t cw = gx1 - ref.origin_x;
  const std::int64_t ch = gy1 - ref.origin_y;
  ref.mask = StateArray::Zero(ch, cw);
  const std::int64_t w = world.width();
  const std::int64_t h = world.height();
  const double rx = world.res_x();
  const double ry = world.res_y();
  const auto kx = static_cast<std::int64_t>(std::floor(radius / rx)) + 1;
  const auto ky = std::min<std::int64_t>(static_cast<std::int64_t>(std::floor(radius / ry)) + 1, 65000);
  const std::vector<std::uint16_t> col = column_distances(reach, ky + 1);
  const double sx2 = rx * rx;
  const double sy2 = ry * ry;
  const StateArray& occ = world.occupancy();
  // Pixel column of sample fraction f in cell column i (and rows likewise), -1 if outside.
  auto sample_px = [&](std::int64_t i, double f) {
    const auto p =
        static_cast<std::int64_t>(std::floor(((static_cast<double>(ref.origin_x + i) + f) * cell - x0) / rx));
    return (p >= 0 && p < w) ? p : -1;
  };
  auto sample_py = [&](std::int64_t j, double f) {
    const auto p =
        static_cast<std::int64_t>(std::floor(((static_cast<double>(ref.origin_y + j) + f) * cell - y0) / ry));
    return (p >= 0 && p < h) ? p : -1;
  };
  std::vector<std::int64_t> pxs(static_cast<std::size_t>(cw * 3));
  for (std::int64_t i = 0; i < cw; ++i)
    for (int k = 0; k < 3; ++k) pxs[i * 3 + k] = sample_px(i, kSamples[k]);
  for (std::int64_t j = 0; j < ch; ++j) {
    const std::int64_t pys[3] = {sample_py(j, kSamples[0]), sample_py(j, kSamples[1]), sample_py(j, kSamples[2])};
    if (pys[0] < 0 || pys[1] < 0 || pys[2] < 0) continue;
    for (std::int64_t i = 0; i < cw; ++i) {
      const std::int64_t* p = &pxs[i * 3];
      if (p[0] < 0 || p[1] < 0 || p[2] < 0) continue;
      bool free = true;
      for (int a = 0; a < 3 && free; ++a)
        for (int b = 0; b < 3 && free; ++b) free = occ(pys[a], p[b]) == 0;
      if (!free || !swept(col, w, p[1], pys[1], kx, ky, sx2, sy2, radius)) continue;
      ref.mask(j, i) = 1;
      ++ref.count;
    }
  }
  return ref;
}

}  // namespace hybridmap
