#include "hybridmap/Vfh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "hybridmap/Angles.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

constexpr double kViaStep = 0.05;      // m, lattice of via points (VfhParams::via_radius)
constexpr double kViaMin = 0.1;        // m, a via point nearer than this counts as reached
constexpr std::size_t kViaEnds = 4;    // approach points a via point may lead to, beside the target
constexpr double kCentreStep = 0.005;  // m, sideways steps of a near-missed segment's end (near_miss)
constexpr int kCentreSteps = 6;        // ... up to 3 cm each side

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Heading errors beyond this keep the previous turning sense (150 deg).
constexpr double kReverseTurnAngle = 5.0 * kPi / 6.0;
/// Bound on remembered obstacle points.
constexpr std::size_t kMaxMemory = 8192;

double angle_distance(double a, double b) { return std::abs(wrap_angle(a - b)); }

int positive_mod(long long k, int n) {
  long long m = k % n;
  return static_cast<int>(m < 0 ? m + n : m);
}

bool finite_positive(double x) { return std::isfinite(x) && x > 0.0; }

}  // namespace

void VfhParams::validate() const {
  require(finite_positive(robot_radius), "robot_radius", robot_radius, "a finite distance > 0 (m)");
  require(std::isfinite(safety_distance) && safety_distance >= 0.0, "safety_distance", safety_distance,
          "a finite distance >= 0 (m)");
  require(std::isfinite(window_radius) && window_radius > robot_radius + safety_distance, "window_radius",
          window_radius, "a finite distance > robot_radius + safety_distance (m)");
  const double n = 360.0 / sector_deg;
  require(std::isfinite(sector_deg) && sector_deg > 0.0 && sector_deg <= 45.0 && std::abs(n - std::round(n)) < 1e-9 * n,
          "sector_deg", sector_deg, "a divisor of 360 in (0, 45] degrees");
  require(std::isfinite(a) && a >= 1.0, "a", a, "a finite magnitude >= 1");
  require(std::isfinite(tau_low) && tau_low >= 0.0, "tau_low", tau_low, "a finite value >= 0");
  require(std::isfinite(tau_high) && tau_high >= tau_low, "tau_high", tau_high, "a finite value >= tau_low");
  require(wide_valley_sectors >= 1, "wide_valley_sectors", wide_valley_sectors, "an integer >= 1 (sectors)");
  require(std::isfinite(mu2) && mu2 >= 0.0, "mu2", mu2, "a finite weight >= 0");
  require(std::isfinite(mu3) && mu3 >= 0.0, "mu3", mu3, "a finite weight >= 0");
  require(std::isfinite(mu1) && mu1 > mu2 + mu3, "mu1", mu1, "a finite weight > mu2 + mu3 (VFH+ goal-oriented)");
  require(finite_positive(v_max), "v_max", v_max, "a finite speed > 0 (m/s)");
  require(finite_positive(w_max), "w_max", w_max, "a finite turn rate > 0 (rad/s)");
  require(finite_positive(turn_gain), "turn_gain", turn_gain, "a finite gain > 0 (1/s)");
  require(std::isfinite(turn_in_place_angle) && turn_in_place_angle > 0.0 && turn_in_place_angle <= kPi,
          "turn_in_place_angle", turn_in_place_angle, "an angle in (0, pi] (rad)");
  require(std::isfinite(min_turn_radius) && min_turn_radius >= 0.0, "min_turn_radius", min_turn_radius,
          "a finite radius >= 0 (m)");
  require(finite_positive(density_max), "density_max", density_max, "a finite value > 0");
  require(finite_positive(slow_distance), "slow_distance", slow_distance, "a finite distance > 0 (m)");
  require(finite_positive(arrival_distance), "arrival_distance", arrival_distance, "a finite distance > 0 (m)");
  require(finite_positive(narrow_speed), "narrow_speed", narrow_speed, "a finite speed > 0 (m/s)");
  require(std::isfinite(segment_deviation) && segment_deviation >= 0.0 && segment_deviation <= kPi, "segment_deviation",
          segment_deviation, "an angle in [0, pi] (rad)");
  require(segment_hold >= 0.0 && segment_hold <= 1.0, "segment_hold", segment_hold, "a fraction in [0, 1]");
  require(segment_take >= 0.0 && segment_take <= 1.0, "segment_take", segment_take, "a fraction in [0, 1]");
  require(finite_positive(crawl_speed), "crawl_speed", crawl_speed, "a finite speed > 0 (m/s)");
  require(std::isfinite(via_radius) && via_radius >= 0.0, "via_radius", via_radius, "a finite distance >= 0 (m)");
  require(std::isfinite(escape_distance) && escape_distance >= 0.0, "escape_distance", escape_distance,
          "a finite distance >= 0 (m)");
  require(escape_after >= 0, "escape_after", escape_after, "a number of steps >= 0");
  require(std::isfinite(near_miss) && near_miss >= 0.0, "near_miss", near_miss, "a finite distance >= 0 (m)");
}

