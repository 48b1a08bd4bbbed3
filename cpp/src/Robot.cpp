#include "hybridmap/Robot.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "hybridmap/Angles.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

void require_finite_pose(const Pose2D& p) {
  if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.theta))) {
    throw InvalidArgument("pose (" + format_value(p.x) + ", " + format_value(p.y) + ", " + format_value(p.theta) +
                          ") is invalid; accepted: finite x, y, theta");
  }
}

// Pose after travelling for time t along the arc of the command (v, w) from p.
Pose2D integrate(const Pose2D& p, double v, double w, double t) {
  Pose2D q;
  const double dth = w * t;
  if (std::abs(dth) < 1e-9) {
    // Second-order expansion of the arc: exact to rounding for such small turns.
    const double mid = p.theta + 0.5 * dth;
    q.x = p.x + v * t * std::cos(mid);
    q.y = p.y + v * t * std::sin(mid);
  } else {
    const double r = v / w;
    q.x = p.x + r * (std::sin(p.theta + dth) - std::sin(p.theta));
    q.y = p.y - r * (std::cos(p.theta + dth) - std::cos(p.theta));
  }
  q.theta = wrap_angle(p.theta + dth);
  return q;
}

}  // namespace

Robot::Robot(const Pose2D& pose, double radius, double v_max, double w_max)
    : radius_(radius), v_max_(v_max), w_max_(w_max) {
  require_positive("radius", radius);
  require_positive("v_max", v_max);
  require_positive("w_max", w_max);
  set_pose(pose);
}

void Robot::set_pose(const Pose2D& pose) {
  require_finite_pose(pose);
  pose_ = pose;
  pose_.theta = wrap_angle(pose.theta);
}

void Robot::reset_counters() {
  collisions_ = 0;
  steps_ = 0;
  path_length_ = 0.0;
}

bool Robot::in_collision(const WorldRaster& world) const { return !world.disc_free(pose_.x, pose_.y, radius_); }

bool Robot::step(const WorldRaster& world, double v, double w, double dt) {
  if (!std::isfinite(v))
    throw InvalidArgument("v = " + format_value(v) + " is invalid; accepted: a finite speed in m/s");
  if (!std::isfinite(w))
    throw InvalidArgument("w = " + format_value(w) + " is invalid; accepted: a finite turn rate in rad/s");
  if (!(std::isfinite(dt) && dt > 0.0)) {
    throw InvalidArgument("dt = " + format_value(dt) + " is invalid; accepted: a finite time step > 0 in seconds");
  }
  ++steps_;
  v = std::clamp(v, -v_max_, v_max_);
  w = std::clamp(w, -w_max_, w_max_);
  const double length = std::abs(v) * dt;
  const double spacing = std::min({kMaxCheckSpacing, 0.5 * std::min(world.res_x(), world.res_y()), 0.5 * radius_});
  const auto n = static_cast<std::int64_t>(std::max(1.0, std::ceil(length / spacing)));
  // The disc is rotation invariant, so only positions matter; the end pose is always checked.
  for (std::int64_t k = 1; k <= n; ++k) {
    const Pose2D q = integrate(pose_, v, w, dt * static_cast<double>(k) / static_cast<double>(n));
    if (!world.disc_free(q.x, q.y, radius_)) {
      ++collisions_;
      return false;
    }
  }
  pose_ = integrate(pose_, v, w, dt);
  path_length_ += length;
  return true;
}

}  // namespace hybridmap
