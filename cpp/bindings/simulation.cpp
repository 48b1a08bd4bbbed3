// Bindings of the C++ step loop: Python sets paths and commands, C++ runs the steps.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <sstream>

#include "convert.hpp"
#include "hybridmap/Simulation.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

void register_simulation(py::module_& m) {
  py::enum_<SimEvent>(m, "SimEvent", "Why Simulation.run returned")
      .value("STEP_LIMIT", SimEvent::StepLimit)
      .value("GRID_CHANGED", SimEvent::GridChanged)
      .value("ARRIVED", SimEvent::Arrived)
      .value("REPLAN_DUE", SimEvent::ReplanDue)
      .value("NO_PROGRESS", SimEvent::NoProgress)
      .value("TIMEOUT", SimEvent::Timeout)
      .value("BLOCKED", SimEvent::Blocked)
      .value("COMMAND_DONE", SimEvent::CommandDone)
      .value("IDLE", SimEvent::Idle);

  py::class_<FollowParams>(m, "FollowParams", "Path following: arrival, lookahead and progress budgets")
      .def(py::init([](double goal_tolerance, double lookahead, double replan_period, double stuck_time,
                       double goal_timeout) {
             return FollowParams{goal_tolerance, lookahead, replan_period, stuck_time, goal_timeout};
           }),
           py::arg("goal_tolerance") = 0.25, py::arg("lookahead") = 0.6, py::arg("replan_period") = 0.0,
           py::arg("stuck_time") = 8.0, py::arg("goal_timeout") = 60.0)
      .def_readwrite("goal_tolerance", &FollowParams::goal_tolerance)
      .def_readwrite("lookahead", &FollowParams::lookahead)
      .def_readwrite("replan_period", &FollowParams::replan_period)
      .def_readwrite("stuck_time", &FollowParams::stuck_time)
      .def_readwrite("goal_timeout", &FollowParams::goal_timeout)
      .def_readwrite("chord_tolerance", &FollowParams::chord_tolerance,
                     "m: the target is pulled back along the path until the segment to it passes within this of\n"
                     "the path points before it (no aiming across a bend); inf = always the lookahead point")
      .def_readwrite("approach", &FollowParams::approach,
                     "pass VFH+ the path points between the robot and the target: a clear segment to one of them is\n"
                     "followed when the target's is not (from beside a narrow passage, onto the path first)");

  py::class_<LookParams>(m, "LookParams", "Looking before tight passages (Simulation.set_look)")
      .def(py::init([](int scans, double hop, double hop_time) {
             return LookParams{scans, hop, hop_time};
           }),
           py::arg("scans") = 0, py::arg("hop") = 0.25, py::arg("hop_time") = 4.0)
      .def_readwrite("scans", &LookParams::scans, "scans averaged from one pose (0 or 1: off)")
      .def_readwrite("hop", &LookParams::hop, "m driven on one averaged scan")
      .def_readwrite("hop_time", &LookParams::hop_time, "s at most on one averaged scan");

  py::class_<Simulation>(m, "Simulation", R"doc(
The per-step loop in C++: scan (LaserSimulator) -> map (Window + SuperGrid, or DenseGrid) ->
path following with VFH+ -> Robot, repeated until an event needs a decision from Python.
The simulation keeps references to the world and the attached maps.
)doc")
      .def(py::init<const WorldRaster&, const LaserSimulator&, const Robot&, const VfhPlus&, double>(),
           py::arg("world"), py::arg("laser"), py::arg("robot"), py::arg("vfh"), py::arg("dt") = 0.1,
           py::keep_alive<1, 2>())
      .def("attach_supergrid", &Simulation::attach_supergrid, py::arg("map"), py::arg("window"), py::keep_alive<1, 2>(),
           py::keep_alive<1, 3>())
      .def("attach_dense", &Simulation::attach_dense, py::arg("map"), py::keep_alive<1, 2>())
      .def(
          "set_path",
          [](Simulation& s, const py::array_t<double, py::array::c_style | py::array::forcecast>& xy,
             const FollowParams& p, bool keep_progress) {
            std::vector<double> v(xy.data(), xy.data() + xy.size());
            s.set_path(v, p, keep_progress);
          },
          py::arg("xy"), py::arg("params"), py::arg("keep_progress") = false,
          "follow a (k, 2) path of world points to its end; keep_progress keeps the goal's budgets")
      .def("clear_path", &Simulation::clear_path)
      .def("set_command", &Simulation::set_command, py::arg("v"), py::arg("w"), py::arg("duration"))
      .def("run", &Simulation::run, py::arg("max_steps"), py::call_guard<py::gil_scoped_release>(),
           "step until an event or max_steps; returns the SimEvent")
      .def_property_readonly("time", &Simulation::time)
      .def_property_readonly("steps", &Simulation::steps)
      .def_property_readonly("scans", &Simulation::scans)
      .def_property_readonly("blocked_steps", &Simulation::blocked_steps)
      .def_property_readonly("has_path", &Simulation::has_path)
      .def_property_readonly("pose",
                             [](const Simulation& s) {
                               const Pose2D& p = s.robot().pose();
                               return py::make_tuple(p.x, p.y, p.theta);
                             })
      .def_property_readonly("collisions", [](const Simulation& s) { return s.robot().collisions(); })
      .def_property_readonly("path_length", [](const Simulation& s) { return s.robot().path_length(); })
      .def_property_readonly("key",
                             [](const Simulation& s) {
                               const GridKey k = s.current_key();
                               return py::make_tuple(k.ix, k.iy);
                             })
      .def("set_look", &Simulation::set_look, py::arg("params"),
           "where VFH+'s histogram is shut, stand and average scans from one pose, then steer on them")
      .def_property_readonly("looks", &Simulation::looks, "looks taken before tight passages")
      .def_property_readonly("look_steps", &Simulation::look_steps, "steps spent standing for looks")
      .def("last_ranges",
           [](const Simulation& s) {
             const auto& r = s.last_ranges();
             py::array_t<double> out(static_cast<py::ssize_t>(r.size()));
             std::memcpy(out.mutable_data(), r.data(), r.size() * sizeof(double));
             return out;
           })
      .def(
          "trajectory",
          [](const Simulation& s, py::ssize_t start) {
            const auto& t = s.trajectory();
            const py::ssize_t n = static_cast<py::ssize_t>(t.size() / 3);
            if (start < 0 || start > n) {
              std::ostringstream os;
              os << "start = " << start << " is invalid; accepted: 0 <= start <= " << n << " (poses so far)";
              throw InvalidArgument(os.str());
            }
            py::array_t<double> out({n - start, static_cast<py::ssize_t>(3)});
            if (n > start)
              std::memcpy(out.mutable_data(), t.data() + 3 * start,
                          static_cast<std::size_t>(n - start) * 3 * sizeof(double));
            return out;
          },
          py::arg("start") = 0, "(k, 3) poses from index start on: the start pose, then one per step")
      .def_property(
          "recording", [](const Simulation&) { return false; }, &Simulation::set_recording,
          "keep every scan fed to the map (write-only switch)")
      .def_property_readonly(
          "recorded_count", [](const Simulation& s) { return static_cast<py::ssize_t>(s.recorded_poses().size() / 3); },
          "scans recorded so far")
      .def(
          "recorded_scans",
          [](const Simulation& s, py::ssize_t start) {
            const auto& p = s.recorded_poses();
            const auto& r = s.recorded_ranges();
            const py::ssize_t total = static_cast<py::ssize_t>(p.size() / 3);
            if (start < 0 || start > total) {
              std::ostringstream os;
              os << "start = " << start << " is invalid; accepted: 0 <= start <= " << total << " (scans recorded)";
              throw InvalidArgument(os.str());
            }
            const py::ssize_t n = total - start;
            const py::ssize_t b = total > 0 ? static_cast<py::ssize_t>(r.size()) / total : 0;
            py::array_t<double> poses({n, static_cast<py::ssize_t>(3)});
            py::array_t<double> ranges({n, b});
            if (n > 0) {
              std::memcpy(poses.mutable_data(), p.data() + 3 * start, static_cast<std::size_t>(3 * n) * sizeof(double));
              std::memcpy(ranges.mutable_data(), r.data() + b * start,
                          static_cast<std::size_t>(b * n) * sizeof(double));
            }
            return py::make_tuple(poses, ranges);
          },
          py::arg("start") = 0, "(poses (n, 3), ranges (n, beams)) of every recorded scan from index start on")
      .def("timings", [](const Simulation& s) {
        const SimTimings& t = s.timings();
        py::dict d;
        d["laser"] = t.laser;
        d["mapping"] = t.mapping;
        d["vfh"] = t.vfh;
        d["robot"] = t.robot;
        return d;
      });
}

}  // namespace hybridmap::bindings
