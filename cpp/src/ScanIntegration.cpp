#include "hybridmap/ScanIntegration.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

namespace hybridmap {

std::size_t validate_scan(const Pose2D& sensor, const ScanView& scan, InvalidBeams policy) {
  if (!(std::isfinite(sensor.x) && std::isfinite(sensor.y) && std::isfinite(sensor.theta))) {
    std::ostringstream os;
    os << "pose = (" << sensor.x << ", " << sensor.y << ", " << sensor.theta
       << ") is invalid; accepted: finite x, y (m) and theta (rad)";
    throw InvalidArgument(os.str());
  }
  if (!(std::isfinite(scan.max_range) && scan.max_range > 0.0)) {
    std::ostringstream os;
    os << "max_range = " << scan.max_range << " is invalid; accepted: a finite range in metres > 0";
    throw InvalidArgument(os.str());
  }
  if (scan.size > 0 && (scan.ranges == nullptr || scan.angles == nullptr)) {
    throw InvalidArgument("scan has no range or angle data; accepted: one range and one angle per beam");
  }
  std::size_t usable = 0;
  for (std::size_t i = 0; i < scan.size; ++i) {
    if (!std::isfinite(scan.angles[i])) {
      std::ostringstream os;
      os << "beam " << i << " angle = " << scan.angles[i] << " is invalid; accepted: a finite angle in radians";
      throw InvalidArgument(os.str());
    }
    if (beam_valid(scan.ranges[i])) {
      ++usable;
    } else if (policy == InvalidBeams::Reject) {
      std::ostringstream os;
      os << "beam " << i << " range = " << scan.ranges[i]
         << " is invalid; accepted: a finite range > 0 (a range >= max_range means no return)";
      throw InvalidArgument(os.str());
    }
  }
  return usable;
}

void validate_extent(const Pose2D& sensor, double max_range, double cell_size) {
  const double limit = kMaxCellCoordinate * cell_size;
  if (!(max_range <= limit) || !(std::fabs(sensor.x) + max_range <= limit) ||
      !(std::fabs(sensor.y) + max_range <= limit)) {
    std::ostringstream os;
    os << "pose = (" << sensor.x << ", " << sensor.y << ") with max_range = " << max_range
       << " is outside the map; accepted: |x| + max_range and |y| + max_range <= " << limit << " m (2^30 cells of "
       << cell_size << " m)";
    throw InvalidArgument(os.str());
  }
}

void BeamDirections::compute(const ScanView& scan, double theta, std::vector<double>& cx, std::vector<double>& cy) {
  const std::size_t n = scan.size;
  if (angles_.size() != n || (n > 0 && std::memcmp(angles_.data(), scan.angles, n * sizeof(double)) != 0)) {
    angles_.assign(scan.angles, scan.angles + n);
    cos_.resize(n);
    sin_.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      cos_[i] = std::cos(scan.angles[i]);
      sin_[i] = std::sin(scan.angles[i]);
    }
  }
  const double ct = std::cos(theta), st = std::sin(theta);
  cx.resize(n);
  cy.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    cx[i] = ct * cos_[i] - st * sin_[i];
    cy[i] = st * cos_[i] + ct * sin_[i];
  }
}

}  // namespace hybridmap
