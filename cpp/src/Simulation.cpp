#include "hybridmap/Simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace hybridmap {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
}  // namespace

Simulation::Simulation(const WorldRaster& world, const LaserSimulator& laser, const Robot& robot, const VfhPlus& vfh,
                       double dt)
    : world_(world), laser_(laser), robot_(robot), vfh_(vfh), dt_(dt) {
  if (!(std::isfinite(dt) && dt > 0.0)) {
    std::ostringstream os;
    os << "dt = " << dt << " is invalid; accepted: a finite number of seconds > 0";
    throw InvalidArgument(os.str());
  }
  ranges_.assign(static_cast<std::size_t>(laser_.n_beams()), laser_.max_range());
  const Pose2D& p = robot_.pose();
  traj_ = {p.x, p.y, p.theta};
}

void Simulation::attach_supergrid(SuperGrid* map, Window* window) {
  if (!map || !window) throw InvalidArgument("attach_supergrid needs a super grid and a window");
  sg_ = map;
  window_ = window;
  dense_ = nullptr;
  key_valid_ = false;
}

void Simulation::attach_dense(DenseGrid* map) {
  if (!map) throw InvalidArgument("attach_dense needs a dense grid");
  dense_ = map;
  sg_ = nullptr;
  window_ = nullptr;
}

void Simulation::set_path(const std::vector<double>& xy, const FollowParams& params, bool keep_progress) {
  if (xy.size() < 2 || xy.size() % 2 != 0) {
    throw InvalidArgument("path has " + std::to_string(xy.size()) + " values; accepted: k >= 1 (x, y) points");
  }
  for (double v : xy) {
    if (!std::isfinite(v)) throw InvalidArgument("path has a non-finite coordinate; accepted: finite metres");
  }
  if (!(params.chord_tolerance >= 0.0)) {
    std::ostringstream os;
    os << "chord_tolerance = " << params.chord_tolerance << " is invalid; accepted: metres >= 0 (inf: off)";
    throw InvalidArgument(os.str());
  }
  path_ = xy;
  path_index_ = 0;
  const std::size_t k = path_.size() / 2;
  remaining_.assign(k, 0.0);
  for (std::size_t i = k - 1; i-- > 0;) {
    remaining_[i] =
        remaining_[i + 1] + std::hypot(path_[2 * i + 2] - path_[2 * i], path_[2 * i + 3] - path_[2 * i + 1]);
  }
  follow_ = params;
  replan_from_ = t_;
  if (!keep_progress) {
    path_set_time_ = t_;
    best_dist_ = 1e300;
    best_time_ = t_;
  }
  replan_raised_ = false;
  command_ = false;
  blocked_time_ = 0.0;
}

void Simulation::clear_path() {
  path_.clear();
  path_index_ = 0;
}

void Simulation::set_command(double v, double w, double duration) {
  if (!(std::isfinite(v) && std::isfinite(w) && std::isfinite(duration) && duration >= 0.0)) {
    throw InvalidArgument("command (v, w, duration) must be finite with duration >= 0");
  }
  command_ = true;
  cmd_v_ = v;
  cmd_w_ = w;
  cmd_until_ = t_ + duration;
  blocked_time_ = 0.0;
}

void Simulation::scan_and_map() {
  const Pose2D& p = robot_.pose();
  const auto a = Clock::now();
  laser_.scan_into(world_, p, ranges_.data());
  const auto b = Clock::now();
  const ScanView view{ranges_.data(), laser_.angles().data(), ranges_.size(), laser_.max_range()};
  if (window_ != nullptr) {
    window_->integrate(p, view, InvalidBeams::Drop);
    window_->transfer(*sg_);
  } else if (dense_ != nullptr) {
    dense_->integrate(p, view, InvalidBeams::Drop);
  }
  const auto c = Clock::now();
  if (recording_) {
    rec_poses_.insert(rec_poses_.end(), {p.x, p.y, p.theta});
    rec_ranges_.insert(rec_ranges_.end(), ranges_.begin(), ranges_.end());
  }
  timings_.laser += seconds(a, b);
  timings_.mapping += seconds(b, c);
  ++scans_;
}

