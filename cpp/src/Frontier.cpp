#include "hybridmap/Frontier.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

void require_region(const Rect& g, CellIndex cols, CellIndex rows) {
  const bool ok = g.x0 >= 0 && g.y0 >= 0 && g.width >= 0 && g.height >= 0 && g.x0 <= cols && g.y0 <= rows &&
                  g.width <= cols - g.x0 && g.height <= rows - g.y0;
  if (!ok) {
    std::ostringstream os;
    os << "region (x0=" << g.x0 << ", y0=" << g.y0 << ", width=" << g.width << ", height=" << g.height
       << ") is invalid; accepted: a rectangle with x0, y0, width, height >= 0 inside the " << cols << " x " << rows
       << " (columns x rows) patch";
    throw InvalidArgument(os.str());
  }
}

constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

/// K-means (Lloyd) over a group's cells with deterministic initialisation; returns centres.
/// xs/ys are the cells in BFS order.
void kmeans(const std::vector<double>& xs, const std::vector<double>& ys, int k, int iterations,
            std::vector<double>& cx, std::vector<double>& cy) {
  const std::size_t n = xs.size();
  cx.assign(static_cast<std::size_t>(k), 0.0);
  cy.assign(static_cast<std::size_t>(k), 0.0);
  for (int j = 0; j < k; ++j) {
    const std::size_t i = static_cast<std::size_t>(j) * n / static_cast<std::size_t>(k);
    cx[j] = xs[i];
    cy[j] = ys[i];
  }
  if (k == 1) {
    // One centre converges to the mean in one step.
    if (iterations > 0) {
      double sx = 0.0, sy = 0.0;
      for (std::size_t i = 0; i < n; ++i) {
        sx += xs[i];
        sy += ys[i];
      }
      cx[0] = sx / static_cast<double>(n);
      cy[0] = sy / static_cast<double>(n);
    }
    return;
  }
  std::vector<int> assign(n, -1);
  std::vector<double> sx(static_cast<std::size_t>(k)), sy(static_cast<std::size_t>(k));
  std::vector<std::size_t> count(static_cast<std::size_t>(k));
  for (int it = 0; it < iterations; ++it) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      int best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (int j = 0; j < k; ++j) {
        const double dx = xs[i] - cx[j], dy = ys[i] - cy[j];
        const double d = dx * dx + dy * dy;
        if (d < best_d) {
          best_d = d;
          best = j;
        }
      }
      if (assign[i] != best) {
        assign[i] = best;
        changed = true;
      }
    }
    if (!changed) break;
    std::fill(sx.begin(), sx.end(), 0.0);
    std::fill(sy.begin(), sy.end(), 0.0);
    std::fill(count.begin(), count.end(), 0);
    for (std::size_t i = 0; i < n; ++i) {
      sx[assign[i]] += xs[i];
      sy[assign[i]] += ys[i];
      ++count[assign[i]];
    }
    for (int j = 0; j < k; ++j) {
      if (count[j] == 0) continue;  // an empty cluster keeps its centre
      cx[j] = sx[j] / static_cast<double>(count[j]);
      cy[j] = sy[j] / static_cast<double>(count[j]);
    }
  }
}

}  // namespace

void FrontierParams::validate() const {
  require(min_size >= 1, "min_size", min_size, "an integer >= 1 (cells)");
  require(k >= 1, "k", k, "an integer >= 1 (representatives per frontier)");
  require(kmeans_iterations >= 0, "kmeans_iterations", kmeans_iterations, "an integer >= 0");
}

StateArray frontier_mask(const Eigen::Ref<const LogOddsArray>& data, const SensorModel& model, const Rect& region) {
  const CellIndex cols = data.cols(), rows = data.rows();
  require_region(region, cols, rows);
  StateArray mask = StateArray::Zero(region.height, region.width);
  if (region.width == 0 || region.height == 0) return mask;
  // Unknown flags of the region plus a one-cell ring, 0 outside the patch (not unknown there).
  const CellIndex uw = region.width + 2, uh = region.height + 2;
  std::vector<std::uint8_t> unknown(static_cast<std::size_t>(uw * uh), 0);
  for (CellIndex r = 0; r < uh; ++r) {
    const CellIndex pr = region.y0 - 1 + r;
    if (pr < 0 || pr >= rows) continue;
    for (CellIndex c = 0; c < uw; ++c) {
      const CellIndex pc = region.x0 - 1 + c;
      if (pc >= 0 && pc < cols) unknown[static_cast<std::size_t>(r * uw + c)] = data(pr, pc) == 0.0f ? 1 : 0;
    }
  }
  for (CellIndex r = 0; r < region.height; ++r) {
    const std::uint8_t* up = unknown.data() + (r + 2) * uw;  // rows r+1 +- 1 of the padded array
    const std::uint8_t* mid = unknown.data() + (r + 1) * uw;
    const std::uint8_t* down = unknown.data() + r * uw;
    for (CellIndex c = 0; c < region.width; ++c) {
      if (!model.is_free(data(region.y0 + r, region.x0 + c))) continue;
      // Column c of the region is column c + 1 of the padded array.
      const int near = up[c] | up[c + 1] | up[c + 2] | mid[c] | mid[c + 2] | down[c] | down[c + 1] | down[c + 2];
      mask(r, c) = near ? 1 : 0;
    }
  }
  return mask;
}

