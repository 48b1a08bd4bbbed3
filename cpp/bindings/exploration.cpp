// Bindings of local exploration: frontier extraction (paper §II-E) and VFH+ (Ulrich & Borenstein 1998).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <sstream>
#include <string>

#include "convert.hpp"
#include "hybridmap/Frontier.hpp"
#include "hybridmap/SensorModel.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Vfh.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

using PatchArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// A read-only Eigen view of a C-contiguous float32 array (no copy).
Eigen::Map<const LogOddsArray> view_of(const PatchArray& a) {
  if (a.ndim() != 2) throw InvalidArgument("patch must be a 2-D array; got " + std::to_string(a.ndim()) + "-D");
  return Eigen::Map<const LogOddsArray>(a.data(), a.shape(0), a.shape(1));
}

Rect to_region(const py::object& region, const PatchArray& a) {
  if (region.is_none()) return Rect{0, 0, a.shape(1), a.shape(0)};
  auto seq = region.cast<py::sequence>();
  if (seq.size() != 4) {
    throw InvalidArgument("region has " + std::to_string(seq.size()) +
                          " values; accepted: (x0, y0, width, height) in patch columns/rows, or None");
  }
  return Rect{seq[0].cast<CellIndex>(), seq[1].cast<CellIndex>(), seq[2].cast<CellIndex>(), seq[3].cast<CellIndex>()};
}

/// Cells as an (n, 2) int64 array of global (x, y).
py::array_t<std::int64_t> cell_array(const std::vector<Cell>& cells) {
  py::array_t<std::int64_t> out({static_cast<py::ssize_t>(cells.size()), static_cast<py::ssize_t>(2)});
  auto v = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < cells.size(); ++i) {
    v(static_cast<py::ssize_t>(i), 0) = cells[i].x;
    v(static_cast<py::ssize_t>(i), 1) = cells[i].y;
  }
  return out;
}

FrontierParams make_frontier_params(int min_size, int k, int kmeans_iterations) {
  FrontierParams p;
  p.min_size = min_size;
  p.k = k;
  p.kmeans_iterations = kmeans_iterations;
  p.validate();
  return p;
}

std::pair<double, double> to_target(const py::handle& h) {
  auto seq = h.cast<py::sequence>();
  if (seq.size() != 2) throw InvalidArgument("target has " + std::to_string(seq.size()) + " values; accepted: (x, y)");
  return {seq[0].cast<double>(), seq[1].cast<double>()};
}

template <class T>
py::array_t<T> vector_array(const std::vector<T>& v) {
  py::array_t<T> out(static_cast<py::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), out.mutable_data());
  return out;
}

constexpr const char* kExtractDoc = R"doc(
Frontiers of a region of a log-odds patch (paper §II-E).

A frontier cell is a free cell (probability < p_free) inside `region` with at least one unknown
(log-odds exactly 0) 8-neighbour. Neighbours outside the region are read from the patch (its halo);
neighbours outside the patch count as NOT unknown, so give the patch a one-cell halo to see unknown
cells beyond the region's edge. Frontier cells are grouped 8-connected, groups smaller than
`min_size` are dropped, and each group gets min(k, size) K-means representatives snapped to its
cells (deterministic).

Args:
    patch: 2-D float32 array of log-odds, patch[row, col] = global cell (origin + (col, row));
        read without a copy when float32 and C-contiguous.
    origin: global cell (gx, gy) of patch[0, 0].
    region: (x0, y0, width, height) in patch columns/rows, or None for the whole patch.
    min_size, k, kmeans_iterations: see FrontierParams (or pass params=FrontierParams(...)).
    model: the SensorModel that classifies cells; a cell is free when its probability is below
        model.p_free.

Returns:
    list of FrontierGroup ordered by their first cell in row-major order.
)doc";

}  // namespace