VfhPlus::VfhPlus(const VfhParams& params) : params_(params) {
  params_.validate();
  // The via points' lattice within via_radius, beyond kViaMin, row by row (see via_search).
  const int m = static_cast<int>(std::floor(params_.via_radius / kViaStep));
  for (int a = -m; a <= m; ++a)
    for (int c = -m; c <= m; ++c) {
      const double wx = a * kViaStep, wy = c * kViaStep, r = std::hypot(wx, wy);
      if (r > kViaMin && r <= params_.via_radius) via_lattice_.push_back({wx, wy, r, std::atan2(wy, wx)});
    }
  n_ = static_cast<int>(std::lround(360.0 / params_.sector_deg));
  alpha_ = kTwoPi / n_;
  primary_.assign(static_cast<std::size_t>(n_), 0.0);
  binary_.assign(static_cast<std::size_t>(n_), 0);
  masked_.assign(static_cast<std::size_t>(n_), 0);
}

void VfhPlus::reset() {
  std::fill(primary_.begin(), primary_.end(), 0.0);
  std::fill(binary_.begin(), binary_.end(), 0);
  std::fill(masked_.begin(), masked_.end(), 0);
  has_previous_ = false;
  previous_direction_ = 0.0;
  previous_v_ = 0.0;
  previous_w_ = 0.0;
  previous_narrow_ = false;
  previous_escape_ = false;
  blocked_run_ = 0;
  has_via_ = false;
  mem_x_.clear();
  mem_y_.clear();
}

double VfhPlus::sector_angle(int k) const { return wrap_angle(alpha_ * positive_mod(k, n_)); }

int VfhPlus::sector_of(double angle) const {
  return positive_mod(static_cast<long long>(std::floor(wrap_positive(angle) / alpha_ + 0.5)), n_);
}

VfhCommand VfhPlus::compute(const Pose2D& pose, const std::vector<double>& ranges, const std::vector<double>& angles,
                            double max_range, double target_x, double target_y) {
  if (ranges.size() != angles.size()) {
    std::ostringstream os;
    os << "scan has " << ranges.size() << " ranges for " << angles.size()
       << " beam angles; accepted: one range per beam";
    throw InvalidArgument(os.str());
  }
  ScanView scan;
  scan.ranges = ranges.data();
  scan.angles = angles.data();
  scan.size = ranges.size();
  scan.max_range = max_range;
  return compute(pose, scan, target_x, target_y);
}

VfhCommand VfhPlus::compute(const Pose2D& pose, const ScanView& scan, double target_x, double target_y) {
  static const std::vector<double> none;
  return compute(pose, scan, target_x, target_y, none);
}

