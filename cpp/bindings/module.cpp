// The _core module only dispatches to one registration function per area.
#include <pybind11/pybind11.h>

#include "register.hpp"

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "hybridmap C++ core: occupancy grids, super grid, laser, motion, planning, references";
#ifdef HYBRIDMAP_VERSION
  m.attr("__version__") = HYBRIDMAP_VERSION;
#endif
  hybridmap::bindings::register_grid(m);
  hybridmap::bindings::register_sensing(m);
  hybridmap::bindings::register_motion(m);
  hybridmap::bindings::register_planning(m);
  hybridmap::bindings::register_exploration(m);
  hybridmap::bindings::register_reference(m);
  hybridmap::bindings::register_simulation(m);
  hybridmap::bindings::register_scoring(m);
}
