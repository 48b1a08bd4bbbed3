// Bindings of the mapping core: sensor model, occupancy grids, super grid, window, dense grid.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "convert.hpp"
#include "hybridmap/DenseGrid.hpp"
#include "hybridmap/OccupancyGrid.hpp"
#include "hybridmap/SensorModel.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Window.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

InvalidBeams policy_of(bool drop_invalid) { return drop_invalid ? InvalidBeams::Drop : InvalidBeams::Reject; }

/// A zero-copy numpy view of a grid's cells that keeps the owning object alive.
py::array_t<float> grid_view(OccupancyGrid& g, py::handle owner) {
  const py::ssize_t n = g.size();
  return py::array_t<float>(
      {n, n}, {n * static_cast<py::ssize_t>(sizeof(float)), static_cast<py::ssize_t>(sizeof(float))}, g.data(), owner);
}

py::tuple key_tuple(GridKey k) { return py::make_tuple(k.ix, k.iy); }
py::tuple cell_tuple(Cell c) { return py::make_tuple(c.x, c.y); }

}  // namespace

void register_grid(py::module_& m) {
  py::class_<SensorModel>(m, "SensorModel",
                          "Inverse sensor model: probabilities in, log-odds stored, clamped (OctoMap's defaults).")
      .def(py::init<double, double, double, double, double, double, double>(), py::arg("p_hit") = 0.7,
           py::arg("p_miss") = 0.4, py::arg("p_min") = 0.12, py::arg("p_max") = 0.97, py::arg("p_free") = 0.45,
           py::arg("p_occupied") = 0.55, py::arg("hit_depth") = 0.0)
      .def_property_readonly("hit", &SensorModel::hit, "log-odds added by a hit")
      .def_property_readonly("miss", &SensorModel::miss, "log-odds added by a pass-through")
      .def_property_readonly("clamp_min", &SensorModel::clamp_min)
      .def_property_readonly("clamp_max", &SensorModel::clamp_max)
      .def_property_readonly("free_threshold", &SensorModel::free_threshold, "log-odds below which a cell is free")
      .def_property_readonly("occupied_threshold", &SensorModel::occupied_threshold,
                             "log-odds above which a cell is occupied")
      .def_property_readonly("p_hit", &SensorModel::p_hit)
      .def_property_readonly("p_miss", &SensorModel::p_miss)
      .def_property_readonly("p_min", &SensorModel::p_min)
      .def_property_readonly("p_max", &SensorModel::p_max)
      .def_property_readonly("p_free", &SensorModel::p_free)
      .def_property_readonly("p_occupied", &SensorModel::p_occupied)
      .def_property_readonly("hit_depth", &SensorModel::hit_depth,
                             "metres beyond a beam's end point where its hit is credited")
      .def("apply", &SensorModel::apply, py::arg("stored"), py::arg("update"), "stored + update, clamped")
      .def(
          "classify", [](const SensorModel& s, float l) { return static_cast<int>(s.classify(l)); },
          py::arg("log_odds"), "0 unknown, 1 free, 2 occupied, 3 uncertain")
      .def_static("logit", &SensorModel::logit)
      .def_static("probability", &SensorModel::probability);

  py::class_<SuperGrid>(m, "SuperGrid",
                        "Fixed-size occupancy grids in a hash map, created on first write, seen as one global grid.")
      .def(py::init<int, double, SensorModel>(), py::arg("grid_cells") = 49, py::arg("cell_size") = 0.07,
           py::arg("model") = SensorModel())
      .def_property_readonly("grid_cells", &SuperGrid::grid_cells)
      .def_property_readonly("cell_size", &SuperGrid::cell_size)
      .def_property_readonly("model", &SuperGrid::model)
      .def(
          "world_to_cell", [](const SuperGrid& s, double x, double y) { return cell_tuple(s.world_to_cell(x, y)); },
          py::arg("x"), py::arg("y"), "global cell (floor(x / cell), floor(y / cell))")
      .def(
          "cell_center",
          [](const SuperGrid& s, const py::handle& c) {
            double x, y;
            s.cell_center(to_cell(c), x, y);
            return py::make_tuple(x, y);
          },
          py::arg("cell"))
      .def(
          "key_of", [](const SuperGrid& s, const py::handle& c) { return key_tuple(s.key_of(to_cell(c))); },
          py::arg("cell"), "grid key (floor(gx / N), floor(gy / N)) of a global cell")
      .def(
          "key_of_world", [](const SuperGrid& s, double x, double y) { return key_tuple(s.key_of_world(x, y)); },
          py::arg("x"), py::arg("y"))
      .def(
          "local_of", [](const SuperGrid& s, const py::handle& c) { return cell_tuple(s.local_of(to_cell(c))); },
          py::arg("cell"))
      .def(
          "grid_origin", [](const SuperGrid& s, const py::handle& k) { return cell_tuple(s.grid_origin(to_key(k))); },
          py::arg("key"), "global cell of a grid's local (0, 0)")
      .def(
          "get", [](const SuperGrid& s, const py::handle& c) { return s.get(to_cell(c)); }, py::arg("cell"),
          "log-odds of a cell; 0 where no grid exists (never allocates)")
      .def(
          "state", [](const SuperGrid& s, const py::handle& c) { return static_cast<int>(s.state(to_cell(c))); },
          py::arg("cell"))
      .def(
          "set", [](SuperGrid& s, const py::handle& c, float v) { s.set(to_cell(c), v); }, py::arg("cell"),
          py::arg("value"))
      .def(
          "update", [](SuperGrid& s, const py::handle& c, float d) { s.update(to_cell(c), d); }, py::arg("cell"),
          py::arg("delta"), "add a log-odds update with clamping")
      .def(
          "has_grid", [](const SuperGrid& s, const py::handle& k) { return s.has_grid(to_key(k)); }, py::arg("key"))
      .def(
          "keys",
          [](const SuperGrid& s) {
            py::list out;
            for (const auto& k : s.keys()) out.append(key_tuple(k));
            return out;
          },
          "keys of all allocated grids, sorted")
      .def_property_readonly("grid_count", &SuperGrid::grid_count)
      .def("__len__", &SuperGrid::grid_count)
      .def(
          "grid_array",
          [](py::object self, const py::handle& k, bool create) {
            SuperGrid& s = self.cast<SuperGrid&>();
            GridKey key = to_key(k);
            OccupancyGrid* g = create ? &s.grid(key) : s.find(key);
            if (!g) {
              throw py::key_error("no grid at key (" + std::to_string(key.ix) + ", " + std::to_string(key.iy) + ")");
            }
            return grid_view(*g, self);
          },
          py::arg("key"), py::arg("create") = false,
          "zero-copy N x N float32 view (rows = local y) of one grid's log-odds; writes go to the map")
      .def(
          "add_block",
          [](SuperGrid& s, const py::handle& origin, const FloatArray2& block) {
            if (block.ndim() != 2) throw InvalidArgument("block must be a 2-D array");
            s.add_block(to_cell(origin), block.data(), block.shape(1), block.shape(0), block.shape(1));
          },
          py::arg("origin"), py::arg("block"), "add a dense block of log-odds updates with clamping")
      .def(
          "patch",
          [](const SuperGrid& s, const py::handle& origin, CellIndex w, CellIndex h) {
            return patch_array(s.patch(to_cell(origin), w, h));
          },
          py::arg("origin"), py::arg("width"), py::arg("height"),
          "dense copy of a rectangle: element [r, c] is cell origin + (c, r); absent grids read 0")
      .def(
          "grid_patch",
          [](const SuperGrid& s, const py::handle& k, int halo) {
            Patch p = s.grid_patch(to_key(k), halo);
            return py::make_tuple(patch_array(p), cell_tuple(p.origin));
          },
          py::arg("key"), py::arg("halo"), "(array, origin) of a grid plus a halo of neighbour cells")
      .def(
          "bounding_box",
          [](const SuperGrid& s) -> py::object {
            Cell lo, hi;
            if (!s.bounding_box(lo, hi)) return py::none();
            return py::make_tuple(cell_tuple(lo), cell_tuple(hi));
          },
          "((min_x, min_y), (max_x, max_y)) inclusive cell bounds of all grids, or None")
      .def(
          "export_dense",
          [](const SuperGrid& s) {
            Patch p = s.export_dense();
            return py::make_tuple(patch_array(p), cell_tuple(p.origin));
          },
          "(array, origin cell) over the bounding box of all grids")
      .def("memory_bytes", &SuperGrid::memory_bytes)
      .def("clear", &SuperGrid::clear);

  py::class_<Window>(m, "Window", "Robot-centred window: one scan integrated, then added onto the super grid.")
      .def(py::init<int, double, SensorModel>(), py::arg("side"), py::arg("cell_size") = 0.07,
           py::arg("model") = SensorModel())
      .def_static("min_side", &Window::min_side, py::arg("max_range"), py::arg("cell_size"))
      .def(
          "integrate",
          [](Window& w, const py::handle& pose, const DoubleVec& ranges, const DoubleVec& angles, double max_range,
             bool drop_invalid) {
            return w.integrate(to_pose(pose), to_scan(ranges, angles, max_range), policy_of(drop_invalid));
          },
          py::arg("pose"), py::arg("ranges"), py::arg("angles"), py::arg("max_range"), py::arg("drop_invalid") = false,
          "integrate one scan (sensor pose, ranges, beam angles relative to the heading); returns beams used")
      .def("transfer", &Window::transfer, py::arg("map"), "add the last scan onto the super grid")
      .def(
          "insert",
          [](Window& w, SuperGrid& map, const py::handle& pose, const DoubleVec& ranges, const DoubleVec& angles,
             double max_range, bool drop_invalid) {
            std::size_t used = w.integrate(to_pose(pose), to_scan(ranges, angles, max_range), policy_of(drop_invalid));
            w.transfer(map);
            return used;
          },
          py::arg("map"), py::arg("pose"), py::arg("ranges"), py::arg("angles"), py::arg("max_range"),
          py::arg("drop_invalid") = false, "integrate and transfer in one call")
      .def_property_readonly("side", &Window::side)
      .def_property_readonly("origin", [](const Window& w) { return cell_tuple(w.origin()); })
      .def(
          "marks",
          [](py::object self) {
            Window& w = self.cast<Window&>();
            const py::ssize_t n = w.side();
            return py::array_t<std::uint8_t>({n, n}, {n, static_cast<py::ssize_t>(1)}, w.marks(), self);
          },
          "zero-copy view of the last scan's marks: 0 untouched, 1 pass-through (miss), 2 or 3 hit");

  py::class_<DenseGrid>(m, "DenseGrid", "Global-grid baseline: one dense grid grown over what is observed.")
      .def(py::init<double, SensorModel, int>(), py::arg("cell_size") = 0.07, py::arg("model") = SensorModel(),
           py::arg("growth_cells") = 64)
      .def(
          "integrate",
          [](DenseGrid& g, const py::handle& pose, const DoubleVec& ranges, const DoubleVec& angles, double max_range,
             bool drop_invalid) {
            return g.integrate(to_pose(pose), to_scan(ranges, angles, max_range), policy_of(drop_invalid));
          },
          py::arg("pose"), py::arg("ranges"), py::arg("angles"), py::arg("max_range"), py::arg("drop_invalid") = false)
      .def_property_readonly("cell_size", &DenseGrid::cell_size)
      .def_property_readonly("model", &DenseGrid::model)
      .def_property_readonly("origin", [](const DenseGrid& g) { return cell_tuple(g.origin()); })
      .def_property_readonly("width", &DenseGrid::width)
      .def_property_readonly("height", &DenseGrid::height)
      .def(
          "get", [](const DenseGrid& g, const py::handle& c) { return g.get(to_cell(c)); }, py::arg("cell"))
      .def("world_to_cell", [](const DenseGrid& g, double x, double y) { return cell_tuple(g.world_to_cell(x, y)); })
      .def(
          "array",
          [](py::object self) {
            DenseGrid& g = self.cast<DenseGrid&>();
            return py::array_t<float>({static_cast<py::ssize_t>(g.height()), static_cast<py::ssize_t>(g.width())},
                                      {static_cast<py::ssize_t>(g.width() * 4), static_cast<py::ssize_t>(4)}, g.data(),
                                      self);
          },
          "zero-copy view of the whole grid (rows = y); invalidated when the grid grows")
      .def(
          "patch",
          [](const DenseGrid& g, const py::handle& origin, CellIndex w, CellIndex h) {
            return patch_array(g.patch(to_cell(origin), w, h));
          },
          py::arg("origin"), py::arg("width"), py::arg("height"))
      .def("memory_bytes", &DenseGrid::memory_bytes);
}

}  // namespace hybridmap::bindings
