// Bindings of the simulated world and laser (DESIGN §3, "Laser simulator"): WorldRaster, LaserSimulator.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <string>

#include "convert.hpp"
#include "hybridmap/LaserSimulator.hpp"
#include "hybridmap/WorldRaster.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

// A read-only numpy view of a row-major H x W buffer owned by `owner`.
template <class T>
py::array readonly_view(const T* data, std::int64_t rows, std::int64_t cols, py::handle owner) {
  py::array_t<T> a(
      {static_cast<py::ssize_t>(rows), static_cast<py::ssize_t>(cols)},
      {static_cast<py::ssize_t>(cols * static_cast<std::int64_t>(sizeof(T))), static_cast<py::ssize_t>(sizeof(T))},
      data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return std::move(a);
}

// A numpy array that takes ownership of a StateArray (no copy).
py::array own_mask(StateArray&& m) {
  auto* heap = new StateArray(std::move(m));
  py::capsule free_when_done(heap, [](void* p) { delete static_cast<StateArray*>(p); });
  return py::array_t<std::uint8_t>({static_cast<py::ssize_t>(heap->rows()), static_cast<py::ssize_t>(heap->cols())},
                                   {static_cast<py::ssize_t>(heap->cols()), static_cast<py::ssize_t>(1)}, heap->data(),
                                   free_when_done);
}

// A binding of a const WorldRaster method that returns a mask: the method runs without the GIL
// and numpy takes the mask over.
template <class... Args>
auto released_mask(StateArray (WorldRaster::*method)(Args...) const) {
  return [method](const WorldRaster& w, Args... args) {
    StateArray mask;
    {
      py::gil_scoped_release release;
      mask = (w.*method)(args...);
    }
    return own_mask(std::move(mask));
  };
}

StateArray to_occupancy(const py::array& a) {
  if (a.ndim() != 2) {
    throw InvalidArgument("occupancy with " + std::to_string(a.ndim()) +
                          " dimensions is invalid; accepted: a 2-D array (rows = y, bottom row first)");
  }
  const py::dtype dt = a.dtype();
  if (!(dt.kind() == 'b' || (dt.kind() == 'u' && dt.itemsize() == 1))) {
    throw InvalidArgument("occupancy dtype " + std::string(py::str(dt)) + " is invalid; accepted: uint8 or bool");
  }
  const auto c = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(a);
  StateArray occ(c.shape(0), c.shape(1));
  if (occ.size() > 0) std::memcpy(occ.data(), c.data(), static_cast<std::size_t>(occ.size()));
  return occ;
}

}  // namespace