std::vector<FrontierGroup> extract_frontiers(const Eigen::Ref<const LogOddsArray>& data, Cell origin,
                                             const SensorModel& model, const Rect& region,
                                             const FrontierParams& params) {
  params.validate();
  const StateArray mask = frontier_mask(data, model, region);
  const CellIndex w = region.width, h = region.height;
  std::vector<FrontierGroup> out;
  if (w == 0 || h == 0) return out;

  // Pass 1: label 8-connected groups by BFS from each unlabelled cell in row-major order, so
  // labels follow the groups' first row-major cells; keep each group's BFS order for K-means.
  Eigen::Array<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> label =
      Eigen::Array<std::int32_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>::Constant(h, w, -1);
  std::vector<std::vector<std::int64_t>> bfs;  // per label: flat local indices r * w + c
  for (CellIndex r0 = 0; r0 < h; ++r0) {
    for (CellIndex c0 = 0; c0 < w; ++c0) {
      if (mask(r0, c0) == 0 || label(r0, c0) >= 0) continue;
      const std::int32_t id = static_cast<std::int32_t>(bfs.size());
      bfs.emplace_back();
      std::vector<std::int64_t>& order = bfs.back();
      label(r0, c0) = id;
      order.push_back(r0 * w + c0);
      for (std::size_t head = 0; head < order.size(); ++head) {
        const CellIndex r = order[head] / w, c = order[head] % w;
        for (int d = 0; d < 8; ++d) {
          const CellIndex nr = r + kDy[d], nc = c + kDx[d];
          if (nr < 0 || nr >= h || nc < 0 || nc >= w) continue;
          if (mask(nr, nc) == 0 || label(nr, nc) >= 0) continue;
          label(nr, nc) = id;
          order.push_back(nr * w + nc);
        }
      }
    }
  }

  // Pass 2: kept groups get their cells in row-major order by one scan of the labels.
  const std::size_t min_size = static_cast<std::size_t>(params.min_size);
  std::vector<std::int32_t> slot(bfs.size(), -1);
  for (std::size_t id = 0; id < bfs.size(); ++id) {
    if (bfs[id].size() < min_size) continue;
    slot[id] = static_cast<std::int32_t>(out.size());
    out.emplace_back();
    out.back().cells.reserve(bfs[id].size());
  }
  if (out.empty()) return out;
  const CellIndex gx0 = origin.x + region.x0, gy0 = origin.y + region.y0;
  for (CellIndex r = 0; r < h; ++r) {
    for (CellIndex c = 0; c < w; ++c) {
      const std::int32_t id = label(r, c);
      if (id < 0 || slot[id] < 0) continue;
      out[slot[id]].cells.push_back(Cell{gx0 + c, gy0 + r});
    }
  }

  // Representatives: K-means in region-local coordinates, centres snapped to group cells.
  std::vector<double> xs, ys, cx, cy;
  for (std::size_t id = 0; id < bfs.size(); ++id) {
    if (slot[id] < 0) continue;
    FrontierGroup& g = out[slot[id]];
    const std::vector<std::int64_t>& order = bfs[id];
    xs.resize(order.size());
    ys.resize(order.size());
    double sx = 0.0, sy = 0.0;
    for (std::size_t i = 0; i < order.size(); ++i) {
      xs[i] = static_cast<double>(order[i] % w);
      ys[i] = static_cast<double>(order[i] / w);
      sx += xs[i];
      sy += ys[i];
    }
    const double n = static_cast<double>(order.size());
    g.mean_x = static_cast<double>(gx0) + sx / n;
    g.mean_y = static_cast<double>(gy0) + sy / n;
    const int k = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(params.k), order.size()));
    kmeans(xs, ys, k, params.kmeans_iterations, cx, cy);
    for (int j = 0; j < k; ++j) {
      // g.cells is row-major, so a strict comparison breaks ties toward the first row-major cell.
      std::size_t best = 0;
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < g.cells.size(); ++i) {
        const double dx = static_cast<double>(g.cells[i].x - gx0) - cx[j];
        const double dy = static_cast<double>(g.cells[i].y - gy0) - cy[j];
        const double d = dx * dx + dy * dy;
        if (d < best_d) {
          best_d = d;
          best = i;
        }
      }
      const Cell rep = g.cells[best];
      bool seen = false;
      for (const Cell& q : g.representatives) seen = seen || q == rep;
      if (!seen) g.representatives.push_back(rep);
    }
  }
  return out;
}

std::vector<FrontierGroup> extract_frontiers(const Patch& patch, const SensorModel& model, const Rect& region,
                                             const FrontierParams& params) {
  return extract_frontiers(patch.data, patch.origin, model, region, params);
}

std::vector<FrontierGroup> extract_frontiers(const Patch& patch, const SensorModel& model,
                                             const FrontierParams& params) {
  return extract_frontiers(patch.data, patch.origin, model, Rect{0, 0, patch.width(), patch.height()}, params);
}

std::vector<FrontierGroup> extract_grid_frontiers(const SuperGrid& sg, GridKey key, const FrontierParams& params) {
  params.validate();
  const Patch p = sg.grid_patch(key, 1);
  const CellIndex n = sg.grid_cells();
  return extract_frontiers(p.data, p.origin, sg.model(), Rect{1, 1, n, n}, params);
}

}  // namespace hybridmap
