/// @file Robot.hpp
/// @brief The simulated robot: a unicycle (Pioneer 2DX, differential drive) with a disc footprint
///        that moves on a WorldRaster and refuses moves into obstacles, as Stage's position model.
#pragma once

#include <cstdint>

#include "hybridmap/WorldRaster.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

/// Unicycle with a disc footprint. step() integrates the commanded (v, w) exactly along the arc
/// over dt and checks the footprint against the world along the way; a move that would collide is
/// refused (the pose stays) and counted as a collision.
class Robot {
 public:
  /// Longest translation between two footprint checks along a step, metres (further limited to half
  /// the smaller pixel side and half the radius), so that no step tunnels through a thin wall.
  static constexpr double kMaxCheckSpacing = 0.05;

  /// @param[in] pose   initial pose, finite
  /// @param[in] radius footprint radius in metres, finite and > 0 (Pioneer 2DX: 0.25)
  /// @param[in] v_max  speed limit in m/s, finite and > 0
  /// @param[in] w_max  turn-rate limit in rad/s, finite and > 0
  /// @throws InvalidArgument naming the bad value.
  explicit Robot(const Pose2D& pose = Pose2D(), double radius = 0.25, double v_max = 0.5,
                 double w_max = 1.57079632679489661923);

  const Pose2D& pose() const { return pose_; }
  /// Teleports the robot (no collision check, counters unchanged); theta is wrapped to (-pi, pi].
  /// @throws InvalidArgument for a non-finite pose.
  void set_pose(const Pose2D& pose);

  double radius() const { return radius_; }
  double v_max() const { return v_max_; }
  double w_max() const { return w_max_; }

  /// Applies the command (v, w) for dt seconds: v is clamped to [-v_max, v_max], w to
  /// [-w_max, w_max], the unicycle is integrated exactly (a circular arc, or a segment when w = 0),
  /// and the disc footprint is checked at points along the path no more than the check spacing apart
  /// and at the end pose.
  /// @return true if the robot moved; false if the move was refused because it collides (the pose
  ///         is unchanged and collisions() grows by one).
  /// @throws InvalidArgument for non-finite v or w or a dt that is not finite and > 0.
  bool step(const WorldRaster& world, double v, double w, double dt);

  /// True if the footprint at the current pose meets an obstacle.
  bool in_collision(const WorldRaster& world) const;

  /// Number of refused moves so far.
  std::int64_t collisions() const { return collisions_; }
  /// Distance travelled by the disc centre over accepted moves, metres (arc length).
  double path_length() const { return path_length_; }
  /// Number of step() calls so far (accepted and refused).
  std::int64_t steps() const { return steps_; }
  /// Sets collisions, path length and step count back to zero.
  void reset_counters();

 private:
  Pose2D pose_;
  double radius_, v_max_, w_max_;
  std::int64_t collisions_ = 0;
  std::int64_t steps_ = 0;
  double path_length_ = 0.0;
};

}  // namespace hybridmap
