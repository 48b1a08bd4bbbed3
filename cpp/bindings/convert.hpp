#pragma once
// Conversions shared by the binding files: poses and cells from Python tuples, scans from numpy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstring>
#include <string>

#include "hybridmap/ScanIntegration.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap::bindings {

namespace py = pybind11;

/// A pose from any (x, y, theta) sequence or an object with x, y, theta attributes.
inline Pose2D to_pose(const py::handle& h) {
  if (py::hasattr(h, "theta")) {
    return Pose2D{h.attr("x").cast<double>(), h.attr("y").cast<double>(), h.attr("theta").cast<double>()};
  }
  auto seq = h.cast<py::sequence>();
  if (seq.size() != 3) {
    throw InvalidArgument("pose has " + std::to_string(seq.size()) + " values; accepted: (x, y, theta)");
  }
  return Pose2D{seq[0].cast<double>(), seq[1].cast<double>(), seq[2].cast<double>()};
}

inline Cell to_cell(const py::handle& h) {
  auto seq = h.cast<py::sequence>();
  if (seq.size() != 2) throw InvalidArgument("cell has " + std::to_string(seq.size()) + " values; accepted: (x, y)");
  return Cell{seq[0].cast<CellIndex>(), seq[1].cast<CellIndex>()};
}

inline GridKey to_key(const py::handle& h) {
  auto seq = h.cast<py::sequence>();
  if (seq.size() != 2)
    throw InvalidArgument("grid key has " + std::to_string(seq.size()) + " values; accepted: (ix, iy)");
  return GridKey{seq[0].cast<std::int32_t>(), seq[1].cast<std::int32_t>()};
}

using DoubleVec = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// A scan view over two 1-D float64 arrays (kept alive by the caller's references).
inline ScanView to_scan(const DoubleVec& ranges, const DoubleVec& angles, double max_range) {
  if (ranges.ndim() != 1 || angles.ndim() != 1) {
    throw InvalidArgument("ranges and angles must be 1-D arrays; got " + std::to_string(ranges.ndim()) + "-D and " +
                          std::to_string(angles.ndim()) + "-D");
  }
  if (ranges.shape(0) != angles.shape(0)) {
    throw InvalidArgument("scan has " + std::to_string(ranges.shape(0)) + " ranges for " +
                          std::to_string(angles.shape(0)) + " beam angles; accepted: one range per beam");
  }
  ScanView v;
  v.ranges = ranges.data();
  v.angles = angles.data();
  v.size = static_cast<std::size_t>(ranges.shape(0));
  v.max_range = max_range;
  return v;
}

/// A numpy copy of a patch's data (rows = y).
inline py::array_t<float> patch_array(const Patch& p) {
  py::array_t<float> out({static_cast<py::ssize_t>(p.data.rows()), static_cast<py::ssize_t>(p.data.cols())});
  if (p.data.size() > 0)
    std::memcpy(out.mutable_data(), p.data.data(), sizeof(float) * static_cast<std::size_t>(p.data.size()));
  return out;
}

using FloatArray2 = py::array_t<float, py::array::c_style | py::array::forcecast>;

/// A patch copied from a 2-D float32 numpy array whose element [r, c] is cell (origin + (c, r)).
inline Patch to_patch(const FloatArray2& a, const py::handle& origin) {
  if (a.ndim() != 2) throw InvalidArgument("patch must be a 2-D array; got " + std::to_string(a.ndim()) + "-D");
  Patch p;
  p.origin = to_cell(origin);
  p.data = LogOddsArray(a.shape(0), a.shape(1));
  if (a.size() > 0) std::memcpy(p.data.data(), a.data(), sizeof(float) * static_cast<std::size_t>(a.size()));
  return p;
}

}  // namespace hybridmap::bindings
