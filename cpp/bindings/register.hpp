#pragma once
#include <pybind11/pybind11.h>

namespace hybridmap::bindings {
void register_grid(pybind11::module_& m);         // grid.cpp: SensorModel, OccupancyGrid, SuperGrid, Window, DenseGrid
void register_sensing(pybind11::module_& m);      // sensing.cpp: WorldRaster, LaserSimulator
void register_motion(pybind11::module_& m);       // motion.cpp: Robot
void register_planning(pybind11::module_& m);     // planning.cpp: gateways, distance transform, local planner
void register_exploration(pybind11::module_& m);  // exploration.cpp: frontiers, VFH+
void register_reference(pybind11::module_& m);    // reference.cpp: OctoMap reference
void register_simulation(pybind11::module_& m);   // simulation.cpp: the C++ step loop
void register_scoring(pybind11::module_& m);      // scoring.cpp: reachable free space (coverage ground truth)
}  // namespace hybridmap::bindings
