// Bindings of the robot (DESIGN §3, "Robot"): Pose2D and the unicycle Robot.
#include <pybind11/pybind11.h>

#include <string>

#include "convert.hpp"
#include "hybridmap/Robot.hpp"
#include "hybridmap/WorldRaster.hpp"
#include "register.hpp"

namespace py = pybind11;

namespace hybridmap::bindings {

namespace {

std::string float_repr(double v) { return py::repr(py::float_(v)).cast<std::string>(); }

void register_pose2d(py::module_& m) {
  if (py::detail::get_type_info(typeid(Pose2D)) != nullptr) return;  // already bound by another area
  py::class_<Pose2D>(m, "Pose2D", "Planar pose in the world frame: x, y in metres, theta in radians.")
      .def(py::init([](double x, double y, double theta) {
             return Pose2D{x, y, theta};
           }),
           py::arg("x") = 0.0, py::arg("y") = 0.0, py::arg("theta") = 0.0)
      .def_readwrite("x", &Pose2D::x, "metres")
      .def_readwrite("y", &Pose2D::y, "metres")
      .def_readwrite("theta", &Pose2D::theta, "radians")
      .def("__iter__", [](const Pose2D& p) { return py::iter(py::make_tuple(p.x, p.y, p.theta)); })
      .def("__len__", [](const Pose2D&) { return 3; })
      .def("__getitem__",
           [](const Pose2D& p, int i) {
             if (i < 0) i += 3;
             if (i == 0) return p.x;
             if (i == 1) return p.y;
             if (i == 2) return p.theta;
             throw py::index_error("Pose2D index out of range; accepted: 0, 1, 2");
           })
      .def(
          "__eq__", [](const Pose2D& a, const Pose2D& b) { return a.x == b.x && a.y == b.y && a.theta == b.theta; },
          py::is_operator())
      .def("__repr__",
           [](const Pose2D& p) {
             return "Pose2D(x=" + float_repr(p.x) + ", y=" + float_repr(p.y) + ", theta=" + float_repr(p.theta) + ")";
           })
      .def(py::pickle([](const Pose2D& p) { return py::make_tuple(p.x, p.y, p.theta); },
                      [](const py::tuple& t) {
                        if (t.size() != 3) throw std::runtime_error("invalid Pose2D state");
                        return Pose2D{t[0].cast<double>(), t[1].cast<double>(), t[2].cast<double>()};
                      }))
      .attr("__hash__") = py::none();
}

}  // namespace

void register_motion(py::module_& m) {
  register_pose2d(m);

  py::class_<Robot>(m, "Robot", R"doc(
Unicycle robot with a disc footprint (Pioneer 2DX: radius 0.25 m, v <= 0.5 m/s, w <= 90 deg/s).

``step`` clamps (v, w) to the limits, integrates the arc exactly over dt and checks the footprint
against the world along the way (at most 0.05 m, half a pixel and half the radius apart, and at
the end). A colliding move is refused: the pose stays, ``collisions`` grows, step returns False.
)doc")
      .def(py::init([](const py::object& pose, double radius, double v_max, double w_max) {
             return Robot(pose.is_none() ? Pose2D() : to_pose(pose), radius, v_max, w_max);
           }),
           py::arg("pose") = py::none(), py::arg("radius") = 0.25, py::arg("v_max") = 0.5,
           py::arg("w_max") = 1.57079632679489661923,
           "pose: Pose2D or (x, y, theta) (default origin). Raises ValueError naming a bad value.")
      .def_property(
          "pose", [](const Robot& r) { return r.pose(); },
          [](Robot& r, const py::handle& pose) { r.set_pose(to_pose(pose)); },
          "current pose (a copy); assigning teleports, like set_pose")
      .def(
          "set_pose", [](Robot& r, const py::handle& pose) { r.set_pose(to_pose(pose)); }, py::arg("pose"),
          "teleport (no collision check, counters kept); theta is wrapped to (-pi, pi]")
      .def("step", &Robot::step, py::arg("world"), py::arg("v"), py::arg("w"), py::arg("dt"),
           "apply (v, w) for dt seconds; True if moved, False if refused by a collision")
      .def("in_collision", &Robot::in_collision, py::arg("world"), "True if the footprint meets an obstacle now")
      .def("reset_counters", &Robot::reset_counters, "zero collisions, path_length and steps")
      .def_property_readonly("collisions", &Robot::collisions, "number of refused moves")
      .def_property_readonly("path_length", &Robot::path_length, "metres travelled over accepted moves")
      .def_property_readonly("steps", &Robot::steps, "number of step calls")
      .def_property_readonly("radius", &Robot::radius, "footprint radius, metres")
      .def_property_readonly("v_max", &Robot::v_max, "speed limit, m/s")
      .def_property_readonly("w_max", &Robot::w_max, "turn-rate limit, rad/s")
      .def("__repr__", [](const Robot& r) {
        const Pose2D& p = r.pose();
        return "Robot(pose=(" + float_repr(p.x) + ", " + float_repr(p.y) + ", " + float_repr(p.theta) +
               "), radius=" + float_repr(r.radius()) + ", collisions=" + std::to_string(r.collisions()) + ")";
      });
}

}  // namespace hybridmap::bindings
