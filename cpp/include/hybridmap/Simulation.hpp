/// @file Simulation.hpp
/// @brief The per-step simulation loop in C++: laser -> map -> path following with VFH+ ->
///        robot, run until something needs a decision (an event), so that Python orchestrates
///        decisions and never runs per step.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "hybridmap/DenseGrid.hpp"
#include "hybridmap/LaserSimulator.hpp"
#include "hybridmap/Robot.hpp"
#include "hybridmap/SuperGrid.hpp"
#include "hybridmap/Vfh.hpp"
#include "hybridmap/Window.hpp"
#include "hybridmap/WorldRaster.hpp"

namespace hybridmap {

/// Why Simulation::run returned.
enum class SimEvent : std::uint8_t {
  StepLimit = 0,    ///< ran the steps it was asked for
  GridChanged = 1,  ///< the robot entered another grid of the super grid
  Arrived = 2,      ///< within the goal tolerance of the path's end
  ReplanDue = 3,    ///< the replan period since the path was set has passed
  NoProgress = 4,   ///< no 0.1 m of progress along the path within the stuck time
  Timeout = 5,      ///< the goal's time budget is spent
  Blocked = 6,      ///< VFH+ found no opening for half the stuck time
  CommandDone = 7,  ///< a fixed (v, w) command has run its duration
  Idle = 8,         ///< no path and no command: nothing to do
};

/// Per-stage wall time in seconds, accumulated over every step.
struct SimTimings {
  double laser = 0.0, mapping = 0.0, vfh = 0.0, robot = 0.0;
};

/// Parameters of path following.
struct FollowParams {
  double goal_tolerance = 0.25;  ///< m: arrival radius
  double lookahead = 0.6;        ///< m: the VFH+ target is the first path point this far ahead
  double replan_period = 0.0;    ///< s: raise ReplanDue this long after set_path (0: never)
  double stuck_time = 8.0;       ///< s without 0.1 m of progress -> NoProgress
  double goal_timeout = 60.0;    ///< s after set_path -> Timeout
  /// m: the target is pulled back along the path until every path point between the robot's
  /// nearest one and the target lies within this of the straight segment from the robot to it,
  /// so VFH+ never aims across a bend of the path (past the corner the path goes round);
  /// +infinity = always the lookahead point.
  double chord_tolerance = 0.07;
  /// Pass VFH+ the path points between the robot and the target as approach points
  /// (VfhPlus::compute): a clear segment to one of them is followed when the target's is not.
  bool approach = true;
};

/// Looking before a tight passage (Simulation::set_look). Where a crawl segment on the laser's
/// scan fails its check by less than the noise could explain (VfhCommand::near_miss), or VFH+
/// finds no way at all (VfhCommand::blocked: a robot wedged where it crawled in), the robot
/// stands and averages `scans` scans from that one pose (each beam's returns from its nearest
/// surface): the same beams hit the same points, so the noise falls by sqrt(scans). It then
/// steers on the averaged points (VFH+ fed them as a scan from wherever the robot is) while it
/// stays within `hop` and 20 degrees of that pose and `hop_time` of the look, and back on the
/// laser once the histogram opens (VfhCommand::shut false). The map integrates every scan.
/// Standing for a look costs no progress: the goal and no-progress clocks stand still too.
struct LookParams {
  int scans = 0;          ///< scans averaged from one pose (>= 0; 0 or 1: off)
  double hop = 0.25;      ///< m the robot drives on one averaged scan (> 0)
  double hop_time = 4.0;  ///< s at most on one averaged scan (> 0)
};

class Simulation {
 public:
  /// @param[in] world the raster (kept by reference: it must outlive the simulation)
  /// @param[in] dt simulation step, seconds (> 0)
  Simulation(const WorldRaster& world, const LaserSimulator& laser, const Robot& robot, const VfhPlus& vfh, double dt);

  /// Feed scans to a super grid through a window (the hybrid map). Pointers are kept.
  void attach_supergrid(SuperGrid* map, Window* window);
  /// Feed scans to a dense grid (the global-grid baseline). The pointer is kept.
  void attach_dense(DenseGrid* map);

