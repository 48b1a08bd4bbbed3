/// @file Vfh.hpp
/// @brief VFH+ obstacle avoidance (I. Ulrich and J. Borenstein, "VFH+: Reliable Obstacle
///        Avoidance for Fast Mobile Robots", ICRA 1998), driven directly by a laser scan.
///        The paper under reproduction implemented its own VFH+ (§III); this is ours.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "hybridmap/ScanIntegration.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

/// Parameters of VFH+. Angles in radians unless the name says deg; distances in metres.
struct VfhParams {
  /// Robot radius r_r (Pioneer 2DX as a disc).
  double robot_radius = 0.25;
  /// Safety distance d_s; obstacles are enlarged by r_{r+s} = robot_radius + safety_distance.
  double safety_distance = 0.1;
  /// Radius d_max of the active region: beam end points farther away are not obstacles.
  double window_radius = 2.0;
  /// Angular resolution alpha of the polar histograms, degrees; must divide 360.
  double sector_deg = 5.0;
  /// Magnitude of an obstacle point at distance d is m = c^2 (a - b d^2) with certainty c = 1
  /// per beam end point and b = (a - 1) / d_max^2, so that m(d_max) = 1 (VFH+ eq. 2); a >= 1.
  double a = 5.0;
  /// Binary histogram hysteresis (VFH+ eq. 7): a sector becomes blocked when its primary value
  /// exceeds tau_high, free when it drops below tau_low, else it keeps its previous state.
  /// Units: sums of magnitudes (one beam end point weighs between 1 and a). With the defaults a
  /// single point blocks when nearer than 1 m and a wall at the edge of the window blocks.
  double tau_low = 2.0;
  double tau_high = 4.0;
  /// s_max: a valley (opening) of more sectors than this is wide (VFH+ §4, 16 x 5 deg = 80 deg).
  int wide_valley_sectors = 16;
  /// Cost weights of a candidate direction c (VFH+ eq. 11):
  /// mu1 * D(c, target) + mu2 * D(c, heading) + mu3 * D(c, previous direction); mu1 > mu2 + mu3.
  double mu1 = 5.0;
  double mu2 = 2.0;
  double mu3 = 2.0;
  /// Speed and turn-rate limits.
  double v_max = 0.5;
  double w_max = 1.57079632679489661923;
  /// Turn rate w = turn_gain * (direction - heading), clamped to [-w_max, w_max]; 1/s, > 0.
  double turn_gain = 1.5;
  /// Above this heading error the robot turns in place (v = 0); in (0, pi].
  double turn_in_place_angle = 1.04719755119659774615;
  /// Smallest turning radius for the masked histogram (VFH+ §3). > 0: the mask uses turning
  /// circles of radius max(min_turn_radius, v_previous / w_max), as in the paper. 0 (default):
  /// a differential drive that can stop and turn in place; directions are masked only by
  /// obstacles within r_{r+s} of the robot, and a direction the circles of radius
  /// v_previous / w_max would mask is taken by stopping first (v = 0 for that step).
  double min_turn_radius = 0.0;
  /// h_m: the primary-histogram value in the heading sector at which speed falls to 0 (VFH eq.).
  double density_max = 10.0;
  /// Speed is scaled by min(1, free travel / slow_distance), where free travel is how far the
  /// robot can move straight ahead before a scan point comes within r_{r+s} of its centre; > 0.
  double slow_distance = 0.5;
  /// Speed is scaled by min(1, target distance / arrival_distance) to arrive; > 0.
  double arrival_distance = 0.3;
  /// When true, points farther than (target distance + r_{r+s}) are ignored by the histograms:
  /// the straight segment to the target keeps r_{r+s} from them, so a target just in front of a
  /// wall stays reachable. The straight-ahead slow-down still sees every point.
  bool ignore_beyond_target = true;
  /// When true, scan end points are remembered (world frame, within the window) and used while
  /// their direction lies outside the scan's field of view (VFH+ keeps obstacles in its
  /// certainty grid); the scan replaces them wherever it looks. When false (default, the
  /// design's rule), directions a 180 deg laser does not see count as free.
  bool remember_unseen = false;
  /// Narrow passages: the histogram enlarges every obstacle point over whole sectors (by
  /// asin(r_{r+s} / d)), so near clutter it can block the direction of a target that the
  /// straight segment to it keeps r_{r+s} clear of every scan point. When true (default) and the
  /// target lies in the field of view, such a segment is followed, at no more than
  /// narrow_speed. When false, the histogram alone decides (the VFH+ paper).
  bool follow_clear_segment = true;
  /// Speed cap (m/s) while following a clear segment through a blocked direction; > 0.
  double narrow_speed = 0.2;
  /// The clear segment is a last resort: taken only when VFH+'s best opening deviates from the
  /// target direction by more than this (rad, in [0, pi]; 45 deg), or there is none. Narrow gaps
  /// of one or two sectors open and close as the robot turns, and VFH+ alone then turns back
  /// and forth between such a gap and a wide opening off to the side.
  double segment_deviation = 0.78539816339744830962;
  /// Hysteresis of the clear-segment rule: a segment is taken when it keeps r_{r+s} from every
  /// point, and while the previous step followed one it is kept as long as it keeps
  /// r_r + segment_hold * d_s (in [0, 1]; 1 = no hysteresis). Without it a passage that is clear
  /// by about r_{r+s} opens and closes with every scan, and the robot turns back and forth.
  double segment_hold = 0.5;
  /// Crawling through gaps between 2 r_r and 2 r_{r+s}: a segment is taken when it keeps
  /// r_r + segment_take * d_s from every point (in [0, 1]; 1 = the full r_{r+s}), the robot
  /// drives it at no more than crawl_speed while it is tighter than r_{r+s}, and its free
  /// travel ahead is measured with the radius the segment keeps. The disc fits; the safety
  /// distance becomes a speed limit instead of a wall.
  double segment_take = 1.0;
  double crawl_speed = 0.1;  ///< m/s, > 0
  /// Two-segment ways through narrow passages (m, >= 0; 0 = off). When no segment to the target
  /// or an approach point is clear, the robot follows a clear segment to a via
  /// point within this distance (and the target's) from which the segment to the target or one
  /// of up to four approach points keeps the clearance too: the shortest such way over a 5 cm
  /// lattice, the previous via point kept while it stays valid. A gap the robot must enter at an
  /// angle (a door, then an obstacle just beyond it) is crossed along a straight line through it.
  double via_radius = 0.0;
  /// Escape from a wedge (m, >= 0; 0 = off; needs segment_take < 1). A robot inside the safety
  /// band, nearer than r_{r+s} to scan points on both sides, has no opening in the histogram, and
  /// when no segment to the target, an approach point or a via point is clear it would stand
  /// there until the caller gives up. It then follows, at crawl_speed, the segment of this
  /// length in the least-cost direction (VFH+ eq. 11) that the crawling check accepts: it keeps
  /// r_r + segment_take * d_s from every point, except that it may pass a point nearer than that
  /// as long as it gets no nearer to it than the robot already is. It only turns (v = 0) until it
  /// faces that direction, and drives only along a heading whose own segment passes the check.
  /// The direction is kept from step to step while its segment stays clear.
  double escape_distance = 0.0;
  /// The escape starts only after this many consecutive steps (compute() calls) without an
  /// opening or a clear segment (>= 0): a robot blocked for a moment turns towards its target, or
  /// its caller recovers, as without it; one that stays blocked leaves.
  int escape_after = 0;
  /// A segment to the target or an approach point that fails the crawl check by less than this
  /// (m, >= 0: its nearest point lies within `near_miss` inside the clearance it must keep) is
  /// reported in VfhCommand::near_miss: with range noise it may be clear. 0: never reported.
  double near_miss = 0.0;

