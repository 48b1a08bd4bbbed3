/// @file types.hpp
/// @brief Aliases shared by every part of the core: cells, grid keys, poses, patches.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>

namespace hybridmap {

/// Stored occupancy value: log-odds log(p / (1 - p)); exactly 0 means "never observed".
using LogOdds = float;
/// Index of a cell along one axis of the global cell lattice (may be negative).
using CellIndex = std::int64_t;

/// floor(v) as an integer, without a libm call (x86-64 without SSE4.1 has no floor instruction):
/// equal to static_cast<std::int64_t>(std::floor(v)) for every finite |v| < 2^63.
inline std::int64_t floor_int(double v) {
  const auto i = static_cast<std::int64_t>(v);  // truncates towards zero
  return i - static_cast<std::int64_t>(static_cast<double>(i) > v);
}

/// A cell of the global lattice: world (x, y) lies in cell (floor(x / cell), floor(y / cell)).
struct Cell {
  CellIndex x = 0;
  CellIndex y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

/// Key of one fixed-size occupancy grid of the super grid: global cell (gx, gy) lives in
/// grid (floor(gx / N), floor(gy / N)).
struct GridKey {
  std::int32_t ix = 0;
  std::int32_t iy = 0;
  bool operator==(const GridKey& o) const { return ix == o.ix && iy == o.iy; }
  bool operator!=(const GridKey& o) const { return !(*this == o); }
};

struct GridKeyHash {
  std::size_t operator()(const GridKey& k) const noexcept {
    return std::hash<std::uint64_t>()((static_cast<std::uint64_t>(static_cast<std::uint32_t>(k.ix)) << 32) |
                                      static_cast<std::uint32_t>(k.iy));
  }
};

/// An edge of a grid. North is the +y edge (local row N-1), East the +x edge (local column N-1),
/// South the -y edge (local row 0), West the -x edge (local column 0).
enum class Edge : std::uint8_t { North = 0, East = 1, South = 2, West = 3 };

/// The four edges in the order detectors report them (N, E, S, W).
constexpr Edge kEdges[4] = {Edge::North, Edge::East, Edge::South, Edge::West};

/// Name of an edge as Python spells it ("NORTH", "EAST", "SOUTH", "WEST").
inline const char* edge_name(Edge e) {
  switch (e) {
    case Edge::North:
      return "NORTH";
    case Edge::East:
      return "EAST";
    case Edge::South:
      return "SOUTH";
    case Edge::West:
      return "WEST";
  }
  return "?";
}

/// The edge of the adjacent grid that faces `e` (North <-> South, East <-> West).
inline Edge opposite(Edge e) { return static_cast<Edge>((static_cast<std::uint8_t>(e) + 2) % 4); }

/// Unit step across edge `e` in grid keys and in cells: North (0, +1), East (+1, 0), South (0, -1), West (-1, 0).
struct EdgeStep {
  int dx = 0;
  int dy = 0;
};
inline EdgeStep edge_step(Edge e) {
  switch (e) {
    case Edge::North:
      return {0, 1};
    case Edge::East:
      return {1, 0};
    case Edge::South:
      return {0, -1};
    case Edge::West:
      return {-1, 0};
  }
  return {0, 0};
}

/// The grid across edge `e` of grid `k`.
inline GridKey neighbour_key(GridKey k, Edge e) {
  const EdgeStep s = edge_step(e);
  return GridKey{k.ix + s.dx, k.iy + s.dy};
}

/// A rectangle of patch columns/rows: columns [x0, x0 + width), rows [y0, y0 + height).
struct Rect {
  CellIndex x0 = 0;      ///< first patch column
  CellIndex y0 = 0;      ///< first patch row
  CellIndex width = 0;   ///< columns
  CellIndex height = 0;  ///< rows
};

/// Planar pose in the world frame: metres and radians.
struct Pose2D {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

/// Classification of a cell by its log-odds (see SensorModel::classify).
enum class CellState : std::uint8_t { Unknown = 0, Free = 1, Occupied = 2, Uncertain = 3 };

/// Row-major float array: row r, column c.
using LogOddsArray = Eigen::Array<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using StateArray = Eigen::Array<std::uint8_t, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using DoubleArray = Eigen::Array<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A dense rectangle of the global lattice: data(r, c) is global cell (origin.x + c, origin.y + r).
/// Rows grow with y (world "up"), columns with x.
struct Patch {
  Cell origin;
  LogOddsArray data;
  CellIndex width() const { return data.cols(); }
  CellIndex height() const { return data.rows(); }
};

/// Floor division for possibly negative numerators (b > 0).
inline CellIndex floor_div(CellIndex a, CellIndex b) {
  CellIndex q = a / b;
  return (a % b != 0 && a < 0) ? q - 1 : q;
}
/// Non-negative remainder matching floor_div (b > 0).
inline CellIndex floor_mod(CellIndex a, CellIndex b) {
  CellIndex m = a % b;
  return m < 0 ? m + b : m;
}

/// Raised for every invalid argument reaching the core; becomes ValueError in Python.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

}  // namespace hybridmap