void register_exploration(py::module_& m) {
  // ---------------------------------------------------------------- frontiers
  py::class_<FrontierParams>(m, "FrontierParams", "Parameters of frontier extraction (validated on construction).")
      .def(py::init(&make_frontier_params), py::arg("min_size") = 3, py::arg("k") = 1,
           py::arg("kmeans_iterations") = 20)
      .def_readwrite("min_size", &FrontierParams::min_size, "groups with fewer cells are dropped (>= 1)")
      .def_readwrite("k", &FrontierParams::k, "representatives per group (>= 1); a group gets min(k, size)")
      .def_readwrite("kmeans_iterations", &FrontierParams::kmeans_iterations, "Lloyd iterations bound (>= 0)")
      .def("validate", &FrontierParams::validate, "Raises ValueError naming the first bad field.")
      .def("__repr__", [](const FrontierParams& p) {
        std::ostringstream os;
        os << "FrontierParams(min_size=" << p.min_size << ", k=" << p.k << ", kmeans_iterations=" << p.kmeans_iterations
           << ")";
        return os.str();
      });

  py::class_<FrontierGroup>(m, "FrontierGroup", "One frontier: a maximal 8-connected set of frontier cells.")
      .def_property_readonly(
          "cells", [](const FrontierGroup& g) { return cell_array(g.cells); },
          "(n, 2) int64 array of global cells (gx, gy), row-major order (by y, then x)")
      .def_property_readonly(
          "representatives", [](const FrontierGroup& g) { return cell_array(g.representatives); },
          "(m, 2) int64 array of distinct global cells (m <= k): K-means centres snapped to the group")
      .def_property_readonly(
          "mean", [](const FrontierGroup& g) { return py::make_tuple(g.mean_x, g.mean_y); },
          "mean (x, y) of the cells' global indices; world point = (mean + 0.5) * cell_size")
      .def_property_readonly("size", &FrontierGroup::size, "number of cells")
      .def("__len__", &FrontierGroup::size)
      .def("__repr__", [](const FrontierGroup& g) {
        std::ostringstream os;
        os << "FrontierGroup(size=" << g.size() << ", representatives=" << g.representatives.size() << ", mean=("
           << g.mean_x << ", " << g.mean_y << "))";
        return os.str();
      });

  m.def(
      "frontier_mask",
      [](const PatchArray& patch, const py::object& region, const SensorModel& model) {
        const auto data = view_of(patch);
        const StateArray mask = frontier_mask(data, model, to_region(region, patch));
        py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(mask.rows()), static_cast<py::ssize_t>(mask.cols())});
        if (mask.size() > 0) std::copy(mask.data(), mask.data() + mask.size(), out.mutable_data());
        return out;
      },
      py::arg("patch"), py::arg("region") = py::none(), py::arg("model") = SensorModel(),
      "uint8 mask (region height x width) of frontier cells: 1 where a free cell of the region touches an\n"
      "unknown 8-neighbour inside the patch. See extract_frontiers.");

  m.def(
      "extract_frontiers",
      [](const PatchArray& patch, const py::handle& origin, const py::object& region, const FrontierParams& params,
         const SensorModel& model) {
        const auto data = view_of(patch);
        return extract_frontiers(data, to_cell(origin), model, to_region(region, patch), params);
      },
      py::arg("patch"), py::arg("origin"), py::arg("region"), py::arg("params"), py::arg("model") = SensorModel(),
      kExtractDoc);
  m.def(
      "extract_frontiers",
      [](const PatchArray& patch, const py::handle& origin, const py::object& region, int min_size, int k,
         const SensorModel& model, int kmeans_iterations) {
        const auto data = view_of(patch);
        return extract_frontiers(data, to_cell(origin), model, to_region(region, patch),
                                 make_frontier_params(min_size, k, kmeans_iterations));
      },
      py::arg("patch"), py::arg("origin") = py::make_tuple(0, 0), py::arg("region") = py::none(),
      py::arg("min_size") = 3, py::arg("k") = 1, py::arg("model") = SensorModel(), py::arg("kmeans_iterations") = 20,
      kExtractDoc);

  m.def(
      "extract_grid_frontiers",
      [](const SuperGrid& sg, const py::handle& key, const FrontierParams& params) {
        return extract_grid_frontiers(sg, to_key(key), params);
      },
      py::arg("supergrid"), py::arg("key"), py::arg("params"),
      "Frontiers of grid `key` of a SuperGrid (the paper's current grid), reading a one-cell halo of its\n"
      "neighbours (absent grids read unknown), with the super grid's sensor model.");
  m.def(
      "extract_grid_frontiers",
      [](const SuperGrid& sg, const py::handle& key, int min_size, int k, int kmeans_iterations) {
        return extract_grid_frontiers(sg, to_key(key), make_frontier_params(min_size, k, kmeans_iterations));
      },
      py::arg("supergrid"), py::arg("key"), py::arg("min_size") = 3, py::arg("k") = 1,
      py::arg("kmeans_iterations") = 20,
      "Frontiers of grid `key` of a SuperGrid (the paper's current grid), reading a one-cell halo of its\n"
      "neighbours (absent grids read unknown), with the super grid's sensor model.");

  // ---------------------------------------------------------------- VFH+
  const VfhParams d;
  py::class_<VfhParams>(m, "VfhParams",
                        "Parameters of VFH+ (Ulrich & Borenstein 1998); metres, radians, seconds. Validated when a\n"
                        "VfhPlus is built (or by validate()).")
      .def(py::init([](double robot_radius, double safety_distance, double window_radius, double sector_deg, double a,
                       double tau_low, double tau_high, int wide_valley_sectors, double mu1, double mu2, double mu3,
                       double v_max, double w_max, double turn_gain, double turn_in_place_angle, double min_turn_radius,
                       double density_max, double slow_distance, double arrival_distance, bool ignore_beyond_target,
                       bool remember_unseen, bool follow_clear_segment, double narrow_speed, double segment_deviation,
                       double segment_hold, double segment_take, double crawl_speed, double via_radius,
                       double escape_distance, int escape_after) {
             VfhParams p;
             p.robot_radius = robot_radius;
             p.safety_distance = safety_distance;
             p.window_radius = window_radius;
             p.sector_deg = sector_deg;
             p.a = a;
             p.tau_low = tau_low;
             p.tau_high = tau_high;
             p.wide_valley_sectors = wide_valley_sectors;
             p.mu1 = mu1;
             p.mu2 = mu2;
             p.mu3 = mu3;
             p.v_max = v_max;
             p.w_max = w_max;
             p.turn_gain = turn_gain;
             p.turn_in_place_angle = turn_in_place_angle;
             p.min_turn_radius = min_turn_radius;
             p.density_max = density_max;
             p.slow_distance = slow_distance;
             p.arrival_distance = arrival_distance;
             p.ignore_beyond_target = ignore_beyond_target;
             p.remember_unseen = remember_unseen;
             p.follow_clear_segment = follow_clear_segment;
             p.narrow_speed = narrow_speed;
             p.segment_deviation = segment_deviation;
             p.segment_hold = segment_hold;
             p.segment_take = segment_take;
             p.crawl_speed = crawl_speed;
             p.via_radius = via_radius;
             p.escape_distance = escape_distance;
             p.escape_after = escape_after;
             p.validate();
             return p;
           }),
           py::kw_only(), py::arg("robot_radius") = d.robot_radius, py::arg("safety_distance") = d.safety_distance,
           py::arg("window_radius") = d.window_radius, py::arg("sector_deg") = d.sector_deg, py::arg("a") = d.a,
           py::arg("tau_low") = d.tau_low, py::arg("tau_high") = d.tau_high,
           py::arg("wide_valley_sectors") = d.wide_valley_sectors, py::arg("mu1") = d.mu1, py::arg("mu2") = d.mu2,
           py::arg("mu3") = d.mu3, py::arg("v_max") = d.v_max, py::arg("w_max") = d.w_max,
           py::arg("turn_gain") = d.turn_gain, py::arg("turn_in_place_angle") = d.turn_in_place_angle,
           py::arg("min_turn_radius") = d.min_turn_radius, py::arg("density_max") = d.density_max,
           py::arg("slow_distance") = d.slow_distance, py::arg("arrival_distance") = d.arrival_distance,
           py::arg("ignore_beyond_target") = d.ignore_beyond_target, py::arg("remember_unseen") = d.remember_unseen,
           py::arg("follow_clear_segment") = d.follow_clear_segment, py::arg("narrow_speed") = d.narrow_speed,
           py::arg("segment_deviation") = d.segment_deviation, py::arg("segment_hold") = d.segment_hold,
           py::arg("segment_take") = d.segment_take, py::arg("crawl_speed") = d.crawl_speed,
           py::arg("via_radius") = d.via_radius, py::arg("escape_distance") = d.escape_distance,
           py::arg("escape_after") = d.escape_after)
      .def_readwrite("robot_radius", &VfhParams::robot_radius, "robot radius r_r (m)")
      .def_readwrite("safety_distance", &VfhParams::safety_distance, "d_s; obstacles enlarged by r_r + d_s (m)")
      .def_readwrite("window_radius", &VfhParams::window_radius, "active region radius d_max (m)")
      .def_readwrite("sector_deg", &VfhParams::sector_deg, "histogram resolution alpha (deg, divides 360)")
      .def_readwrite("a", &VfhParams::a, "magnitude a - b d^2 at d = 0; b = (a - 1) / d_max^2 (a >= 1)")
      .def_property_readonly("b", &VfhParams::b, "b = (a - 1) / window_radius^2")
      .def_readwrite("tau_low", &VfhParams::tau_low, "binary hysteresis: free below this")
      .def_readwrite("tau_high", &VfhParams::tau_high, "binary hysteresis: blocked above this")
      .def_readwrite("wide_valley_sectors", &VfhParams::wide_valley_sectors, "s_max (sectors)")
      .def_readwrite("mu1", &VfhParams::mu1, "cost weight of the target direction (mu1 > mu2 + mu3)")
      .def_readwrite("mu2", &VfhParams::mu2, "cost weight of the current heading")
      .def_readwrite("mu3", &VfhParams::mu3, "cost weight of the previous direction")
      .def_readwrite("v_max", &VfhParams::v_max, "speed limit (m/s)")
      .def_readwrite("w_max", &VfhParams::w_max, "turn-rate limit (rad/s)")
      .def_readwrite("turn_gain", &VfhParams::turn_gain, "w = turn_gain * heading error (1/s)")
      .def_readwrite("turn_in_place_angle", &VfhParams::turn_in_place_angle, "v = 0 above this heading error (rad)")
      .def_readwrite("min_turn_radius", &VfhParams::min_turn_radius,
                     "smallest turning radius for the mask (m); 0 = turns in place")
      .def_readwrite("density_max", &VfhParams::density_max, "h_m: heading-sector density at which v = 0")
      .def_readwrite("slow_distance", &VfhParams::slow_distance, "slow-down distance for obstacles straight ahead (m)")
      .def_readwrite("arrival_distance", &VfhParams::arrival_distance, "slow-down distance near the target (m)")
      .def_readwrite("ignore_beyond_target", &VfhParams::ignore_beyond_target,
                     "ignore points farther than target distance + r_r + d_s in the histograms")
      .def_readwrite("remember_unseen", &VfhParams::remember_unseen,
                     "remember scan points (within the window) while they are outside the field of view")
      .def_readwrite("follow_clear_segment", &VfhParams::follow_clear_segment,
                     "follow the segment to a target in view that keeps r_r + d_s from every scan point, even "
                     "where the histogram blocks its direction")
      .def_readwrite("narrow_speed", &VfhParams::narrow_speed, "speed cap on such a segment (m/s)")
      .def_readwrite("segment_deviation", &VfhParams::segment_deviation,
                     "follow a clear segment only when the best opening is farther than this from the target (rad)")
      .def_readwrite("segment_take", &VfhParams::segment_take,
                     "crawling: a segment is taken when it keeps r_r + segment_take * d_s (in [0, 1])")
      .def_readwrite("via_radius", &VfhParams::via_radius,
                     "narrow passages: two-segment ways through a via point within this distance (m; 0 = off)")
      .def_readwrite("escape_after", &VfhParams::escape_after,
                     "the escape starts after this many consecutive steps without an opening or clear segment")
      .def_readwrite("near_miss", &VfhParams::near_miss,
                     "m: a segment failing the crawl check by less than this is reported (VfhCommand.near_miss)")
      .def_readwrite("escape_distance", &VfhParams::escape_distance,
                     "wedged (no opening, no clear segment): follow a crawl-checked segment of this length in\n"
                     "the least-cost direction, getting no nearer to any point than the robot is (m; 0 = off)")
      .def_readwrite("crawl_speed", &VfhParams::crawl_speed, "speed cap (m/s) on a segment tighter than r_r + d_s")
      .def_readwrite("segment_hold", &VfhParams::segment_hold,
                     "hysteresis: a followed segment is kept while it keeps r_r + segment_hold * d_s (in [0, 1])")
      .def("validate", &VfhParams::validate, "Raises ValueError naming the first bad field.");

  py::class_<VfhCommand>(m, "VfhCommand", "Output of one VFH+ step.")
      .def_readonly("v", &VfhCommand::v, "forward speed (m/s), in [0, v_max]")
      .def_readonly("w", &VfhCommand::w, "turn rate (rad/s), in [-w_max, w_max]; positive = left")
      .def_readonly("blocked", &VfhCommand::blocked,
                    "no opening and no escape: v = 0 and turning toward the target side")
      .def_readonly("escaping", &VfhCommand::escaping,
                    "no opening, but an escape segment (VfhParams.escape_distance) is followed")
      .def_readonly("shut", &VfhCommand::shut, "the way to the target was shut in the histogram")
      .def_readonly("near_miss", &VfhCommand::near_miss,
                    "a segment failed the crawl check by less than VfhParams.near_miss, and none was clear")
      .def_readonly("direction", &VfhCommand::direction,
                    "chosen steering direction (world, rad, (-pi, pi]); the target direction when blocked")
      .def_readonly("obstacle_distance", &VfhCommand::obstacle_distance, "nearest scan point (m), inf if none")
      .def("__repr__", [](const VfhCommand& c) {
        std::ostringstream os;
        os << "VfhCommand(v=" << c.v << ", w=" << c.w << ", blocked=" << (c.blocked ? "True" : "False")
           << ", direction=" << c.direction << ", obstacle_distance=" << c.obstacle_distance << ")";
        return os.str();
      });

  py::class_<VfhPlus>(m, "VfhPlus",
                      "VFH+ obstacle avoidance driven by a laser scan, with state (previous binary histogram,\n"
                      "direction, speed, and obstacle points remembered while outside the field of view).\n"
                      "Histograms are in world-fixed sectors; the robot never drives backwards.")
      .def(py::init<const VfhParams&>(), py::arg("params") = VfhParams())
      .def(
          "compute",
          [](VfhPlus& self, const py::handle& pose, const DoubleVec& ranges, const DoubleVec& angles, double max_range,
             const py::handle& target) {
            const auto t = to_target(target);
            return self.compute(to_pose(pose), to_scan(ranges, angles, max_range), t.first, t.second);
          },
          py::arg("pose"), py::arg("ranges"), py::arg("angles"), py::arg("max_range"), py::arg("target"),
          "One VFH+ step.\n\n"
          "Args:\n"
          "    pose: (x, y, theta) or an object with x, y, theta (world frame; laser at the robot centre).\n"
          "    ranges, angles: 1-D float64 arrays (no copy when float64 contiguous); angles relative to the\n"
          "        heading. Beams >= max_range, NaN, inf or <= 0 are no obstacle.\n"
          "    max_range: laser range (m), > 0.\n"
          "    target: (x, y) in the world frame.\n\n"
          "Returns:\n"
          "    VfhCommand(v, w, blocked, direction, obstacle_distance).")
      .def("reset", &VfhPlus::reset, "Forgets the previous binary histogram, direction, speed and remembered points.")
      .def_property_readonly("memory_size", &VfhPlus::memory_size, "number of remembered obstacle points")
      .def_property_readonly("params", &VfhPlus::params)
      .def_property_readonly("sectors", &VfhPlus::sectors, "number of sectors (360 / sector_deg)")
      .def("sector_angle", &VfhPlus::sector_angle, py::arg("k"), "world angle of the centre of sector k")
      .def("sector_of", &VfhPlus::sector_of, py::arg("angle"), "sector containing a world angle")
      .def_property_readonly(
          "primary_histogram", [](const VfhPlus& v) { return vector_array(v.primary_histogram()); },
          "float64 array (sectors,) of the last step's primary polar histogram")
      .def_property_readonly(
          "binary_histogram", [](const VfhPlus& v) { return vector_array(v.binary_histogram()); },
          "uint8 array (sectors,): 1 = blocked")
      .def_property_readonly(
          "masked_histogram", [](const VfhPlus& v) { return vector_array(v.masked_histogram()); },
          "uint8 array (sectors,): 1 = blocked or beyond the turning limits");
}

}  // namespace hybridmap::bindings
