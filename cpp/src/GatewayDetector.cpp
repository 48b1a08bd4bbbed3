/// @file GatewayDetector.cpp
/// @brief Gateway detection with perpendicular lookahead on both sides of each edge (paper §II-C).
#include "hybridmap/GatewayDetector.hpp"

#include <cmath>
#include <sstream>

#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

void GatewayParams::validate(int grid_cells) const {
  if (lookahead_cells < 1 || lookahead_cells > grid_cells - 1) {
    std::ostringstream os;
    os << "lookahead_cells = " << lookahead_cells << " is invalid; accepted: an integer in [1, " << grid_cells - 1
       << "] (grid_cells - 1)";
    throw InvalidArgument(os.str());
  }
  if (min_width_cells < 1 || min_width_cells > grid_cells) {
    std::ostringstream os;
    os << "min_width_cells = " << min_width_cells << " is invalid; accepted: an integer in [1, " << grid_cells
       << "] (grid_cells)";
    throw InvalidArgument(os.str());
  }
}

namespace {

struct EdgeWalk {
  Edge edge;
  // Global cell of edge index i: (x0 + i * ax, y0 + i * ay); the perpendicular runs outward
  // (edge_step(edge)), so the checked cells are edge cell + t * step for t in [-L, L].
  CellIndex x0, y0;
  int ax, ay;
};

void require_inside(const Patch& p, CellIndex x_lo, CellIndex x_hi, CellIndex y_lo, CellIndex y_hi) {
  // Inclusive global bounds [x_lo, x_hi] x [y_lo, y_hi].
  if (x_lo < p.origin.x || y_lo < p.origin.y || x_hi >= p.origin.x + p.width() || y_hi >= p.origin.y + p.height()) {
    std::ostringstream os;
    os << "patch with origin (" << p.origin.x << ", " << p.origin.y << ") and size " << p.width() << " x " << p.height()
       << " is invalid; accepted: a patch covering cells x in [" << x_lo << ", " << x_hi << "], y in [" << y_lo << ", "
       << y_hi << "] (the grid plus lookahead_cells beyond each edge)";
    throw InvalidArgument(os.str());
  }
}

}  // namespace

std::vector<Gateway> detect_gateways(const Patch& patch, GridKey key, int grid_cells, double cell_size,
                                     const SensorModel& model, const GatewayParams& params) {
  require_grid_cells(grid_cells);
  if (!(cell_size > 0.0) || !std::isfinite(cell_size)) {
    std::ostringstream os;
    os << "cell_size = " << cell_size << " is invalid; accepted: a finite number > 0";
    throw InvalidArgument(os.str());
  }
  params.validate(grid_cells);
  const CellIndex n = grid_cells;
  const int look = params.lookahead_cells;
  const CellIndex gx0 = static_cast<CellIndex>(key.ix) * n;
  const CellIndex gy0 = static_cast<CellIndex>(key.iy) * n;
  // N/S edges look along y over the grid's columns, E/W edges along x over its rows.
  require_inside(patch, gx0, gx0 + n - 1, gy0 - look, gy0 + n - 1 + look);
  require_inside(patch, gx0 - look, gx0 + n - 1 + look, gy0, gy0 + n - 1);

  const EdgeWalk walks[4] = {
      {Edge::North, gx0, gy0 + n - 1, 1, 0},
      {Edge::East, gx0 + n - 1, gy0, 0, 1},
      {Edge::South, gx0, gy0, 1, 0},
      {Edge::West, gx0, gy0, 0, 1},
  };

  std::vector<Gateway> out;
  for (const EdgeWalk& w : walks) {
    const EdgeStep out_step = edge_step(w.edge);
    auto clear = [&](int i) {
      const CellIndex ex = w.x0 + static_cast<CellIndex>(i) * w.ax;
      const CellIndex ey = w.y0 + static_cast<CellIndex>(i) * w.ay;
      for (int t = -look; t <= look; ++t) {
        const CellIndex c = ex + t * out_step.dx - patch.origin.x;
        const CellIndex r = ey + t * out_step.dy - patch.origin.y;
        if (!model.is_free(patch.data(r, c))) return false;
      }
      return true;
    };
    auto emit = [&](int first, int last) {
      if (last - first + 1 < params.min_width_cells) return;
      Gateway g;
      g.key = key;
      g.edge = w.edge;
      g.first = first;
      g.last = last;
      g.width = (last - first + 1) * cell_size;
      const double along = 0.5 * static_cast<double>(first + last + 1);
      switch (w.edge) {
        case Edge::North:
          g.center_x = (static_cast<double>(gx0) + along) * cell_size;
          g.center_y = static_cast<double>(gy0 + n) * cell_size;
          break;
        case Edge::South:
          g.center_x = (static_cast<double>(gx0) + along) * cell_size;
          g.center_y = static_cast<double>(gy0) * cell_size;
          break;
        case Edge::East:
          g.center_x = static_cast<double>(gx0 + n) * cell_size;
          g.center_y = (static_cast<double>(gy0) + along) * cell_size;
          break;
        case Edge::West:
          g.center_x = static_cast<double>(gx0) * cell_size;
          g.center_y = (static_cast<double>(gy0) + along) * cell_size;
          break;
      }
      out.push_back(g);
    };
    int run_start = -1;
    for (int i = 0; i < grid_cells; ++i) {
      if (clear(i)) {
        if (run_start < 0) run_start = i;
      } else if (run_start >= 0) {
        emit(run_start, i - 1);
        run_start = -1;
      }
    }
    if (run_start >= 0) emit(run_start, grid_cells - 1);
  }
  return out;
}

std::vector<Gateway> detect_gateways(const SuperGrid& sg, GridKey key, const GatewayParams& params) {
  params.validate(sg.grid_cells());
  return detect_gateways(sg.grid_patch(key, params.lookahead_cells), key, sg.grid_cells(), sg.cell_size(), sg.model(),
                         params);
}

}  // namespace hybridmap