VfhCommand VfhPlus::compute(const Pose2D& pose, const ScanView& scan, double target_x, double target_y,
                            const std::vector<double>& approach) {
  if (approach.size() % 2 != 0) {
    std::ostringstream os;
    os << "approach has " << approach.size() << " values; accepted: x, y pairs";
    throw InvalidArgument(os.str());
  }
  for (double v : approach)
    if (!std::isfinite(v)) throw InvalidArgument("approach holds a non-finite value; accepted: finite x, y (m)");
  validate_scan(pose, scan, InvalidBeams::Drop);
  if (!(std::isfinite(target_x) && std::isfinite(target_y))) {
    std::ostringstream os;
    os << "target = (" << target_x << ", " << target_y << ") is invalid; accepted: finite x, y (m)";
    throw InvalidArgument(os.str());
  }
  const VfhParams& P = params_;
  const double theta = wrap_angle(pose.theta);
  const double rs = P.robot_radius + P.safety_distance;
  const double b = P.b();
  const double tdx = target_x - pose.x, tdy = target_y - pose.y;
  const double target_distance = std::hypot(tdx, tdy);
  const double target_dir = target_distance > 0.0 ? std::atan2(tdy, tdx) : theta;
  const double reach = P.ignore_beyond_target ? std::min(P.window_radius, target_distance + rs) : P.window_radius;
  if (!has_previous_) previous_direction_ = theta;

  VfhCommand cmd;
  cmd.obstacle_distance = kInf;

  // 1. Primary polar histogram (VFH+ eqs. 2-6) and the straight-ahead free travel, from the
  //    scan's end points plus remembered points in directions the scan does not cover.
  std::fill(primary_.begin(), primary_.end(), 0.0);
  px_.clear();
  py_.clear();
  pr_.clear();
  double free_travel = kInf;
  // Free travel with the radius a narrow passage keeps (crawling: see VfhParams::segment_take).
  const double r_crawl = P.robot_radius + P.segment_take * P.safety_distance;
  double crawl_travel = kInf;
  const double st = std::sin(theta), ct = std::cos(theta);
  // One obstacle point: offset (dx, dy) from the robot in world axes, distance d, direction rel
  // relative to the heading with its cosine and sine.
  auto add_point = [&](double dx, double dy, double d, double rel, double cr, double sr) {
    const double fx = d * cr, fy = d * sr;  // robot frame
    if (fx > 0.0 && std::abs(fy) < rs) free_travel = std::min(free_travel, fx - std::sqrt(rs * rs - fy * fy));
    if (fx > 0.0 && std::abs(fy) < r_crawl)
      crawl_travel = std::min(crawl_travel, fx - std::sqrt(r_crawl * r_crawl - fy * fy));
    if (d > reach) return;
    const double beta = theta + rel;
    px_.push_back(dx);
    py_.push_back(dy);
    pr_.push_back(rel);
    const double m = P.a - b * d * d;
    const double gamma = d <= rs ? 0.5 * kPi : std::asin(rs / d);
    // Sectors whose interval [k alpha - alpha/2, k alpha + alpha/2] meets [beta - gamma, beta + gamma].
    const long long k_lo = static_cast<long long>(std::ceil((beta - gamma) / alpha_ - 0.5));
    const long long k_hi = static_cast<long long>(std::floor((beta + gamma) / alpha_ + 0.5));
    if (k_hi - k_lo + 1 >= n_) {
      for (double& h : primary_) h += m;
    } else {
      int k = positive_mod(k_lo, n_);
      for (long long c = k_hi - k_lo + 1; c > 0; --c) {
        primary_[k] += m;
        if (++k == n_) k = 0;
      }
    }
  };
  // Beam directions rarely change between calls: their cosines and sines are cached.
  if (beam_angles_.size() != scan.size || !std::equal(beam_angles_.begin(), beam_angles_.end(), scan.angles)) {
    beam_angles_.assign(scan.angles, scan.angles + scan.size);
    beam_rel_.resize(scan.size);
    beam_cos_.resize(scan.size);
    beam_sin_.resize(scan.size);
    for (std::size_t i = 0; i < scan.size; ++i) {
      beam_rel_[i] = wrap_angle(scan.angles[i]);
      beam_cos_[i] = std::cos(beam_rel_[i]);
      beam_sin_[i] = std::sin(beam_rel_[i]);
    }
  }
  double fov_lo = kInf, fov_hi = -kInf;  // directions the scan covers, relative to the heading
  for (std::size_t i = 0; i < scan.size; ++i) {
    fov_lo = std::min(fov_lo, beam_rel_[i]);
    fov_hi = std::max(fov_hi, beam_rel_[i]);
  }
  if (P.remember_unseen) {
    // Remembered points outside the field of view stay (the world is static); those inside it are
    // replaced by what the scan sees now. Points beyond the window are forgotten.
    // In view or not from the robot-frame components, by the sides of the view's boundary
    // directions (no trigonometry for the points the scan replaces).
    std::size_t kept = 0;
    const double clo = std::cos(fov_lo), slo = std::sin(fov_lo), chi = std::cos(fov_hi), shi = std::sin(fov_hi);
    const bool convex_view = fov_hi - fov_lo <= kPi;
    const double r2 = P.window_radius * P.window_radius;
    for (std::size_t i = 0; i < mem_x_.size(); ++i) {
      const double dx = mem_x_[i] - pose.x, dy = mem_y_[i] - pose.y;
      const double d2 = dx * dx + dy * dy;
      if (d2 > r2 || d2 <= 0.0) continue;
      const double fx = dx * ct + dy * st, fy = dy * ct - dx * st;  // robot frame
      const double d = std::sqrt(d2), eps = 1e-9 * d;
      const bool after_lo = clo * fy - slo * fx >= -eps;   // counter-clockwise of the right edge
      const bool before_hi = fx * shi - fy * chi >= -eps;  // clockwise of the left edge
      if (convex_view ? (after_lo && before_hi) : (after_lo || before_hi)) continue;
      add_point(dx, dy, d, std::atan2(fy, fx), fx / d, fy / d);
      mem_x_[kept] = mem_x_[i];
      mem_y_[kept] = mem_y_[i];
      ++kept;
    }
    mem_x_.resize(kept);
    mem_y_.resize(kept);
  }
  for (std::size_t i = 0; i < scan.size; ++i) {
    const double d = scan.ranges[i];
    if (!beam_valid(d) || d >= scan.max_range) continue;
    cmd.obstacle_distance = std::min(cmd.obstacle_distance, d);
    const double cr = beam_cos_[i], sr = beam_sin_[i];
    const double dx = d * (ct * cr - st * sr), dy = d * (st * cr + ct * sr);
    add_point(dx, dy, d, beam_rel_[i], cr, sr);
    if (P.remember_unseen && d <= P.window_radius) {
      mem_x_.push_back(pose.x + dx);
      mem_y_.push_back(pose.y + dy);
    }
  }
  if (mem_x_.size() > kMaxMemory) {  // oldest first: keep the newest kMaxMemory points
    const std::size_t drop = mem_x_.size() - kMaxMemory;
    mem_x_.erase(mem_x_.begin(), mem_x_.begin() + static_cast<std::ptrdiff_t>(drop));
    mem_y_.erase(mem_y_.begin(), mem_y_.begin() + static_cast<std::ptrdiff_t>(drop));
  }
  free_travel = std::max(0.0, free_travel);
  crawl_travel = std::max(0.0, crawl_travel);

  // 2. Binary histogram with hysteresis (VFH+ eq. 7).
  for (int k = 0; k < n_; ++k) {
    const double h = primary_[k];
    if (h > P.tau_high) {
      binary_[k] = 1;
    } else if (h < P.tau_low) {
      binary_[k] = 0;
    }  // else: keep the previous state
  }

  // 3. Masked histogram (VFH+ §3): obstacles on the turning circles limit the directions.
  //    A robot that can turn in place (min_turn_radius = 0) can always stop first, so the
  //    directions it may choose are masked with its own radius only (circles of radius 0), and
  //    a choice that the circles of its current speed (radius v_prev / w_max) would mask makes
  //    it stop this step (v = 0) and turn in place. With min_turn_radius > 0 the mask uses
  //    max(min_turn_radius, v_prev / w_max), as in the paper.
  const bool turns_in_place = P.min_turn_radius <= 0.0;
  const double speed_radius = std::max(P.min_turn_radius, previous_v_ / P.w_max);
  auto turning_limits = [&](double radius, double& phi_right, double& phi_left) {
    const double rcx = radius * st, rcy = -radius * ct;  // right turning-circle centre
    const double lcx = -radius * st, lcy = radius * ct;  // left turning-circle centre
    const double reach2 = (radius + rs) * (radius + rs);
    phi_right = -kPi;  // relative to the heading; -pi / +pi = no limit
    phi_left = kPi;
    for (std::size_t i = 0; i < px_.size(); ++i) {
      const double rel = pr_[i];
      if (rel < 0.0) {
        if (rel > phi_right) {
          const double dx = px_[i] - rcx, dy = py_[i] - rcy;
          if (dx * dx + dy * dy < reach2) phi_right = rel;
        }
      } else if (rel < phi_left) {
        const double dx = px_[i] - lcx, dy = py_[i] - lcy;
        if (dx * dx + dy * dy < reach2) phi_left = rel;
      }
    }
  };
  const double half = 0.5 * alpha_;
  auto beyond_limits = [&](double rel_lo, double rel_hi, double phi_right, double phi_left) {
    return (phi_right > -kPi && rel_lo < phi_right) || (phi_left < kPi && rel_hi > phi_left);
  };
  double mask_right = -kPi, mask_left = kPi;
  turning_limits(turns_in_place ? 0.0 : speed_radius, mask_right, mask_left);
  double speed_right = mask_right, speed_left = mask_left;
  if (turns_in_place && speed_radius > 0.0) turning_limits(speed_radius, speed_right, speed_left);
  int free_count = 0;
  for (int k = 0; k < n_; ++k) {
    const double rel = wrap_angle(alpha_ * k - theta);
    masked_[k] = (binary_[k] != 0 || beyond_limits(rel - half, rel + half, mask_right, mask_left)) ? 1 : 0;
    free_count += masked_[k] == 0 ? 1 : 0;
  }

  // 3b. A narrow passage (see VfhParams::follow_clear_segment), as a last resort: the histogram
  //     offers no opening within segment_deviation of the target, the target direction is blocked in it,
  //     but the laser sees the straight segment to the target keep r_{r+s} from every scan point.
  //     Only for a target near enough that every point that could come within r_{r+s} of the
  //     segment is among the histogram's points (within the reach). When the target's segment is
  //     not clear, the segments to the approach points are tried in turn (the path points before
  //     the target).
  bool crawling = false;            // the followed segment is tighter than r_{r+s}
  double segment_dir = target_dir;  // the direction of the segment taken
  bool to_approach = false;         // ... to an approach point, not to the target
  const double take = P.robot_radius + P.segment_take * P.safety_distance;
  const double keep = previous_narrow_ ? std::min(take, P.robot_radius + P.segment_hold * P.safety_distance) : take;
  const bool relaxed = P.segment_take < 1.0;
  // Whether the segment from (ax, ay) to (bx, by) (offsets from the robot, both ends within the
  // reach) keeps `keep` from every point; `tightest` is its smallest squared distance to one.
  // `from_robot`: the segment starts at the robot, and crawling, a point nearer than `keep`
  // blocks only a segment that comes closer to it than the robot already is (a robot inside a
  // tight gap can always leave it).
  auto clear_segment_keeping = [&](double ax, double ay, double bx, double by, bool from_robot, double clearance,
                                   double& tightest) {
    const double length = std::hypot(bx - ax, by - ay);
    if (length <= 0.0 || std::max(std::hypot(ax, ay), std::hypot(bx, by)) + rs > reach + 1e-9) return false;
    const double ux = (bx - ax) / length, uy = (by - ay) / length;
    const bool relax = from_robot && relaxed;
    tightest = kInf;
    for (std::size_t i = 0; i < px_.size(); ++i) {
      const double qx = px_[i] - ax, qy = py_[i] - ay;
      const double along = std::clamp(qx * ux + qy * uy, 0.0, length);
      const double ex = qx - along * ux, ey = qy - along * uy;
      const double e2 = ex * ex + ey * ey;
      if (e2 < clearance * clearance && !(relax && e2 >= qx * qx + qy * qy - 1e-12)) return false;
      tightest = std::min(tightest, e2);
    }
    return true;
  };
  auto clear_segment = [&](double ax, double ay, double bx, double by, bool from_robot, double& tightest) {
    return clear_segment_keeping(ax, ay, bx, by, from_robot, keep, tightest);
  };
  auto clear_to = [&](double sx, double sy, double& tightest) {
    return clear_segment(0.0, 0.0, sx, sy, true, tightest);
  };
  // The segment to (sx, sy) is in the field of view and clear.
  auto take_segment = [&](double sx, double sy, double& tightest) {
    const double rel = wrap_angle(std::atan2(sy, sx) - theta);
    return rel >= fov_lo && rel <= fov_hi && clear_to(sx, sy, tightest);
  };
  // A two-segment way (VfhParams::via_radius): the robot follows a clear segment to a via point
  // w from which the segment to the target, or to one of the approach points, is clear too; the
  // shortest such way over a lattice of via points, the previous step's via point first.
  auto via_search = [&](std::size_t n_points) {
    const double R = std::min(P.via_radius, target_distance);
    if (R <= kViaMin) return false;
    // Ends: the target, then up to kViaEnds approach points spread over the list (farthest first).
    double ends[2 * (kViaEnds + 1)];
    std::size_t n_ends = 0;
    ends[n_ends++] = tdx;
    ends[n_ends++] = tdy;
    const std::size_t n_app = n_points - 1;
    for (std::size_t e = 0; e < std::min<std::size_t>(kViaEnds, n_app); ++e) {
      const std::size_t j = n_app <= kViaEnds ? e : e * n_app / kViaEnds;
      ends[n_ends++] = approach[2 * j] - pose.x;
      ends[n_ends++] = approach[2 * j + 1] - pose.y;
    }
    // A via way exists only where no direct segment keeps r_{r+s}: crawled. The robot heads
    // off the way to the target, so the heading check applies as towards an approach point.
    auto take_via = [&](double wx, double wy) {
      segment_dir = std::atan2(wy, wx);
      to_approach = true;
      crawling = relaxed;
      via_x_ = pose.x + wx;
      via_y_ = pose.y + wy;
      has_via_ = true;
      return true;
    };
    double tightest = kInf, unused = kInf;
    auto clear_on = [&](double wx, double wy, double ex, double ey) {
      return clear_segment(wx, wy, ex, ey, false, unused);
    };
    if (has_via_ && previous_narrow_) {
      const double wx = via_x_ - pose.x, wy = via_y_ - pose.y;
      if (std::hypot(wx, wy) > kViaMin && take_segment(wx, wy, tightest))
        for (std::size_t e = 0; e < n_ends; e += 2)
          if (clear_on(wx, wy, ends[e], ends[e + 1])) return take_via(wx, wy);
    }
    has_via_ = false;
    // The lattice points within R in the field of view (the lattice is built once, in order).
    via_w_.clear();
    for (const ViaPoint& q : via_lattice_) {
      if (q.r > R) continue;
      const double rel = wrap_angle(q.angle - theta);
      if (rel < fov_lo || rel > fov_hi) continue;
      via_w_.push_back(q.x);
      via_w_.push_back(q.y);
    }
    const std::size_t n_w = via_w_.size() / 2;
    via_first_.assign(n_w, -1);  // the segment from the robot: -1 not checked, 0 blocked, 1 clear
    for (std::size_t e = 0; e < n_ends; e += 2) {
      const double ex = ends[e], ey = ends[e + 1];
      via_order_.clear();
      for (std::size_t k = 0; k < n_w; ++k) {
        const double wx = via_w_[2 * k], wy = via_w_[2 * k + 1];
        via_order_.emplace_back(std::hypot(wx, wy) + std::hypot(ex - wx, ey - wy), k);
      }
      std::sort(via_order_.begin(), via_order_.end());
      for (const auto& [cost, k] : via_order_) {
        const double wx = via_w_[2 * k], wy = via_w_[2 * k + 1];
        if (via_first_[k] < 0) via_first_[k] = clear_to(wx, wy, tightest) ? 1 : 0;
        if (via_first_[k] == 0 || !clear_on(wx, wy, ex, ey)) continue;
        return take_via(wx, wy);
      }
    }
    return false;
  };
  // Whether the segment from the robot to (sx, sy), which failed the crawl check, fails it only
  // by points less than near_miss inside `keep`: in view, and clear at keep - near_miss.
  auto missed_by_little = [&](double sx, double sy) {
    const double rel = wrap_angle(std::atan2(sy, sx) - theta);
    double unused = kInf;
    return rel >= fov_lo && rel <= fov_hi &&
           clear_segment_keeping(0.0, 0.0, sx, sy, true, std::max(0.0, keep - P.near_miss), unused);
  };
  auto segment_clear = [&]() {
    const double target_rel = wrap_angle(target_dir - theta);
    if (!P.follow_clear_segment || target_distance <= 0.0 || target_rel < fov_lo || target_rel > fov_hi ||
        masked_[static_cast<std::size_t>(sector_of(target_dir))] == 0)
      return false;
    // The target, then the approach points in turn.
    const std::size_t n_points = 1 + approach.size() / 2;
    for (std::size_t j = 0; j < n_points; ++j) {
      double sx = j == 0 ? tdx : approach[2 * j - 2] - pose.x;
      double sy = j == 0 ? tdy : approach[2 * j - 1] - pose.y;
      if (j > 0 && std::hypot(sx, sy) < 1e-6) continue;
      double tightest = kInf;
      bool centred = false;
      if (!take_segment(sx, sy, tightest)) {
        if (P.near_miss <= 0.0 || !missed_by_little(sx, sy)) continue;
        cmd.near_miss = true;
        // Centring: a gap with millimetres to spare is missed by a segment aimed a little to
        // one side (path points lie on cell centres). Its end is turned about the robot by
        // kCentreStep steps sideways (its distance kept: the reach), up to kCentreSteps,
        // nearest first; the first clear one is followed.
        const double len = std::hypot(sx, sy);
        for (int k = 1; !centred && k <= kCentreSteps; ++k) {
          for (const double side : {1.0, -1.0}) {
            const double turn = side * k * kCentreStep / len, c = std::cos(turn), sn = std::sin(turn);
            const double ox = c * sx - sn * sy, oy = sn * sx + c * sy;
            if (take_segment(ox, oy, tightest)) {
              sx = ox;
              sy = oy;
              centred = true;
              break;
            }
          }
        }
        if (!centred) continue;
      }
      crawling = relaxed && tightest < rs * rs;
      segment_dir = std::atan2(sy, sx);
      // (a centred segment has millimetres to spare: the heading must pass its check too)
      to_approach = j > 0 || centred;
      has_via_ = false;
      return true;
    }
    return via_search(n_points);
  };
  // Through a narrow passage the robot heads along the clear segment taken (see step 5).
  bool narrow = free_count == 0 && segment_clear();
  cmd.shut = free_count == 0;
  // 3c. Wedged (VfhParams::escape_distance): no opening and no segment to the target, an approach
  //     point or a via point is clear, and so for more than escape_after steps in a row. The
  //     least-cost direction whose segment passes the crawling check from the robot (it gets no
  //     nearer to a point inside the band than the robot already is) is followed: turning in
  //     place until the robot faces it, then at crawl speed along a heading whose own segment
  //     passes the check. The escape goes on while there is no way (the count runs on).
  // VFH+ eq. 11: the cost of steering in direction c.
  auto direction_cost = [&](double c) {
    return P.mu1 * angle_distance(c, target_dir) + P.mu2 * angle_distance(c, theta) +
           P.mu3 * angle_distance(c, previous_direction_);
  };
  // The heading error towards `direction`; near +-180 deg the shorter way flips with small changes
  // of the direction, so the robot keeps turning the way the previous step turned.
  auto steering_error = [&](double direction) {
    double err = wrap_angle(direction - theta);
    if (std::abs(err) > kReverseTurnAngle && previous_w_ * err < 0.0) err -= std::copysign(kTwoPi, err);
    return err;
  };
  // The state the next step reads, from a command that moves or turns (not a blocked one).
  auto remember = [&](bool followed_segment, bool escaped) {
    has_previous_ = true;
    previous_direction_ = cmd.direction;
    previous_v_ = cmd.v;
    previous_w_ = cmd.w;
    previous_narrow_ = followed_segment;
    previous_escape_ = escaped;
  };
  const bool no_way = free_count == 0 && !narrow;
  blocked_run_ = no_way ? blocked_run_ + 1 : 0;
  if (no_way && relaxed && P.escape_distance > 0.0 && blocked_run_ > P.escape_after) {
    const double length = std::min(P.escape_distance, reach - rs);
    double best_cost = kInf, escape_dir = 0.0, tightest = kInf;
    // The previous step's escape direction is kept while it stays clear: else the robot, having
    // turned away from the target to leave, turns back as soon as one step opens the way there.
    if (previous_escape_ && length > 0.0 &&
        clear_to(length * std::cos(previous_direction_), length * std::sin(previous_direction_), tightest)) {
      best_cost = -kInf;
      escape_dir = previous_direction_;
    }
    for (int k = 0; length > 0.0 && best_cost > -kInf && k < n_; ++k) {
      const double c = sector_angle(k);
      const double cost = direction_cost(c);
      if (cost >= best_cost || !clear_to(length * std::cos(c), length * std::sin(c), tightest)) continue;
      best_cost = cost;
      escape_dir = c;
    }
    if (best_cost < kInf) {
      const double err = steering_error(escape_dir);
      cmd.escaping = true;
      cmd.direction = escape_dir;
      cmd.w = std::clamp(P.turn_gain * err, -P.w_max, P.w_max);
      const bool facing = std::abs(err) <= 3.0 * alpha_ && fov_lo <= 0.0 && fov_hi >= 0.0;
      const bool ahead_clear = facing && clear_to(length * std::cos(theta), length * std::sin(theta), tightest);
      cmd.v = ahead_clear ? std::min(P.v_max, P.crawl_speed) * (1.0 - std::abs(cmd.w) / P.w_max) : 0.0;
      remember(false, true);
      has_via_ = false;
      return cmd;
    }
  }
  if (free_count == 0 && !narrow) {
    // No opening: stop and turn toward the target side so that the caller can recover.
    const double err = wrap_angle(target_dir - theta);
    cmd.blocked = true;
    cmd.v = 0.0;
    cmd.w = (err >= 0.0 ? 0.5 : -0.5) * P.w_max;
    cmd.direction = wrap_angle(target_dir);
    previous_v_ = 0.0;
    previous_w_ = cmd.w;
    previous_narrow_ = false;
    previous_escape_ = false;
    return cmd;
  }

  // 4. Candidate directions from the valleys (VFH+ §4).
  double best_dir = target_dir;
  double best_cost = kInf;
  auto consider = [&](double c) {
    const double cost = direction_cost(c);
    if (cost < best_cost) {
      best_cost = cost;
      best_dir = c;
    }
  };
  if (free_count == n_) {
    consider(target_dir);
  } else if (free_count > 0) {
    int start = 0;
    while (masked_[start] == 0) ++start;  // a blocked sector: valleys begin after it
    const double s_half = 0.5 * P.wide_valley_sectors;
    for (int i = 1; i <= n_; ++i) {
      const int k = (start + i) % n_;
      if (masked_[k] != 0 || masked_[(k - 1 + n_) % n_] == 0) continue;
      int length = 0;
      while (masked_[(k + length) % n_] == 0) ++length;
      const double right = alpha_ * k;  // right border (clockwise end), sector centre
      if (length <= P.wide_valley_sectors) {
        consider(wrap_angle(right + 0.5 * (length - 1) * alpha_));
      } else {
        const double lo = s_half * alpha_, hi = (length - 1 - s_half) * alpha_;
        consider(wrap_angle(right + lo));
        consider(wrap_angle(right + hi));
        const double t = wrap_positive(target_dir - right);
        if (t >= lo && t <= hi) consider(wrap_angle(target_dir));
      }
    }
  }

  if (!narrow && angle_distance(best_dir, target_dir) > P.segment_deviation) {
    cmd.shut = true;  // the histogram leads away from the target: its segment decides
    narrow = segment_clear();
  }
  if (narrow) best_dir = segment_dir;

  // 5. Speed and turn rate.
  const double err = steering_error(best_dir);
  cmd.direction = wrap_angle(best_dir);
  cmd.w = std::clamp(P.turn_gain * err, -P.w_max, P.w_max);
  const double rel_dir = wrap_angle(best_dir - theta);
  const bool stop_to_turn = !narrow && turns_in_place && beyond_limits(rel_dir, rel_dir, speed_right, speed_left);
  // Through a narrow passage: move only when nearly facing along it, at no more than
  // narrow_speed (the obstacle density there says nothing about the clear segment).
  const double move_angle = narrow ? std::min(P.turn_in_place_angle, 3.0 * alpha_) : P.turn_in_place_angle;
  // Towards an approach point the robot drives along its heading, which may differ from the
  // segment it follows by up to move_angle while it turns onto it (an approach segment leads
  // off to the side of the way the robot came): the next kHeadingCheck metres along the heading
  // must pass the same check, else a point beside the way, exempt from the segment's check, can
  // be driven into.
  constexpr double kHeadingCheck = 0.1;
  auto heading_clear = [&]() {
    const double length = std::min({target_distance, kHeadingCheck, reach - rs});
    double tightest = kInf;
    return length > 0.0 && clear_to(length * std::cos(theta), length * std::sin(theta), tightest);
  };
  if (std::abs(err) > move_angle || stop_to_turn || (narrow && to_approach && !heading_clear())) {
    cmd.v = 0.0;
  } else {
    const double h_c = std::min(primary_[sector_of(theta)], P.density_max);
    const double narrow_top = std::min(P.v_max, crawling ? std::min(P.narrow_speed, P.crawl_speed) : P.narrow_speed);
    const double v_top = narrow ? narrow_top : P.v_max * (1.0 - h_c / P.density_max);
    double v = v_top * (1.0 - std::abs(cmd.w) / P.w_max);
    // Crawling, the segment check itself keeps the robot clear: no free-travel slow-down.
    if (!crawling) v *= std::min(1.0, (narrow ? crawl_travel : free_travel) / P.slow_distance);
    v *= std::min(1.0, target_distance / P.arrival_distance);
    cmd.v = std::clamp(v, 0.0, P.v_max);
  }
  remember(narrow, false);
  return cmd;
}

}  // namespace hybridmap
