// Bindings of the OctoMap reference (DESIGN §4): an octomap::OcTree fed the same scans as the
// hybrid map, read back on its z = 0 slice.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <sstream>
#include <string>

#include "convert.hpp"
#include "hybridmap/OctomapReference.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

std::string path_string(const py::handle& path) {
  return py::module_::import("os").attr("fspath")(path).cast<std::string>();
}

}  // namespace

void register_reference(py::module_& m) {
  py::class_<OctomapReference>(m, "OctomapReference", R"doc(
OctoMap reference map: an ``octomap::OcTree`` at resolution = cell size with the same sensor
model as the hybrid map (hit/miss probabilities, clamping; occupancy threshold = p_occupied).

Scans are inserted with ``insertPointCloud`` (one update per voxel per scan, an end point wins
over a pass-through), sensor origin and end points at z = 0. Voxel key floor(x / res) + 2**15
makes the voxel of the z-layer [0, res) over global cell (gx, gy) coincide with that cell.
)doc")
      .def(py::init<double, const SensorModel&>(), py::arg("resolution") = 0.07, py::arg("model") = SensorModel(),
           "resolution: voxel edge in metres (= the cell size); model: the SensorModel whose probabilities "
           "configure the tree. Raises ValueError naming a bad value.")
      .def_property_readonly("resolution", &OctomapReference::resolution, "voxel edge in metres")
      .def_property_readonly("model", &OctomapReference::model, "the SensorModel that configures the tree")
      .def(
          "insert_scan",
          [](OctomapReference& self, const py::handle& pose, const DoubleVec& ranges, const DoubleVec& angles,
             double max_range) {
            const Pose2D p = to_pose(pose);
            const ScanView scan = to_scan(ranges, angles, max_range);
            py::gil_scoped_release release;
            return self.insert_scan(p, scan);
          },
          py::arg("pose"), py::arg("ranges"), py::arg("angles"), py::arg("max_range"),
          R"doc(
Integrate one planar scan.

pose: sensor pose (x, y, theta) in the world frame. ranges, angles: 1-D arrays of equal length,
angles relative to theta. A range >= max_range is a no-return: free space up to max_range, no
occupied voxel (the voxel holding the ray's end stays untouched, as for every OctoMap ray).
Beams whose range or angle is NaN/inf, or whose range is <= 0, are skipped.
Returns the number of beams inserted.
)doc")
      .def(
          "log_odds", [](const OctomapReference& self, const py::handle& cell) { return self.log_odds(to_cell(cell)); },
          py::arg("cell"), "log-odds of global cell (gx, gy) on the z = 0 slice; exactly 0.0 when unknown")
      .def(
          "state",
          [](const OctomapReference& self, const py::handle& cell) {
            return static_cast<int>(self.state(to_cell(cell)));
          },
          py::arg("cell"), "SensorModel.classify of the cell: 0 unknown, 1 free, 2 occupied, 3 uncertain")
      .def(
          "slice",
          [](const OctomapReference& self, const py::handle& origin, CellIndex width, CellIndex height) {
            const Cell o = to_cell(origin);
            LogOddsArray l;
            {
              py::gil_scoped_release release;
              l = self.slice(o, width, height);
            }
            return patch_array(Patch{o, std::move(l)});
          },
          py::arg("origin"), py::arg("width"), py::arg("height"),
          "float32 array (height, width) of log-odds; element [r, c] is global cell (origin[0] + c, origin[1] + r) "
          "(rows = y); unknown cells are exactly 0.0. A copy.")
      .def(
          "states",
          [](const OctomapReference& self, const py::handle& origin, CellIndex width, CellIndex height) {
            const Cell o = to_cell(origin);
            StateArray s;
            {
              py::gil_scoped_release release;
              s = self.states(o, width, height);
            }
            py::array_t<std::uint8_t> out({static_cast<py::ssize_t>(s.rows()), static_cast<py::ssize_t>(s.cols())});
            if (s.size() > 0) std::memcpy(out.mutable_data(), s.data(), static_cast<std::size_t>(s.size()));
            return out;
          },
          py::arg("origin"), py::arg("width"), py::arg("height"),
          "uint8 array (height, width) of SensorModel.classify states (0 unknown, 1 free, 2 occupied, 3 uncertain)")
      .def(
          "bounds",
          [](const OctomapReference& self) -> py::object {
            Cell lo, hi;
            if (!self.bounds(lo, hi)) return py::none();
            return py::make_tuple(py::make_tuple(lo.x, lo.y), py::make_tuple(hi.x, hi.y));
          },
          "inclusive cell bounds ((gx_min, gy_min), (gx_max, gy_max)) of all voxels, or None when empty")
      .def("memory_bytes", &OctomapReference::memory_bytes,
           "OctoMap's estimate of the tree's memory (OcTree::memoryUsage)")
      .def("leaf_count", &OctomapReference::leaf_count, "number of leaf voxels")
      .def("node_count", &OctomapReference::node_count, "number of nodes, inner ones included")
      .def(
          "write_bt", [](const OctomapReference& self, const py::handle& path) { self.write_bt(path_string(path)); },
          py::arg("path"),
          "Write the maximum-likelihood tree as an OctoMap .bt file (for octovis); the tree is unchanged. "
          "Raises RuntimeError naming the path if it cannot be written.")
      .def(
          "write_ot", [](const OctomapReference& self, const py::handle& path) { self.write_ot(path_string(path)); },
          py::arg("path"), "Write the full tree with log-odds as an OctoMap .ot file.")
      .def("clear", &OctomapReference::clear, "forget every scan")
      .def("__repr__", [](const OctomapReference& self) {
        std::ostringstream os;
        os << "OctomapReference(resolution=" << self.resolution() << ", leaves=" << self.leaf_count() << ")";
        return os.str();
      });
}

}  // namespace hybridmap::bindings
