#include "hybridmap/SuperGrid.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

#include "hybridmap/Validation.hpp"

namespace hybridmap {

SuperGrid::SuperGrid(int grid_cells, double cell_size, SensorModel model)
    : n_(grid_cells), cell_(cell_size), model_(model) {
  require_grid_cells(grid_cells);
  if (!(std::isfinite(cell_size) && cell_size > 0.0)) {
    std::ostringstream os;
    os << "cell_size = " << cell_size << " is invalid; accepted: a finite number of metres > 0";
    throw InvalidArgument(os.str());
  }
}

Cell SuperGrid::world_to_cell(double x, double y) const {
  return Cell{static_cast<CellIndex>(std::floor(x / cell_)), static_cast<CellIndex>(std::floor(y / cell_))};
}

void SuperGrid::cell_center(Cell c, double& x, double& y) const {
  x = (static_cast<double>(c.x) + 0.5) * cell_;
  y = (static_cast<double>(c.y) + 0.5) * cell_;
}

GridKey SuperGrid::key_of(Cell c) const {
  return GridKey{static_cast<std::int32_t>(floor_div(c.x, n_)), static_cast<std::int32_t>(floor_div(c.y, n_))};
}

Cell SuperGrid::local_of(Cell c) const { return Cell{floor_mod(c.x, n_), floor_mod(c.y, n_)}; }

LogOdds SuperGrid::get(Cell c) const {
  const OccupancyGrid* g = find(key_of(c));
  if (!g) return 0.0f;
  Cell l = local_of(c);
  return g->at(static_cast<int>(l.x), static_cast<int>(l.y));
}

void SuperGrid::set(Cell c, LogOdds value) {
  Cell l = local_of(c);
  grid(key_of(c)).at(static_cast<int>(l.x), static_cast<int>(l.y)) = value;
}

void SuperGrid::update(Cell c, LogOdds delta) {
  Cell l = local_of(c);
  float& v = grid(key_of(c)).at(static_cast<int>(l.x), static_cast<int>(l.y));
  v = model_.apply(v, delta);
}

const OccupancyGrid* SuperGrid::find(GridKey k) const {
  auto it = grids_.find(k);
  return it == grids_.end() ? nullptr : it->second.get();
}

OccupancyGrid* SuperGrid::find(GridKey k) {
  auto it = grids_.find(k);
  return it == grids_.end() ? nullptr : it->second.get();
}

OccupancyGrid& SuperGrid::grid(GridKey k) {
  auto it = grids_.find(k);
  if (it != grids_.end()) return *it->second;
  auto res = grids_.emplace(k, std::make_unique<OccupancyGrid>(k, n_));
  return *res.first->second;
}

std::vector<GridKey> SuperGrid::keys() const {
  std::vector<GridKey> out;
  out.reserve(grids_.size());
  for (const auto& kv : grids_) out.push_back(kv.first);
  std::sort(out.begin(), out.end(),
            [](const GridKey& a, const GridKey& b) { return a.ix != b.ix ? a.ix < b.ix : a.iy < b.iy; });
  return out;
}

namespace {
// Block-wise addition shared by float blocks and mark blocks: walks the grids the block overlaps
// and adds row segments; grids whose part of the block is all zero are not created.
template <class T, class Update>
void add_blockwise(SuperGrid& sg, Cell origin, const T* data, CellIndex width, CellIndex height, CellIndex stride,
                   Update update) {
  if (width <= 0 || height <= 0) return;
  const int n = sg.grid_cells();
  const float lo = sg.model().clamp_min();
  const float hi = sg.model().clamp_max();
  const GridKey k0 = sg.key_of(origin);
  const GridKey k1 = sg.key_of(Cell{origin.x + width - 1, origin.y + height - 1});
  for (std::int32_t gy = k0.iy; gy <= k1.iy; ++gy) {
    const CellIndex cy0 = std::max<CellIndex>(static_cast<CellIndex>(gy) * n, origin.y);
    const CellIndex cy1 = std::min<CellIndex>(static_cast<CellIndex>(gy + 1) * n, origin.y + height);
    for (std::int32_t gx = k0.ix; gx <= k1.ix; ++gx) {
      const CellIndex cx0 = std::max<CellIndex>(static_cast<CellIndex>(gx) * n, origin.x);
      const CellIndex cx1 = std::min<CellIndex>(static_cast<CellIndex>(gx + 1) * n, origin.x + width);
      const CellIndex len = cx1 - cx0;
      CellIndex first_row = cy1;
      for (CellIndex cy = cy0; cy < cy1 && first_row == cy1; ++cy) {
        const T* src = data + (cy - origin.y) * stride + (cx0 - origin.x);
        for (CellIndex i = 0; i < len; ++i) {
          if (src[i] != T(0)) {
            first_row = cy;
            break;
          }
        }
      }
      if (first_row == cy1) continue;
      OccupancyGrid& g = sg.grid(GridKey{gx, gy});
      const CellIndex lx0 = cx0 - static_cast<CellIndex>(gx) * n;
      for (CellIndex cy = first_row; cy < cy1; ++cy) {
        const T* src = data + (cy - origin.y) * stride + (cx0 - origin.x);
        float* dst = g.row(static_cast<int>(cy - static_cast<CellIndex>(gy) * n)) + lx0;
        CellIndex i = 0;
        if constexpr (sizeof(T) == 1) {
          // Skip runs of untouched cells eight at a time.
          for (; i + 8 <= len; i += 8) {
            std::uint64_t word;
            std::memcpy(&word, src + i, 8);
            if (word == 0) continue;
            for (CellIndex j = i; j < i + 8; ++j) {
              if (src[j] != T(0)) {
                const float v = dst[j] + update(src[j]);
                dst[j] = v < lo ? lo : (v > hi ? hi : v);
              }
            }
          }
        }
        for (; i < len; ++i) {
          if (src[i] != T(0)) {
            const float v = dst[i] + update(src[i]);
            dst[i] = v < lo ? lo : (v > hi ? hi : v);
          }
        }
      }
    }
  }
}
}  // namespace

void SuperGrid::add_block(Cell origin, const float* data, CellIndex width, CellIndex height, CellIndex stride) {
  add_blockwise(*this, origin, data, width, height, stride, [](float u) { return u; });
}

void SuperGrid::add_marks(Cell origin, const std::uint8_t* marks, CellIndex width, CellIndex height, CellIndex stride,
                          const float* lut) {
  add_blockwise(*this, origin, marks, width, height, stride, [lut](std::uint8_t m) { return lut[m]; });
}

Patch SuperGrid::patch(Cell origin, CellIndex width, CellIndex height) const {
  if (width < 0 || height < 0) {
    throw InvalidArgument("patch size " + std::to_string(width) + " x " + std::to_string(height) +
                          " is invalid; accepted: non-negative width and height");
  }
  Patch p;
  p.origin = origin;
  p.data = LogOddsArray::Zero(height, width);
  if (width == 0 || height == 0) return p;
  const GridKey k0 = key_of(origin);
  const GridKey k1 = key_of(Cell{origin.x + width - 1, origin.y + height - 1});
  for (std::int32_t gy = k0.iy; gy <= k1.iy; ++gy) {
    for (std::int32_t gx = k0.ix; gx <= k1.ix; ++gx) {
      const OccupancyGrid* g = find(GridKey{gx, gy});
      if (!g) continue;
      const CellIndex cy0 = std::max<CellIndex>(static_cast<CellIndex>(gy) * n_, origin.y);
      const CellIndex cy1 = std::min<CellIndex>(static_cast<CellIndex>(gy + 1) * n_, origin.y + height);
      const CellIndex cx0 = std::max<CellIndex>(static_cast<CellIndex>(gx) * n_, origin.x);
      const CellIndex cx1 = std::min<CellIndex>(static_cast<CellIndex>(gx + 1) * n_, origin.x + width);
      for (CellIndex cy = cy0; cy < cy1; ++cy) {
        const float* src =
            g->row(static_cast<int>(cy - static_cast<CellIndex>(gy) * n_)) + (cx0 - static_cast<CellIndex>(gx) * n_);
        std::memcpy(&p.data(cy - origin.y, cx0 - origin.x), src, sizeof(float) * static_cast<std::size_t>(cx1 - cx0));
      }
    }
  }
  return p;
}

Patch SuperGrid::grid_patch(GridKey k, int halo) const {
  if (halo < 0) throw InvalidArgument("halo = " + std::to_string(halo) + " is invalid; accepted: an integer >= 0");
  Cell o = grid_origin(k);
  return patch(Cell{o.x - halo, o.y - halo}, n_ + 2 * halo, n_ + 2 * halo);
}

bool SuperGrid::bounding_box(Cell& min_cell, Cell& max_cell) const {
  if (grids_.empty()) return false;
  std::int32_t ix0 = std::numeric_limits<std::int32_t>::max(), iy0 = ix0;
  std::int32_t ix1 = std::numeric_limits<std::int32_t>::min(), iy1 = ix1;
  for (const auto& kv : grids_) {
    ix0 = std::min(ix0, kv.first.ix);
    iy0 = std::min(iy0, kv.first.iy);
    ix1 = std::max(ix1, kv.first.ix);
    iy1 = std::max(iy1, kv.first.iy);
  }
  min_cell = grid_origin(GridKey{ix0, iy0});
  Cell o = grid_origin(GridKey{ix1, iy1});
  max_cell = Cell{o.x + n_ - 1, o.y + n_ - 1};
  return true;
}

Patch SuperGrid::export_dense() const {
  Cell lo, hi;
  if (!bounding_box(lo, hi)) return Patch{};
  return patch(lo, hi.x - lo.x + 1, hi.y - lo.y + 1);
}

std::size_t SuperGrid::memory_bytes() const {
  // Cell storage plus the hash map's nodes and buckets.
  const std::size_t per_grid = sizeof(OccupancyGrid) + sizeof(float) * static_cast<std::size_t>(n_) * n_ +
                               sizeof(std::pair<const GridKey, std::unique_ptr<OccupancyGrid>>) + 2 * sizeof(void*);
  return sizeof(*this) + grids_.size() * per_grid + grids_.bucket_count() * sizeof(void*);
}

}  // namespace hybridmap
