// Bindings of planning: distance transform, gateway detection (paper §II-C), local planner, the
// route graph of hierarchical plans.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <iomanip>
#include <limits>
#include <optional>
#include <sstream>

#include "convert.hpp"
#include "hybridmap/CostMatrix.hpp"
#include "hybridmap/DistanceTransform.hpp"
#include "hybridmap/GatewayDetector.hpp"
#include "hybridmap/LocalPlanner.hpp"
#include "hybridmap/RouteGraph.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

using U8Array2 = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>;

/// Moves a result array into numpy without a second copy (the capsule owns the buffer).
template <typename EigenArray>
py::array_t<typename EigenArray::Scalar> owned_array(EigenArray&& a) {
  using T = typename EigenArray::Scalar;
  auto* heap = new EigenArray(std::move(a));
  py::capsule owner(heap, [](void* p) { delete static_cast<EigenArray*>(p); });
  const py::ssize_t rows = heap->rows(), cols = heap->cols();
  return py::array_t<T>({rows, cols}, {cols * static_cast<py::ssize_t>(sizeof(T)), static_cast<py::ssize_t>(sizeof(T))},
                        heap->data(), owner);
}

/// A read-only zero-copy view of an array owned by `owner`.
template <typename EigenArray>
py::array_t<typename EigenArray::Scalar> readonly_view(const EigenArray& a, py::handle owner) {
  using T = typename EigenArray::Scalar;
  const py::ssize_t rows = a.rows(), cols = a.cols();
  py::array_t<T> out({rows, cols}, {cols * static_cast<py::ssize_t>(sizeof(T)), static_cast<py::ssize_t>(sizeof(T))},
                     a.data(), owner);
  py::detail::array_proxy(out.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return out;
}

py::array_t<std::int64_t> path_array(const std::vector<Cell>& path) {
  py::array_t<std::int64_t> out({static_cast<py::ssize_t>(path.size()), py::ssize_t{2}});
  auto v = out.mutable_unchecked<2>();
  for (std::size_t k = 0; k < path.size(); ++k) {
    v(static_cast<py::ssize_t>(k), 0) = path[k].x;
    v(static_cast<py::ssize_t>(k), 1) = path[k].y;
  }
  return out;
}

/// Cells from a (k, 2) array or any sequence of (x, y) pairs.
std::vector<Cell> to_cells(const py::handle& h) {
  std::vector<Cell> out;
  for (const py::handle item : h) out.push_back(to_cell(item));
  return out;
}

std::optional<Rect> to_rect(const py::object& o) {
  if (o.is_none()) return std::nullopt;
  auto seq = o.cast<py::sequence>();
  if (seq.size() != 4) {
    throw InvalidArgument("grid_rect has " + std::to_string(seq.size()) +
                          " values; accepted: None or (x0, y0, width, height) in patch columns/rows");
  }
  return Rect{seq[0].cast<CellIndex>(), seq[1].cast<CellIndex>(), seq[2].cast<CellIndex>(), seq[3].cast<CellIndex>()};
}

std::string gateway_repr(const Gateway& g) {
  std::ostringstream os;
  os << std::setprecision(6) << "Gateway(key=(" << g.key.ix << ", " << g.key.iy << "), edge=Edge." << edge_name(g.edge)
     << ", first=" << g.first << ", last=" << g.last << ", center=(" << g.center_x << ", " << g.center_y
     << "), width=" << g.width << ")";
  return os.str();
}

std::string params_repr(const PlannerParams& p) {
  std::ostringstream os;
  os << std::setprecision(6) << "PlannerParams(robot_radius=" << p.robot_radius << ", w_turn=" << p.w_turn
     << ", w_obstacle=" << p.w_obstacle << ", obstacle_influence=" << p.obstacle_influence << ", w_edge=" << p.w_edge
     << ", edge_margin=" << p.edge_margin << ", safety_margin=" << p.safety_margin << ", w_safety=" << p.w_safety
     << ", allow_unknown=" << (p.allow_unknown ? "True" : "False") << ", start_escape_radius=" << p.start_escape_radius
     << ", bucket_queue=" << (p.bucket_queue ? "True" : "False") << ")";
  return os.str();
}

GatewayParams gateway_params(int lookahead_cells, int min_width_cells) {
  GatewayParams p;
  p.lookahead_cells = lookahead_cells;
  p.min_width_cells = min_width_cells;
  return p;
}

py::list gateway_list(const std::vector<Gateway>& gs) {
  py::list out;
  for (const auto& g : gs) out.append(py::cast(g));
  return out;
}

}  // namespace