  /// Follow a path of world points (k x 2, row-major) to its last point. With keep_progress the
  /// goal's time budget and best distance carry over (a replanned path to the same goal).
  void set_path(const std::vector<double>& xy, const FollowParams& params, bool keep_progress = false);
  void clear_path();
  /// Drive a fixed (v, w) for `duration` seconds (recovery), then raise CommandDone.
  void set_command(double v, double w, double duration);

  /// Steps until an event or `max_steps` steps. Each step: scan at the current pose, integrate
  /// it, check events, compute (v, w), move the robot, advance time.
  SimEvent run(std::int64_t max_steps);

  /// Looks before tight passages (LookParams). @throws InvalidArgument for bad parameters.
  void set_look(const LookParams& params);
  /// Looks taken, and steps spent standing for them.
  std::int64_t looks() const { return looks_; }
  std::int64_t look_steps() const { return look_steps_; }

  /// Keep every scan fed to the map with its pose (for a reference map built afterwards).
  void set_recording(bool on) { recording_ = on; }
  /// Recorded sensor poses (x, y, theta triples) and ranges (n_beams per scan).
  const std::vector<double>& recorded_poses() const { return rec_poses_; }
  const std::vector<double>& recorded_ranges() const { return rec_ranges_; }

  double time() const { return t_; }
  std::int64_t steps() const { return steps_; }
  const Robot& robot() const { return robot_; }
  Robot& robot() { return robot_; }
  const LaserSimulator& laser() const { return laser_; }
  const std::vector<double>& last_ranges() const { return ranges_; }
  /// Poses after every step (x, y, theta triples), starting with the initial pose.
  const std::vector<double>& trajectory() const { return traj_; }
  const SimTimings& timings() const { return timings_; }
  std::int64_t scans() const { return scans_; }
  std::int64_t blocked_steps() const { return blocked_total_; }
  GridKey current_key() const { return key_; }
  bool has_path() const { return !path_.empty(); }

 private:
  void scan_and_map();
  /// VFH+'s command for this step with looking (LookParams); `hold`: stand still for the look.
  VfhCommand steer_with_look(const Pose2D& p, double tx, double ty, bool& hold);
  void add_to_look();
  bool target(double& tx, double& ty);

  const WorldRaster& world_;
  LaserSimulator laser_;
  Robot robot_;
  VfhPlus vfh_;
  std::vector<double> approach_;  // VFH+'s approach points of this step (target())
  double dt_;
  SuperGrid* sg_ = nullptr;
  Window* window_ = nullptr;
  DenseGrid* dense_ = nullptr;
  std::vector<double> ranges_;
  std::vector<double> traj_;
  std::vector<double> path_;       // x0, y0, x1, y1, ...
  std::vector<double> remaining_;  // path length from point i to the end
  std::size_t path_index_ = 0;
  FollowParams follow_;
  double path_set_time_ = 0.0, best_dist_ = 0.0, best_time_ = 0.0, replan_from_ = 0.0;
  bool replan_raised_ = false;
  bool command_ = false;
  double cmd_v_ = 0.0, cmd_w_ = 0.0, cmd_until_ = 0.0;
  double blocked_time_ = 0.0;
  std::int64_t blocked_total_ = 0;
  double t_ = 0.0;
  std::int64_t steps_ = 0, scans_ = 0;
  GridKey key_{0, 0};
  bool key_valid_ = false;
  bool scanned_ = false;
  bool recording_ = false;
  std::vector<double> rec_poses_, rec_ranges_;
  SimTimings timings_;
  // Looking (set_look)
  enum class Look : std::uint8_t { Off, Looking, Hopping };
  LookParams look_;
  Look look_state_ = Look::Off;
  int look_n_ = 0;
  std::vector<double> look_ranges_;  // beam-major: up to `scans` returns per beam
  std::vector<int> look_cnt_;
  Pose2D look_pose_;
  bool looked_ = false;
  double look_end_t_ = 0.0;
  std::vector<double> snap_x_, snap_y_;      // world points of the averaged scan
  std::vector<double> pseudo_r_, pseudo_a_;  // those points as a scan from the robot's pose
  std::int64_t looks_ = 0, look_steps_ = 0;
};

}  // namespace hybridmap