  /// b = (a - 1) / window_radius^2 (VFH+ eq. 2 with a - b d_max^2 = 1).
  double b() const { return (a - 1.0) / (window_radius * window_radius); }
  /// @throws InvalidArgument naming the first bad field and what is accepted.
  void validate() const;
};

/// Output of one VFH+ step.
struct VfhCommand {
  double v = 0.0;         ///< forward speed, m/s, in [0, v_max] (never backwards)
  double w = 0.0;         ///< turn rate, rad/s, in [-w_max, w_max]; positive = left
  bool blocked = false;   ///< no opening in the masked histogram and no escape: v = 0, turning to the target side
  bool escaping = false;  ///< no opening, but an escape segment (VfhParams::escape_distance) is followed
  /// The way to the target is shut in the histogram: it had no opening, or its best one led
  /// more than segment_deviation away from the target; the clear-segment rule decided (a
  /// passage tighter than r_{r+s} on the way, or the robot in one).
  bool shut = false;
  /// A segment to the target or an approach point failed the crawl check by less than
  /// VfhParams::near_miss (and none was clear).
  bool near_miss = false;
  double direction = 0.0;  ///< chosen steering direction (world, rad, in (-pi, pi]); target direction when blocked
  double obstacle_distance = 0.0;  ///< nearest scan point (m), +infinity when no beam returned
};