void register_sensing(py::module_& m) {
  py::class_<WorldRaster>(m, "WorldRaster", R"doc(
Binary world raster with a solid border, as Stage reads a bitmap.

``occupancy[py, px]`` nonzero means pixel (px, py) is an obstacle; row 0 is the bottom (lowest y).
Pixel (px, py) covers [x0 + px*res_x, x0 + (px+1)*res_x) x [y0 + py*res_y, y0 + (py+1)*res_y);
pixels may be anisotropic (a bitmap stretched to the world size). Everything outside is occupied.
Immutable.
)doc")
      .def(py::init([](const py::array& occupancy, double res_x, double res_y, double x0, double y0) {
             return WorldRaster(to_occupancy(occupancy), res_x, res_y, x0, y0);
           }),
           py::arg("occupancy"), py::arg("res_x"), py::arg("res_y"), py::arg("x0") = 0.0, py::arg("y0") = 0.0,
           "occupancy: 2-D uint8 or bool array, rows bottom-up, nonzero = obstacle (copied). res_x, res_y: "
           "pixel size in metres (> 0). x0, y0: world coordinates of the bottom-left corner of pixel (0, 0). "
           "Raises ValueError naming a bad value.")
      .def_property_readonly("width", &WorldRaster::width, "pixels along x")
      .def_property_readonly("height", &WorldRaster::height, "pixels along y")
      .def_property_readonly(
          "shape", [](const WorldRaster& w) { return py::make_tuple(w.height(), w.width()); },
          "(height, width) in pixels, as the occupancy array")
      .def_property_readonly("res_x", &WorldRaster::res_x, "pixel width, metres")
      .def_property_readonly("res_y", &WorldRaster::res_y, "pixel height, metres")
      .def_property_readonly(
          "origin", [](const WorldRaster& w) { return py::make_tuple(w.origin_x(), w.origin_y()); },
          "(x0, y0): world coordinates of the raster's bottom-left corner")
      .def_property_readonly("width_m", &WorldRaster::width_m, "extent along x, metres")
      .def_property_readonly("height_m", &WorldRaster::height_m, "extent along y, metres")
      .def_property_readonly("occupied_count", &WorldRaster::occupied_count, "number of occupied pixels")
      .def_property_readonly(
          "occupancy",
          [](py::handle self) {
            const auto& w = self.cast<const WorldRaster&>();
            return readonly_view(w.occupancy().data(), w.height(), w.width(), self);
          },
          "read-only uint8 view (0/1) of the raster, shape (height, width), row 0 = lowest y")
      .def("occupied", &WorldRaster::occupied, py::arg("px"), py::arg("py"),
           "True if pixel (px, py) is occupied or outside the raster")
      .def("occupied_at", &WorldRaster::occupied_at, py::arg("x"), py::arg("y"),
           "True if world point (x, y) is in an occupied pixel or outside the raster")
      .def(
          "clearance",
          [](py::handle self) {
            const auto& w = self.cast<const WorldRaster&>();
            const DoubleArray* cl = nullptr;
            {
              py::gil_scoped_release release;
              cl = &w.clearance();
            }
            return readonly_view(cl->data(), w.height(), w.width(), self);
          },
          "Read-only float64 array (height, width): Euclidean distance in metres from each pixel centre to the "
          "nearest occupied pixel centre, the ring just outside the raster counting as occupied. Cached.")
      .def("disc_free", &WorldRaster::disc_free, py::arg("x"), py::arg("y"), py::arg("radius"),
           "True iff no occupied pixel (nor the outside) lies strictly inside the disc (exact rectangle test)")
      .def("reachable_mask", released_mask(&WorldRaster::reachable_mask), py::arg("x"), py::arg("y"), py::arg("radius"),
           "uint8 mask (height, width) of pixels whose centre a disc of this radius can reach from (x, y): "
           "8-connected flood fill over pixels with clearance > radius (the explorer's convention on map cells; "
           "the coverage reference uses disc_reachable_mask)")
      .def("disc_reachable_mask", released_mask(&WorldRaster::disc_reachable_mask), py::arg("x"), py::arg("y"),
           py::arg("radius"),
           "uint8 mask (height, width) of the pixels a disc of this radius can reach from (x, y) through "
           "gaps it truly fits through: 8-connected flood fill over the pixels of disc_fits(radius) (the ground "
           "truth of coverage_reachable)")
      .def("disc_fits", released_mask(&WorldRaster::disc_fits), py::arg("radius"),
           "uint8 mask (height, width), 1 where disc_free(p, radius) at one of the pixel's 3 x 3 samples p "
           "(its centre and the points a third of a pixel from it): the exact footprint test on a lattice a third "
           "of a pixel apart; clear_of(radius) (clearance between pixel centres) also passes gaps up to half a pixel "
           "diagonal narrower than the disc")
      .def("reachable_free", released_mask(&WorldRaster::reachable_free), py::arg("x"), py::arg("y"), py::arg("radius"),
           "uint8 mask (height, width) of the free pixels a disc robot starting at (x, y) can sweep: free pixels "
           "within radius + half a pixel diagonal of a disc_reachable_mask centre (the coverage denominator)")
      .def(
          "max_clearance_point",
          [](const WorldRaster& w) {
            std::pair<double, double> p;
            {
              py::gil_scoped_release release;
              p = w.max_clearance_point();
            }
            return py::make_tuple(p.first, p.second);
          },
          "(x, y) world centre of the free pixel of greatest clearance; ValueError if nothing is free")
      .def(
          "default_start",
          [](const WorldRaster& w, double radius) {
            std::pair<double, double> p;
            {
              py::gil_scoped_release release;
              p = w.default_start(radius);
            }
            return py::make_tuple(p.first, p.second);
          },
          py::arg("radius"),
          "(x, y) world centre of the pixel of greatest clearance within the largest region a disc of this "
          "radius can reach (regions as reachable_mask; ties: greatest clearance, then first pixel in row-major "
          "order); max_clearance_point() when no pixel has clearance > radius")
      .def("clear_of", released_mask(&WorldRaster::clear_of), py::arg("radius"),
           "uint8 mask (height, width), 1 where clearance() > radius, streamed from the distance transform "
           "(no whole-world array of doubles)")
      .def(py::pickle(
          [](py::handle self) {
            const auto& w = self.cast<const WorldRaster&>();
            py::array occ = readonly_view(w.occupancy().data(), w.height(), w.width(), self);
            return py::make_tuple(occ.attr("copy")(), w.res_x(), w.res_y(), w.origin_x(), w.origin_y());
          },
          [](const py::tuple& t) {
            if (t.size() != 5)
              throw InvalidArgument("WorldRaster state has " + std::to_string(t.size()) +
                                    " items; accepted: (occupancy, res_x, res_y, x0, y0)");
            return WorldRaster(to_occupancy(t[0].cast<py::array>()), t[1].cast<double>(), t[2].cast<double>(),
                               t[3].cast<double>(), t[4].cast<double>());
          }))
      .def("__repr__", [](const WorldRaster& w) {
        return "WorldRaster(" + std::to_string(w.width()) + " x " + std::to_string(w.height()) + " px, " +
               py::repr(py::float_(w.width_m())).cast<std::string>() + " x " +
               py::repr(py::float_(w.height_m())).cast<std::string>() + " m, origin (" +
               py::repr(py::float_(w.origin_x())).cast<std::string>() + ", " +
               py::repr(py::float_(w.origin_y())).cast<std::string>() + "))";
      });

  py::class_<LaserSimulator>(m, "LaserSimulator", R"doc(
Simulated 2-D laser (default SICK LMS200: 181 beams over 180 degrees, capped at 4 m, sigma 0.01 m).

Beam i points at heading - fov/2 + i*fov/(n_beams-1). Each beam is traced exactly (Amanatides-Woo)
to the first occupied pixel; a beam with no hit within max_range returns exactly max_range ("no
return"). Hits get seeded Gaussian noise, clamped to [0, max_range); with probability ``dropout`` a
beam returns NaN.
)doc")
      .def(py::init(
               [](int n_beams, double fov, double max_range, double noise_sigma, double dropout, std::uint64_t seed) {
                 LaserParams p;
                 p.n_beams = n_beams;
                 p.fov = fov;
                 p.max_range = max_range;
                 p.noise_sigma = noise_sigma;
                 p.dropout = dropout;
                 p.seed = seed;
                 return LaserSimulator(p);
               }),
           py::arg("n_beams") = 181, py::arg("fov") = 3.14159265358979323846, py::arg("max_range") = 4.0,
           py::arg("noise_sigma") = 0.01, py::arg("dropout") = 0.0, py::arg("seed") = 0,
           "Raises ValueError naming a bad value (n_beams >= 2, fov in (0, 2*pi], max_range > 0, "
           "noise_sigma >= 0, dropout in [0, 1]).")
      .def(
          "scan",
          [](LaserSimulator& laser, const WorldRaster& world, const py::handle& pose) {
            const Pose2D p = to_pose(pose);
            py::array_t<double> out(static_cast<py::ssize_t>(laser.n_beams()));
            double* data = out.mutable_data();
            {
              py::gil_scoped_release release;
              laser.scan_into(world, p, data);
            }
            return out;
          },
          py::arg("world"), py::arg("pose"),
          "One whole scan from the sensor pose (Pose2D or (x, y, theta)): float64 array of n_beams ranges")
      .def_static("cast", &LaserSimulator::cast, py::arg("world"), py::arg("x"), py::arg("y"), py::arg("angle"),
                  py::arg("max_range"), "noise-free range of one ray at world angle `angle`, capped at max_range")
      .def_static("cast_pixelwise", &LaserSimulator::cast_pixelwise, py::arg("world"), py::arg("x"), py::arg("y"),
                  py::arg("angle"), py::arg("max_range"),
                  "cast() by a plain pixel-by-pixel walk (reference for tests and benchmarks)")
      .def_property_readonly(
          "angles",
          [](py::handle self) {
            const auto& a = self.cast<const LaserSimulator&>().angles();
            py::array_t<double> out(static_cast<py::ssize_t>(a.size()));
            std::memcpy(out.mutable_data(), a.data(), sizeof(double) * a.size());
            return out;
          },
          "beam angles relative to the heading, radians (float64 array, a copy)")
      .def("reseed", &LaserSimulator::reseed, py::arg("seed"), "restart the noise generator")
      .def_property_readonly("n_beams", &LaserSimulator::n_beams)
      .def_property_readonly("fov", &LaserSimulator::fov, "field of view, radians")
      .def_property_readonly("max_range", &LaserSimulator::max_range, "range cap, metres")
      .def_property_readonly("noise_sigma", &LaserSimulator::noise_sigma, "range noise std. dev., metres")
      .def_property_readonly("dropout", &LaserSimulator::dropout, "probability that a beam returns NaN")
      .def_property_readonly("seed", &LaserSimulator::seed, "seed of the last (re)seeding")
      .def("__repr__", [](const LaserSimulator& l) {
        return "LaserSimulator(n_beams=" + std::to_string(l.n_beams()) +
               ", fov=" + py::repr(py::float_(l.fov())).cast<std::string>() +
               ", max_range=" + py::repr(py::float_(l.max_range())).cast<std::string>() +
               ", noise_sigma=" + py::repr(py::float_(l.noise_sigma())).cast<std::string>() +
               ", dropout=" + py::repr(py::float_(l.dropout())).cast<std::string>() +
               ", seed=" + std::to_string(l.seed()) + ")";
      });
}

}  // namespace hybridmap::bindings