bool Simulation::target(double& tx, double& ty) {
  if (path_.empty()) return false;
  const Pose2D& p = robot_.pose();
  const std::size_t k = path_.size() / 2;
  // Nearest path point from the last one on (the path is followed forward only).
  std::size_t best = path_index_;
  double bd = 1e300;
  for (std::size_t i = path_index_; i < k; ++i) {
    const double d = std::hypot(path_[2 * i] - p.x, path_[2 * i + 1] - p.y);
    if (d < bd) {
      bd = d;
      best = i;
    }
    if (d > bd + 2.0) break;  // well past the closest stretch
  }
  path_index_ = best;
  std::size_t j = best;
  while (j + 1 < k && std::hypot(path_[2 * j] - p.x, path_[2 * j + 1] - p.y) < follow_.lookahead) ++j;
  // Not across a bend: the segment robot -> path[j] must pass within chord_tolerance of the
  // path points before it (the robot's own offset from the path does not count).
  auto chord_follows_path = [&](std::size_t jj) {
    const double ax = path_[2 * jj] - p.x, ay = path_[2 * jj + 1] - p.y;
    const double len2 = ax * ax + ay * ay;
    for (std::size_t i = best + 1; i < jj; ++i) {
      const double bx = path_[2 * i] - p.x, by = path_[2 * i + 1] - p.y;
      const double t = len2 > 0.0 ? std::clamp((bx * ax + by * ay) / len2, 0.0, 1.0) : 0.0;
      const double ex = bx - t * ax, ey = by - t * ay;
      if (ex * ex + ey * ey > follow_.chord_tolerance * follow_.chord_tolerance) return false;
    }
    return true;
  };
  if (std::isfinite(follow_.chord_tolerance))
    while (j > best + 1 && !chord_follows_path(j)) --j;
  tx = path_[2 * j];
  ty = path_[2 * j + 1];
  // The path points between the target and the robot's nearest one, farthest first, for VFH+'s
  // clear-segment rule: from beside a narrow passage the path crosses, the robot gets onto the
  // path first. Points within kApproachMin of the robot give no direction worth following.
  // None with FollowParams.approach off.
  constexpr double kApproachMin = 0.1;
  approach_.clear();
  if (!follow_.approach) return true;
  for (std::size_t i = j; i-- > best;) {
    if (std::hypot(path_[2 * i] - p.x, path_[2 * i + 1] - p.y) < kApproachMin) break;
    approach_.push_back(path_[2 * i]);
    approach_.push_back(path_[2 * i + 1]);
  }
  return true;
}

SimEvent Simulation::run(std::int64_t max_steps) {
  if (max_steps < 0) throw InvalidArgument("max_steps = " + std::to_string(max_steps) + " is invalid; accepted: >= 0");
  for (std::int64_t s = 0; s < max_steps; ++s) {
    // One scan per pose: a run that returned on an event resumes without scanning again.
    if (!scanned_) {
      scan_and_map();
      scanned_ = true;
    }
    const Pose2D p = robot_.pose();
    if (sg_ != nullptr) {
      const GridKey k = sg_->key_of_world(p.x, p.y);
      if (!key_valid_ || k != key_) {
        key_ = k;
        key_valid_ = true;
        return SimEvent::GridChanged;  // the first step reports the start grid too
      }
    }
    double v = 0.0, w = 0.0;
    if (command_) {
      if (t_ >= cmd_until_) {
        command_ = false;
        return SimEvent::CommandDone;
      }
      v = cmd_v_;
      w = cmd_w_;
    } else if (!path_.empty()) {
      const double gx = path_[path_.size() - 2], gy = path_[path_.size() - 1];
      const double d = std::hypot(gx - p.x, gy - p.y);
      if (d < follow_.goal_tolerance) return SimEvent::Arrived;
      double tx, ty;
      target(tx, ty);
      // Progress is measured along the path (a path around a wall first leads away from its
      // goal): the path length left from the robot's nearest path point.
      const std::size_t i = path_index_;
      const double left = remaining_[i] + std::hypot(path_[2 * i] - p.x, path_[2 * i + 1] - p.y);
      if (left < best_dist_ - 0.1) {
        best_dist_ = left;
        best_time_ = t_;
      }
      if (t_ - path_set_time_ > follow_.goal_timeout) return SimEvent::Timeout;
      if (t_ - best_time_ > follow_.stuck_time) return SimEvent::NoProgress;
      if (follow_.replan_period > 0.0 && !replan_raised_ && t_ - replan_from_ >= follow_.replan_period) {
        replan_raised_ = true;
        return SimEvent::ReplanDue;
      }
      const auto a = Clock::now();
      const ScanView view{ranges_.data(), laser_.angles().data(), ranges_.size(), laser_.max_range()};
      const VfhCommand cmd = vfh_.compute(p, view, tx, ty, approach_);  // (none: FollowParams.approach off)
      timings_.vfh += seconds(a, Clock::now());
      v = cmd.v;
      w = cmd.w;
      if (cmd.blocked) {
        blocked_time_ += dt_;
        ++blocked_total_;
        if (blocked_time_ > follow_.stuck_time / 2) {
          blocked_time_ = 0.0;
          return SimEvent::Blocked;
        }
      } else {
        blocked_time_ = 0.0;
      }
    } else {
      return SimEvent::Idle;
    }
    const auto a = Clock::now();
    robot_.step(world_, v, w, dt_);
    timings_.robot += seconds(a, Clock::now());
    scanned_ = false;
    t_ += dt_;
    ++steps_;
    const Pose2D& q = robot_.pose();
    traj_.push_back(q.x);
    traj_.push_back(q.y);
    traj_.push_back(q.theta);
  }
  return SimEvent::StepLimit;
}

}  // namespace hybridmap