/// VFH+ with state: the previous binary histogram (hysteresis), the previous direction (cost
/// term mu3), the previous speed (turning radius of the mask) and turn sense, and remembered
/// obstacle points for directions outside the laser's field of view. VFH+ builds its histograms
/// from a certainty grid that keeps what left the sensor's view; the memory plays that part.
///
/// Per step (VFH+ §2-4), all histograms in world-fixed sectors k (centre k * alpha):
/// 1. Primary polar histogram: each obstacle point i at distance d_i <= d_max (beam end points
///    below max range, plus remembered points outside the field of view) adds m_i = a - b d_i^2
///    to every sector whose angular interval meets [beta_i - gamma_i, beta_i + gamma_i],
///    gamma_i = asin(r_{r+s} / d_i) (pi/2 when d_i <= r_{r+s}). Beams at max range, NaN,
///    infinite or <= 0 are no obstacle; a direction neither seen nor remembered counts as free.
///    The field of view is [min, max] of the beam angles wrapped to (-pi, pi].
/// 2. Binary histogram by hysteresis on the previous one (tau_low, tau_high).
/// 3. Masked histogram: obstacles within r + r_{r+s} of the right/left turning circle centres
///    limit the reachable directions to [phi_right, phi_left] around the heading; radius
///    r = max(min_turn_radius, v_prev / w_max), or r = 0 for a robot that turns in place
///    (min_turn_radius = 0), which instead stops (v = 0) when its choice is masked at speed.
/// 4. Valleys = runs of free masked sectors. Narrow (<= s_max sectors): candidate at the centre;
///    wide: candidates s_max / 2 sectors inside each border, plus the target direction if it lies
///    between them; no blocked sector at all: the target direction.
/// 5. The candidate of least cost is the direction; w = clamp(turn_gain * error) (beyond 150 deg
///    of error the previous turn sense is kept, so the robot does not flip at +-180); v = 0 when
///    |error| > turn_in_place_angle, else v = v_max (1 - min(h_c, h_m) / h_m) (1 - |w| / w_max)
///    scaled down near obstacles ahead (slow_distance) and near the target (arrival_distance).
class VfhPlus {
 public:
  /// @throws InvalidArgument for invalid params.
  explicit VfhPlus(const VfhParams& params = VfhParams());

  /// One VFH+ step.
  /// @param[in] pose     robot (and laser) pose, world frame
  /// @param[in] scan     ranges and beam angles relative to the heading; max_range > 0
  /// @param[in] target_x target in the world frame
  /// @param[in] target_y
  /// @return the command; see VfhCommand.
  /// @throws InvalidArgument for a non-finite pose or target, non-finite beam angles or max_range <= 0.
  VfhCommand compute(const Pose2D& pose, const ScanView& scan, double target_x, double target_y);
  /// compute() with approach points (world x, y pairs, row-major): when the clear-segment rule
  /// would be tried but the segment to the target is not clear, the segments to these points
  /// are tried in turn, and the first clear one is followed instead. A caller following a path
  /// passes the path points between the robot and the target: a robot beside a door the path
  /// goes through straight gets onto the path in front of it first (the segment from beside
  /// the door to the target beyond it brushes the jamb). Points at the robot are skipped.
  VfhCommand compute(const Pose2D& pose, const ScanView& scan, double target_x, double target_y,
                     const std::vector<double>& approach);

  /// compute() over vectors of ranges and angles (equal lengths).
  VfhCommand compute(const Pose2D& pose, const std::vector<double>& ranges, const std::vector<double>& angles,
                     double max_range, double target_x, double target_y);

  /// Forgets the previous binary histogram, direction, speed and remembered points.
  void reset();

  /// Number of remembered obstacle points (see VfhParams::remember_unseen).
  std::size_t memory_size() const { return mem_x_.size(); }

  const VfhParams& params() const { return params_; }
  /// Number of sectors n = 360 / sector_deg.
  int sectors() const { return n_; }
  /// World angle of the centre of sector k, in (-pi, pi].
  double sector_angle(int k) const;
  /// Sector containing a world angle.
  int sector_of(double angle) const;

  /// Histograms of the last compute(), indexed by sector: primary values, binary (1 = blocked),
  /// masked (1 = blocked or unreachable).
  const std::vector<double>& primary_histogram() const { return primary_; }
  const std::vector<std::uint8_t>& binary_histogram() const { return binary_; }
  const std::vector<std::uint8_t>& masked_histogram() const { return masked_; }

 private:
  VfhParams params_;
  int n_;
  double alpha_;
  std::vector<double> primary_;
  std::vector<std::uint8_t> binary_;
  std::vector<std::uint8_t> masked_;
  std::vector<double> px_, py_, pr_;  // obstacle points of this step: offsets from the robot (world
                                      // axes) and directions relative to the heading
  std::vector<double> beam_angles_, beam_rel_, beam_cos_, beam_sin_;  // cached beam trigonometry
  struct ViaPoint {
    double x, y, r, angle;  // offset from the robot (world axes), its length and direction
  };
  std::vector<ViaPoint> via_lattice_;                      // within via_radius, built once
  std::vector<double> via_w_;                              // via points of a step (scratch)
  std::vector<int> via_first_;                             // (scratch)
  std::vector<std::pair<double, std::size_t>> via_order_;  // (scratch)
  double via_x_ = 0.0, via_y_ = 0.0;                       // the previous via point, world
  bool has_via_ = false;
  std::vector<double> mem_x_, mem_y_;  // remembered points, world coordinates, oldest first
  bool has_previous_ = false;
  double previous_direction_ = 0.0;
  double previous_v_ = 0.0;
  double previous_w_ = 0.0;
  bool previous_narrow_ = false;  // the previous step followed a clear segment
  bool previous_escape_ = false;  // the previous step escaped a wedge (in previous_direction_)
  int blocked_run_ = 0;           // consecutive steps without an opening or a clear segment
};

}  // namespace hybridmap
