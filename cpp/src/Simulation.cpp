#include "hybridmap/Simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "hybridmap/Angles.hpp"

namespace hybridmap {

namespace {
using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }
constexpr double kHopTurn = 0.35;  // rad (20 deg): a hop ends when the heading turns this far from the look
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
  look_state_ = Look::Off;  // (a look is of one pose, and the averaged points of the way ahead)
  if (!(std::isfinite(v) && std::isfinite(w) && std::isfinite(duration) && duration >= 0.0)) {
    throw InvalidArgument("command (v, w, duration) must be finite with duration >= 0");
  }
  command_ = true;
  cmd_v_ = v;
  cmd_w_ = w;
  cmd_until_ = t_ + duration;
  blocked_time_ = 0.0;
}

void Simulation::set_look(const LookParams& params) {
  if (params.scans < 0) {
    throw InvalidArgument("look scans = " + std::to_string(params.scans) + " is invalid; accepted: an integer >= 0");
  }
  if (!(std::isfinite(params.hop) && params.hop > 0.0)) {
    std::ostringstream os;
    os << "look hop = " << params.hop << " is invalid; accepted: a finite distance > 0 (m)";
    throw InvalidArgument(os.str());
  }
  if (!(std::isfinite(params.hop_time) && params.hop_time > 0.0)) {
    std::ostringstream os;
    os << "look hop_time = " << params.hop_time << " is invalid; accepted: a finite time > 0 (s)";
    throw InvalidArgument(os.str());
  }
  look_ = params;
  look_state_ = Look::Off;
  looked_ = false;
}

void Simulation::add_to_look() {
  const double maxr = laser_.max_range();
  const auto per = static_cast<std::size_t>(look_.scans);
  for (std::size_t i = 0; i < ranges_.size(); ++i) {
    const double r = ranges_[i];
    if (std::isfinite(r) && r > 0.0 && r < maxr && look_cnt_[i] < look_.scans) {
      look_ranges_[i * per + static_cast<std::size_t>(look_cnt_[i])] = r;
      ++look_cnt_[i];
    }
  }
  ++look_n_;
}

VfhCommand Simulation::steer_with_look(const Pose2D& p, double tx, double ty, bool& hold) {
  hold = false;
  if (look_state_ == Look::Looking && !(p.x == look_pose_.x && p.y == look_pose_.y && p.theta == look_pose_.theta)) {
    look_state_ = Look::Off;  // moved by a command in between: the scans are not of one pose
  }
  if (look_state_ == Look::Looking) {
    add_to_look();  // this step's scan, from the same pose (the robot stood)
    if (look_n_ < look_.scans) {
      hold = true;
      return VfhCommand{};
    }
    // The averaged scan as world points. A beam grazing an edge returns from two surfaces in
    // turn; only the nearest is kept (its returns within 4 sigma of the beam's least), so no
    // average lies between them. A surface seen on any of the scans counts.
    snap_x_.clear();
    snap_y_.clear();
    const std::vector<double>& ang = laser_.angles();
    const auto per = static_cast<std::size_t>(look_.scans);
    const double band = 4.0 * laser_.noise_sigma();
    for (std::size_t i = 0; i < ranges_.size(); ++i) {
      const auto n = static_cast<std::size_t>(look_cnt_[i]);
      if (n == 0) continue;
      const double* q = look_ranges_.data() + i * per;
      const double least = *std::min_element(q, q + n);
      double sum = 0.0;
      int k = 0;
      for (std::size_t j = 0; j < n; ++j) {
        if (q[j] <= least + band) {
          sum += q[j];
          ++k;
        }
      }
      const double r = sum / k;
      const double phi = look_pose_.theta + ang[i];
      snap_x_.push_back(look_pose_.x + r * std::cos(phi));
      snap_y_.push_back(look_pose_.y + r * std::sin(phi));
    }
    look_state_ = Look::Hopping;
    look_end_t_ = t_;
  }
  if (look_state_ == Look::Hopping) {
    // Over when the robot has driven or turned off the pose it looked from: points the look
    // did not see (beyond its field of view) would be missing, not remembered.
    if (std::hypot(p.x - look_pose_.x, p.y - look_pose_.y) > look_.hop || t_ - look_end_t_ > look_.hop_time ||
        std::abs(wrap_angle(p.theta - look_pose_.theta)) > kHopTurn) {
      look_state_ = Look::Off;
    } else {
      // The averaged points as a scan from here, at their exact bearings: VFH+ places them exactly.
      pseudo_r_.clear();
      pseudo_a_.clear();
      const double lo = laser_.angles().front(), hi = laser_.angles().back();  // the laser's view now
      for (std::size_t k = 0; k < snap_x_.size(); ++k) {
        const double dx = snap_x_[k] - p.x, dy = snap_y_[k] - p.y;
        const double d = std::hypot(dx, dy);
        const double rel = wrap_angle(std::atan2(dy, dx) - p.theta);
        if (!(d > 0.0) || d >= laser_.max_range() || rel < lo || rel > hi) continue;
        pseudo_r_.push_back(d);
        pseudo_a_.push_back(rel);
      }
      const ScanView view{pseudo_r_.data(), pseudo_a_.data(), pseudo_r_.size(), laser_.max_range()};
      const VfhCommand cmd = vfh_.compute(p, view, tx, ty, approach_);
      if (!cmd.shut) look_state_ = Look::Off;  // out of the tight part: the laser again next step
      return cmd;
    }
  }
  const ScanView view{ranges_.data(), laser_.angles().data(), ranges_.size(), laser_.max_range()};
  const VfhCommand cmd = vfh_.compute(p, view, tx, ty, approach_);
  // A segment the laser's noisy scan failed by less than the noise could explain, or no way at
  // all (a robot wedged in a tight place it crawled into on averaged points cannot leave it on
  // noisy ones): look, unless the robot looked just here (a passage the averaged scan did not
  // open either is left to the blocked handling).
  const bool again =
      !looked_ || std::hypot(p.x - look_pose_.x, p.y - look_pose_.y) >= look_.hop || t_ - look_end_t_ >= look_.hop_time;
  if ((cmd.near_miss || cmd.blocked) && again) {
    look_state_ = Look::Looking;
    look_pose_ = p;
    looked_ = true;
    look_ranges_.assign(ranges_.size() * static_cast<std::size_t>(look_.scans), 0.0);
    look_cnt_.assign(ranges_.size(), 0);
    look_n_ = 0;
    add_to_look();
    ++looks_;
    hold = true;
  }
  return cmd;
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
      bool hold = false;
      VfhCommand cmd;
      if (look_.scans > 1) {
        cmd = steer_with_look(p, tx, ty, hold);
      } else {
        const ScanView view{ranges_.data(), laser_.angles().data(), ranges_.size(), laser_.max_range()};
        cmd = vfh_.compute(p, view, tx, ty, approach_);  // (none: FollowParams.approach off)
      }
      timings_.vfh += seconds(a, Clock::now());
      v = cmd.v;
      w = cmd.w;
      if (hold) {
        // Standing for a look: neither blocked nor free, and no time lost (the progress and
        // goal clocks stand still with the robot).
        v = w = 0.0;
        best_time_ += dt_;
        path_set_time_ += dt_;
        ++look_steps_;
      } else if (cmd.blocked) {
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