void register_planning(py::module_& m) {
  // ---------------------------------------------------------------- distance transform
  m.def(
      "distance_transform",
      [](const U8Array2& obstacles, double spacing_x, double spacing_y, bool border_is_obstacle) {
        if (obstacles.ndim() != 2) {
          throw InvalidArgument("obstacles must be a 2-D array; got " + std::to_string(obstacles.ndim()) + "-D");
        }
        Eigen::Map<const StateArray> view(obstacles.data(), obstacles.shape(0), obstacles.shape(1));
        return owned_array(distance_transform(view, spacing_x, spacing_y, border_is_obstacle));
      },
      py::arg("obstacles"), py::arg("spacing_x") = 1.0, py::arg("spacing_y") = 1.0,
      py::arg("border_is_obstacle") = false,
      "Exact Euclidean distance transform (Felzenszwalb & Huttenlocher 2012).\n\n"
      "obstacles: 2-D array, nonzero = obstacle; rows are y, columns x. Returns float64 distances from\n"
      "each cell centre to the nearest obstacle centre, with columns spacing_x and rows spacing_y apart;\n"
      "0 on obstacles, inf where there is none. border_is_obstacle: the ring just outside counts.");

  // ---------------------------------------------------------------- gateways
  py::enum_<Edge>(m, "Edge", "Edge of a grid: NORTH = +y (local row N-1), EAST = +x, SOUTH = -y, WEST = -x.")
      .value(edge_name(Edge::North), Edge::North)
      .value(edge_name(Edge::East), Edge::East)
      .value(edge_name(Edge::South), Edge::South)
      .value(edge_name(Edge::West), Edge::West)
      .def_property_readonly("opposite", &opposite, "the facing edge of the adjacent grid")
      .def_property_readonly(
          "step",
          [](Edge e) {
            const EdgeStep s = edge_step(e);
            return py::make_tuple(s.dx, s.dy);
          },
          "(dx, dy) from a grid to the grid across this edge: NORTH (0, 1), EAST (1, 0), ...");

  py::class_<Gateway>(m, "Gateway",
                      "A metric gateway (paper §II-C): a maximal run of edge cells free with clearance on both sides.")
      .def_property_readonly(
          "key", [](const Gateway& g) { return py::make_tuple(g.key.ix, g.key.iy); }, "grid key (ix, iy)")
      .def_property_readonly("edge", [](const Gateway& g) { return g.edge; })
      .def_property_readonly(
          "first", [](const Gateway& g) { return g.first; },
          "first cell along the edge, local coordinate (x for NORTH/SOUTH, y for EAST/WEST)")
      .def_property_readonly(
          "last", [](const Gateway& g) { return g.last; }, "last cell along the edge (inclusive)")
      .def_property_readonly("cells", &Gateway::cells, "last - first + 1")
      .def_property_readonly(
          "center", [](const Gateway& g) { return py::make_tuple(g.center_x, g.center_y); },
          "world (x, y) of the run's centre on the line between the two grids")
      .def_property_readonly(
          "width", [](const Gateway& g) { return g.width; }, "metres: cells * cell size")
      .def(
          "__eq__", [](const Gateway& a, const Gateway& b) { return a == b; }, py::arg("other"))
      .def("__hash__",
           [](const Gateway& g) {
             return py::hash(py::make_tuple(g.key.ix, g.key.iy, static_cast<int>(g.edge), g.first, g.last));
           })
      .def("__repr__", &gateway_repr);

  py::class_<GatewayParams>(m, "GatewayParams", "Parameters of gateway detection.")
      .def(py::init(&gateway_params), py::arg("lookahead_cells") = 5, py::arg("min_width_cells") = 8)
      .def_readwrite("lookahead_cells", &GatewayParams::lookahead_cells,
                     "cells checked perpendicular to the edge on each side (0.35 m = 5 cells)")
      .def_readwrite("min_width_cells", &GatewayParams::min_width_cells, "shortest run that is a gateway (8 cells)")
      .def("validate", &GatewayParams::validate, py::arg("grid_cells"));

  m.def(
      "detect_gateways",
      [](const SuperGrid& sg, const py::handle& key, int lookahead_cells, int min_width_cells) {
        return gateway_list(detect_gateways(sg, to_key(key), gateway_params(lookahead_cells, min_width_cells)));
      },
      py::arg("supergrid"), py::arg("key"), py::arg("lookahead_cells") = 5, py::arg("min_width_cells") = 8,
      "Gateways of grid `key` (ix, iy) of a SuperGrid, ordered NORTH, EAST, SOUTH, WEST, then by first.\n"
      "An edge cell counts when it and lookahead_cells cells on each side of the edge, perpendicular to\n"
      "it, are free; runs of at least min_width_cells such cells are gateways. Absent neighbours are\n"
      "unknown and block.");

  m.def(
      "detect_gateways_patch",
      [](const FloatArray2& patch, const py::handle& origin, const py::handle& key, int grid_cells, double cell_size,
         int lookahead_cells, int min_width_cells, const SensorModel& model) {
        const Patch p = to_patch(patch, origin);
        return gateway_list(detect_gateways(p, to_key(key), grid_cells, cell_size, model,
                                            gateway_params(lookahead_cells, min_width_cells)));
      },
      py::arg("patch"), py::arg("origin"), py::arg("key"), py::arg("grid_cells") = 49, py::arg("cell_size") = 0.07,
      py::arg("lookahead_cells") = 5, py::arg("min_width_cells") = 8, py::arg("model") = SensorModel(),
      "detect_gateways on a dense float32 log-odds array whose element [r, c] is global cell origin + (c, r);\n"
      "it must cover the grid plus lookahead_cells beyond each edge. model: the SensorModel that classifies cells.");

  // ---------------------------------------------------------------- local planner
  py::class_<PlannerParams>(m, "PlannerParams",
                            "Cost of the local planner. A step of length s into cell v costs\n"
                            "s * (1 + w_obstacle * max(0, (obstacle_influence - clearance) / obstacle_influence)\n"
                            "      + w_edge * max(0, (edge_margin - edge_distance) / edge_margin)\n"
                            "      + w_safety * max(0, (robot_radius + safety_margin - clearance) / safety_margin))\n"
                            "+ w_turn * (heading change in 45 degree units). Lengths in metres.")
      .def(py::init([](double robot_radius, double w_turn, double w_obstacle, double obstacle_influence, double w_edge,
                       double edge_margin, bool allow_unknown, double start_escape_radius, bool bucket_queue,
                       double safety_margin, double w_safety) {
             PlannerParams p;
             p.robot_radius = robot_radius;
             p.w_turn = w_turn;
             p.w_obstacle = w_obstacle;
             p.obstacle_influence = obstacle_influence;
             p.w_edge = w_edge;
             p.edge_margin = edge_margin;
             p.allow_unknown = allow_unknown;
             p.start_escape_radius = start_escape_radius;
             p.bucket_queue = bucket_queue;
             p.safety_margin = safety_margin;
             p.w_safety = w_safety;
             p.validate();
             return p;
           }),
           py::arg("robot_radius") = PlannerParams().robot_radius, py::arg("w_turn") = PlannerParams().w_turn,
           py::arg("w_obstacle") = PlannerParams().w_obstacle,
           py::arg("obstacle_influence") = PlannerParams().obstacle_influence,
           py::arg("w_edge") = PlannerParams().w_edge, py::arg("edge_margin") = PlannerParams().edge_margin,
           py::arg("allow_unknown") = PlannerParams().allow_unknown,
           py::arg("start_escape_radius") = PlannerParams().start_escape_radius,
           py::arg("bucket_queue") = PlannerParams().bucket_queue,
           py::arg("safety_margin") = PlannerParams().safety_margin, py::arg("w_safety") = PlannerParams().w_safety)
      .def_readwrite("robot_radius", &PlannerParams::robot_radius, "m; cells with clearance <= this are blocked")
      .def_readwrite("w_turn", &PlannerParams::w_turn,
                     "m-equivalent per 45 degrees of heading change; 0 = plain Dijkstra")
      .def_readwrite("w_obstacle", &PlannerParams::w_obstacle)
      .def_readwrite("obstacle_influence", &PlannerParams::obstacle_influence, "m")
      .def_readwrite("w_edge", &PlannerParams::w_edge)
      .def_readwrite("edge_margin", &PlannerParams::edge_margin, "m")
      .def_readwrite("safety_margin", &PlannerParams::safety_margin,
                     "m; band beyond robot_radius whose clearance costs w_safety more (0: none)")
      .def_readwrite("w_safety", &PlannerParams::w_safety)
      .def_readwrite("allow_unknown", &PlannerParams::allow_unknown)
      .def_readwrite("start_escape_radius", &PlannerParams::start_escape_radius,
                     "m; non-occupied cells this close to the start are traversable")
      .def_readwrite("bucket_queue", &PlannerParams::bucket_queue,
                     "Dijkstra's queue: True = buckets one cell wide (Dial's), False = a binary heap; same costs")
      .def("validate", &PlannerParams::validate)
      .def("__repr__", &params_repr);

  py::class_<LocalPlanner>(m, "LocalPlanner",
                           "Dijkstra / A* on one patch, 8-connected, no corner cutting past occupied cells.\n"
                           "Traversable: free (or unknown if allowed) with clearance > robot_radius, plus the\n"
                           "non-occupied cells within start_escape_radius of the start. Cells are global (gx, gy).")
      .def(py::init([](const FloatArray2& patch, const py::handle& origin, double cell_size,
                       const PlannerParams& params, const py::object& grid_rect, const SensorModel& model) {
             const Patch p = to_patch(patch, origin);
             return LocalPlanner(p, model, cell_size, params, to_rect(grid_rect));
           }),
           py::arg("patch"), py::arg("origin"), py::arg("cell_size") = 0.07, py::arg("params") = PlannerParams(),
           py::arg("grid_rect") = py::none(), py::arg("model") = SensorModel(),
           "patch: float32 log-odds, element [r, c] = global cell origin + (c, r).\n"
           "grid_rect: (x0, y0, width, height) of the grid in patch columns/rows for the edge penalty, or None.\n"
           "model: the SensorModel that classifies cells (free below p_free, occupied above p_occupied).")
      .def(
          "search",
          [](LocalPlanner& pl, const py::handle& start, const py::object& targets) {
            if (targets.is_none()) {
              pl.search(to_cell(start));
            } else {
              pl.search(to_cell(start), to_cells(targets));
            }
          },
          py::arg("start"), py::arg("targets") = py::none(),
          "Dijkstra from start (gx, gy) to every cell; then query cost / path / costs.\n"
          "targets: (k, 2) global cells or None; if given, the search stops once their costs are final\n"
          "(exact for them and for every cell no dearer than the dearest reachable one; other cells may read\n"
          "inf or more), with the same costs and paths for them as a whole search.")
      .def(
          "open_cells", [](LocalPlanner& pl, const py::handle& cells) { return pl.open_cells(to_cells(cells)); },
          py::arg("cells"),
          "make the non-occupied cells of (k, 2) global cells traversable whatever their clearance (cells the\n"
          "robot's centre has been in); call before search. Returns how many it opened.")
      .def(
          "search_best",
          [](LocalPlanner& pl, const py::handle& start, const py::handle& targets, const std::vector<double>& offsets) {
            return pl.search_best(to_cell(start), to_cells(targets), offsets);
          },
          py::arg("start"), py::arg("targets"), py::arg("offsets"),
          "Dijkstra from start that stops once the target of least cost + offset is known; returns its first\n"
          "index (-1 if no target is reachable). cost / path are exact for it (and for every target tied with\n"
          "it); other cells may read more or inf. offsets: one finite value >= 0 per target.")
      .def(
          "cost", [](const LocalPlanner& pl, const py::handle& goal) { return pl.cost(to_cell(goal)); },
          py::arg("goal"), "least cost from the last search's start (inf if unreachable)")
      .def(
          "path", [](const LocalPlanner& pl, const py::handle& goal) { return path_array(pl.path(to_cell(goal))); },
          py::arg("goal"), "int64 (k, 2) global cells from start to goal inclusive; (0, 2) if unreachable")
      .def(
          "costs", [](const LocalPlanner& pl) { return owned_array(pl.costs()); },
          "float64 array shaped like the patch (rows = y): cost of every cell, inf if unreachable")
      .def(
          "best_near",
          [](const LocalPlanner& pl, const py::handle& center, int radius, const py::object& region) -> py::tuple {
            Cell best{};
            const double score = pl.best_near(to_cell(center), radius, to_rect(region), &best);
            if (!(score < std::numeric_limits<double>::infinity())) return py::make_tuple(score, py::none());
            return py::make_tuple(score, py::make_tuple(best.x, best.y));
          },
          py::arg("center"), py::arg("radius"), py::arg("region") = py::none(),
          "(score, (gx, gy)) of the cell within `radius` cells of `center` (a disc) and inside `region`\n"
          "(x0, y0, width, height in patch columns/rows, or None) that minimises cost + 2 * distance (m);\n"
          "the first in row-major order on ties; (inf, None) if none is reachable")
      .def(
          "plan_astar",
          [](LocalPlanner& pl, const py::handle& start, const py::handle& goal) {
            double c = 0.0;
            const auto path = pl.plan_astar(to_cell(start), to_cell(goal), &c);
            return py::make_tuple(c, path_array(path));
          },
          py::arg("start"), py::arg("goal"),
          "A* with the octile heuristic: (cost, path) with the same optimal cost as search + cost;\n"
          "leaves the last search's results untouched")
      .def(
          "path_cost", [](LocalPlanner& pl, const py::handle& cells) { return pl.path_cost(to_cells(cells)); },
          py::arg("cells"), "cost of walking a sequence of 8-adjacent cells (inf if a step is illegal)")
      .def_property_readonly(
          "clearance",
          [](py::object self) { return readonly_view(self.cast<const LocalPlanner&>().clearance(), self); },
          "read-only float64 view: metres from each cell centre to the nearest occupied cell centre")
      .def_property_readonly(
          "traversable",
          [](py::object self) { return readonly_view(self.cast<const LocalPlanner&>().traversable(), self); },
          "read-only uint8 view: 1 where traversable (without any start escape zone)")
      .def_property_readonly(
          "step_factor", [](const LocalPlanner& pl) { return owned_array(pl.step_factor()); },
          "per-metre cost factor of entering each cell (>= 1)")
      .def_property_readonly("origin",
                             [](const LocalPlanner& pl) { return py::make_tuple(pl.origin().x, pl.origin().y); })
      .def_property_readonly("width", &LocalPlanner::width)
      .def_property_readonly("height", &LocalPlanner::height)
      .def_property_readonly("cell_size", &LocalPlanner::cell_size)
      .def_property_readonly("params", &LocalPlanner::params)
      .def_property_readonly("directional", &LocalPlanner::directional,
                             "True when searches carry the heading (w_turn > 0)")
      .def_property_readonly("searched", &LocalPlanner::searched)
      .def_property_readonly("start",
                             [](const LocalPlanner& pl) -> py::object {
                               if (!pl.searched()) return py::none();
                               return py::make_tuple(pl.start().x, pl.start().y);
                             })
      .def(
          "contains", [](const LocalPlanner& pl, const py::handle& c) { return pl.contains(to_cell(c)); },
          py::arg("cell"));

  m.def(
      "plan_in_supergrid",
      [](const SuperGrid& sg, const py::handle& key, int halo, const py::handle& start, const py::handle& goals,
         const PlannerParams& params) {
        const GridKey k = to_key(key);
        const Cell s = to_cell(start);
        const std::vector<Cell> gs = to_cells(goals);
        const Patch p = sg.grid_patch(k, halo);
        const CellIndex n = sg.grid_cells();
        LocalPlanner pl(p, sg.model(), sg.cell_size(), params, Rect{halo, halo, n, n});
        pl.search(s);
        py::list out;
        for (const Cell& g : gs) out.append(py::make_tuple(pl.cost(g), path_array(pl.path(g))));
        return out;
      },
      py::arg("supergrid"), py::arg("key"), py::arg("halo"), py::arg("start"), py::arg("goals"),
      py::arg("params") = PlannerParams(),
      "One Dijkstra on grid `key` plus `halo` cells of its neighbours (edge penalty relative to the grid)\n"
      "from start (gx, gy); returns [(cost, path), ...] for each goal cell (inf and an empty path if\n"
      "unreachable). Start and goals must lie in the patch.");

  m.def(
      "snap_to_traversable",
      [](const LocalPlanner& pl, const py::handle& cells, int radius) {
        std::vector<std::uint8_t> found;
        const auto snapped = snap_to_traversable(pl, to_cells(cells), radius, &found);
        py::array_t<bool> ok(static_cast<py::ssize_t>(found.size()));
        for (std::size_t k = 0; k < found.size(); ++k) ok.mutable_data()[k] = found[k] != 0;
        return py::make_tuple(path_array(snapped), ok);
      },
      py::arg("planner"), py::arg("cells"), py::arg("radius"),
      "(cells int64 (k, 2), found bool (k,)): each cell moved to the nearest traversable cell of the\n"
      "planner's patch within `radius` cells (a disc; row-major first on ties); left as given where none is");
  m.def(
      "cost_matrix",
      [](LocalPlanner& pl, const py::handle& sources, const py::handle& targets) {
        return owned_array(cost_matrix(pl, to_cells(sources), to_cells(targets)));
      },
      py::arg("planner"), py::arg("sources"), py::arg("targets"),
      "float64 (len(sources), len(targets)): least planner cost from each source to each target (inf if\n"
      "unreachable or outside the patch); one search per source, stopped once every target is final.\n"
      "Leaves the planner's last search as it was.");

  // ---------------------------------------------------------------- route graph
  using I64Array = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;
  using F64Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
  py::class_<RouteGraph>(m, "RouteGraph",
                         "Directed graph over gateways (and area hubs) in compressed-row form: node u's out-edges are\n"
                         "targets[offsets[u]:offsets[u + 1]] with their weights. Searched by astar.")
      .def(py::init([](const I64Array& offsets, const I64Array& targets, const F64Array& weights) {
             auto vec = [](const auto& a) { return std::vector(a.data(), a.data() + a.size()); };
             return RouteGraph(vec(offsets), vec(targets), vec(weights));
           }),
           py::arg("offsets"), py::arg("targets"), py::arg("weights"))
      .def_property_readonly("node_count", &RouteGraph::node_count)
      .def_property_readonly("edge_count", &RouteGraph::edge_count)
      .def(
          "astar",
          [](const RouteGraph& g, const std::vector<std::pair<std::int64_t, double>>& start_edges,
             const std::vector<std::pair<std::int64_t, double>>& goal_edges, double direct, const F64Array& heuristic) {
            const std::vector<double> h(heuristic.data(), heuristic.data() + heuristic.size());
            Route r;
            {
              py::gil_scoped_release release;
              r = g.astar(start_edges, goal_edges, direct, h);
            }
            return py::make_tuple(r.nodes, r.cost, r.expanded);
          },
          py::arg("start_edges"), py::arg("goal_edges"), py::arg("direct"), py::arg("heuristic"),
          "(nodes, cost, expanded): A* from a virtual start linked to each (node, weight) of start_edges to a\n"
          "virtual goal linked from each (node, weight) of goal_edges; `direct` is the start-goal link's cost\n"
          "(inf: none). nodes = the route without the virtual ends ([] when the direct link is best, and\n"
          "cost inf when the goal is unreachable). Queue order (f, g, node): deterministic.")
      .def(
          "distances",
          [](const RouteGraph& g, const std::vector<std::int64_t>& sources, const std::vector<std::int64_t>& targets) {
            DoubleArray out;
            {
              py::gil_scoped_release release;
              out = g.distances(sources, targets);
            }
            return owned_array(std::move(out));
          },
          py::arg("sources"), py::arg("targets"),
          "float64 (len(sources), len(targets)): least cost from each source node to each target node (inf if\n"
          "unreachable); one Dijkstra per source, stopped once every target is settled.");
}

}  // namespace hybridmap::bindings
