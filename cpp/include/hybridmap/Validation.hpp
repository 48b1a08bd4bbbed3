/// @file Validation.hpp
/// @brief Checks shared by the parts of the core that take numbers from users: each failure
///        throws InvalidArgument naming the value and what is accepted.
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "hybridmap/types.hpp"

namespace hybridmap {

/// @throws InvalidArgument "<name> = <value> is invalid; accepted: <accepted>" unless ok.
/// The value is printed as an ostream prints it (6 significant digits for a double).
template <typename T>
inline void require(bool ok, const char* name, T value, const char* accepted) {
  if (!ok) {
    std::ostringstream os;
    os << name << " = " << value << " is invalid; accepted: " << accepted;
    throw InvalidArgument(os.str());
  }
}

/// Largest side of a fixed-size grid (and of the scan window): N * N cells must stay below 2^31,
/// so a side this large is refused as an argument instead of failing as an allocation of
/// N * N floats (46340^2 floats are already 8.6 GB).
inline constexpr int kMaxGridCells = 46340;

/// @throws InvalidArgument unless 3 <= grid_cells <= kMaxGridCells.
inline void require_grid_cells(int grid_cells) {
  if (grid_cells < 3 || grid_cells > kMaxGridCells) {
    throw InvalidArgument("grid_cells = " + std::to_string(grid_cells) + " is invalid; accepted: an integer in [3, " +
                          std::to_string(kMaxGridCells) + "]");
  }
}

/// A double printed with all its digits (so an error shows exactly what was passed).
inline std::string format_value(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

/// @throws InvalidArgument unless v is finite and > 0.
inline void require_positive(const char* name, double v) {
  if (!(std::isfinite(v) && v > 0.0)) {
    throw InvalidArgument(std::string(name) + " = " + format_value(v) + " is invalid; accepted: a finite number > 0");
  }
}

/// @throws InvalidArgument unless v is finite.
inline void require_finite(const char* name, double v) {
  if (!std::isfinite(v)) {
    throw InvalidArgument(std::string(name) + " = " + format_value(v) + " is invalid; accepted: a finite number");
  }
}

}  // namespace hybridmap
