// Bindings of the exploration scorer's ground truth (DESIGN §7): the reachable free space of a
// disc robot at map resolution.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <utility>

#include "hybridmap/Reachability.hpp"
#include "hybridmap/WorldRaster.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

// A numpy array that takes ownership of a StateArray (no copy).
py::array owned_array(StateArray&& m) {
  auto* heap = new StateArray(std::move(m));
  py::capsule free_when_done(heap, [](void* p) { delete static_cast<StateArray*>(p); });
  return py::array_t<std::uint8_t>({static_cast<py::ssize_t>(heap->rows()), static_cast<py::ssize_t>(heap->cols())},
                                   {static_cast<py::ssize_t>(heap->cols()), static_cast<py::ssize_t>(1)}, heap->data(),
                                   free_when_done);
}

}  // namespace

void register_scoring(py::module_& m) {
  m.def(
      "reachable_reference",
      [](const WorldRaster& world, double cell, double radius, double x, double y) {
        ReachableReference ref;
        {
          py::gil_scoped_release release;
          ref = reachable_reference(world, cell, radius, x, y);
        }
        const std::int64_t count = ref.count;
        return py::make_tuple(owned_array(std::move(ref.mask)), py::make_tuple(ref.origin_x, ref.origin_y), count);
      },
      py::arg("world"), py::arg("cell"), py::arg("radius"), py::arg("x"), py::arg("y"),
      R"doc(
Reference cells of coverage for a disc robot of ``radius`` starting at (x, y), at map resolution.

Returns (mask, (gx0, gy0), count): a uint8 array (rows = y) over the global cells covering the
raster, 1 where the cell's 3 x 3 sample points (fractions 0.1, 0.5, 0.9) lie in free pixels and
its centre sample's pixel is within ``radius`` of a pixel centre that the disc's centre reaches
(WorldRaster.reachable_mask); the global cell of mask[0, 0]; the number of 1s.
Raises ValueError for a bad cell or radius, or a start outside the raster.
)doc");
}

}  // namespace hybridmap::bindings
