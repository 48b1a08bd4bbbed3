#include "hybridmap/OccupancyGrid.hpp"

#include <algorithm>
#include <string>

#include "hybridmap/Validation.hpp"

namespace hybridmap {

OccupancyGrid::OccupancyGrid(GridKey key, int n) : key_(key), n_(n) {
  require_grid_cells(n);
  data_.assign(static_cast<std::size_t>(n) * n, 0.0f);
}

std::size_t OccupancyGrid::observed_cells() const {
  return static_cast<std::size_t>(std::count_if(data_.begin(), data_.end(), [](float v) { return v != 0.0f; }));
}

}  // namespace hybridmap
