/// @file LocalPlanner.cpp
/// @brief Binary-heap Dijkstra / A* over (cell[, incoming direction]) states on a padded patch.
#include "hybridmap/LocalPlanner.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "hybridmap/DistanceTransform.hpp"
#include "hybridmap/Validation.hpp"

namespace hybridmap {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kSqrt2 = 1.41421356237309504880;
// Directions in 45 degree steps, counter-clockwise from +x: E, NE, N, NW, W, SW, S, SE.
constexpr int kDx[8] = {1, 1, 0, -1, -1, -1, 0, 1};
constexpr int kDy[8] = {0, 1, 1, 1, 0, -1, -1, -1};

/// The cheapest cost of a cell over its states (its 8 incoming headings, or its one state).
template <bool Directional>
double cheapest(const double* dist, std::size_t cell) {
  if constexpr (!Directional) {
    return dist[cell];
  } else {
    double m = dist[cell * 8];
    for (int d = 1; d < 8; ++d) m = std::min(m, dist[cell * 8 + d]);
    return m;
  }
}

int turn_units(int a, int b) {
  const int d = std::abs(a - b);
  return std::min(d, 8 - d);
}

int direction_of(CellIndex dx, CellIndex dy) {
  for (int d = 0; d < 8; ++d)
    if (kDx[d] == dx && kDy[d] == dy) return d;
  return -1;
}

}  // namespace

void PlannerParams::validate() const {
  require(std::isfinite(robot_radius) && robot_radius >= 0.0, "robot_radius", robot_radius,
          "a finite number >= 0 (metres)");
  require(std::isfinite(w_turn) && w_turn >= 0.0, "w_turn", w_turn, "a finite number >= 0");
  require(std::isfinite(w_obstacle) && w_obstacle >= 0.0, "w_obstacle", w_obstacle, "a finite number >= 0");
  require(std::isfinite(obstacle_influence) && obstacle_influence > 0.0, "obstacle_influence", obstacle_influence,
          "a finite number > 0 (metres)");
  require(std::isfinite(w_edge) && w_edge >= 0.0, "w_edge", w_edge, "a finite number >= 0");
  require(std::isfinite(edge_margin) && edge_margin > 0.0, "edge_margin", edge_margin, "a finite number > 0 (metres)");
  require(std::isfinite(start_escape_radius) && start_escape_radius >= 0.0, "start_escape_radius", start_escape_radius,
          "a finite number >= 0 (metres)");
  require(std::isfinite(safety_margin) && safety_margin >= 0.0, "safety_margin", safety_margin,
          "a finite number >= 0 (metres)");
  require(std::isfinite(w_safety) && w_safety >= 0.0, "w_safety", w_safety, "a finite number >= 0");
}

LocalPlanner::LocalPlanner(const Patch& patch, const SensorModel& model, double cell_size, const PlannerParams& params,
                           std::optional<Rect> grid_rect)
    : origin_(patch.origin), width_(patch.width()), height_(patch.height()), cell_(cell_size), params_(params) {
  require(std::isfinite(cell_size) && cell_size > 0.0, "cell_size", cell_size, "a finite number > 0 (metres)");
  params_.validate();
  if (width_ < 1 || height_ < 1) {
    std::ostringstream os;
    os << "patch size " << width_ << " x " << height_ << " is invalid; accepted: at least 1 x 1 cells";
    throw InvalidArgument(os.str());
  }
  if ((width_ + 2) * (height_ + 2) > (CellIndex{1} << 27)) {
    std::ostringstream os;
    os << "patch size " << width_ << " x " << height_ << " is invalid; accepted: (width + 2) * (height + 2) <= 2^27";
    throw InvalidArgument(os.str());
  }
  if (grid_rect) {
    const Rect& g = *grid_rect;
    if (g.width < 1 || g.height < 1 || g.x0 < 0 || g.y0 < 0 || g.x0 + g.width > width_ || g.y0 + g.height > height_) {
      std::ostringstream os;
      os << "grid_rect (" << g.x0 << ", " << g.y0 << ", " << g.width << ", " << g.height
         << ") is invalid; accepted: a non-empty rectangle (x0, y0, width, height) inside the " << width_ << " x "
         << height_ << " patch";
      throw InvalidArgument(os.str());
    }
  }
  directional_ = params_.w_turn > 0.0;
  pw_ = static_cast<Index>(width_ + 2);
  const std::size_t npad = static_cast<std::size_t>(width_ + 2) * static_cast<std::size_t>(height_ + 2);
  for (int d = 0; d < 8; ++d) {
    offset_[d] = kDx[d] + kDy[d] * pw_;
    step_len_[d] = (d % 2 ? kSqrt2 : 1.0) * cell_;
  }

  const Index w = static_cast<Index>(width_), h = static_cast<Index>(height_);
  StateArray occ(h, w);
  for (Index r = 0; r < h; ++r)
    for (Index c = 0; c < w; ++c) occ(r, c) = model.is_occupied(patch.data(r, c)) ? 1 : 0;
  clearance_ = distance_transform(occ, cell_, cell_, false);

  traversable_.resize(h, w);
  occupied_.assign(npad, 0);
  factor_.assign(npad, kInf);
  enter_.assign(npad, kInf);
  moves_.assign(npad, 0);
  const double infl = params_.obstacle_influence, margin = params_.edge_margin, band = params_.safety_margin;
  for (Index r = 0; r < h; ++r) {
    for (Index c = 0; c < w; ++c) {
      const LogOdds v = patch.data(r, c);
      const double clr = clearance_(r, c);
      const bool open = model.is_free(v) || (params_.allow_unknown && v == 0.0f);
      const bool ok = open && clr > params_.robot_radius;
      traversable_(r, c) = ok ? 1 : 0;
      const std::size_t i = static_cast<std::size_t>(r + 1) * pw_ + static_cast<std::size_t>(c + 1);
      occupied_[i] = occ(r, c);
      double f = 1.0 + params_.w_obstacle * std::max(0.0, (infl - clr) / infl);
      if (band > 0.0 && params_.w_safety > 0.0)
        f += params_.w_safety * std::max(0.0, (params_.robot_radius + band - clr) / band);
      if (grid_rect && params_.w_edge > 0.0) {
        const Rect& g = *grid_rect;
        const double ex = std::min(c - g.x0 + 0.5, g.x0 + g.width - c - 0.5);
        const double ey = std::min(r - g.y0 + 0.5, g.y0 + g.height - r - 0.5);
        const double dist = std::max(0.0, std::min(ex, ey)) * cell_;
        f += params_.w_edge * std::min(1.0, std::max(0.0, (margin - dist) / margin));
      }
      factor_[i] = f;
      if (ok) enter_[i] = f;
    }
  }
  // Corner rule: a diagonal step needs both cells it brushes to be non-occupied. Steps leaving
  // the patch land on padding, whose enter_ is +inf.
  for (Index r = 0; r < h; ++r) {
    for (Index c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(r + 1) * pw_ + static_cast<std::size_t>(c + 1);
      std::uint8_t m = 0;
      for (int d = 0; d < 8; ++d) {
        const bool ok =
            (d & 1) == 0 || (!occupied_[i + kDx[d]] && !occupied_[i + static_cast<std::size_t>(kDy[d] * pw_)]);
        if (ok) m = static_cast<std::uint8_t>(m | (1u << d));
      }
      moves_[i] = m;
    }
  }
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) turn_cost_[a][b] = params_.w_turn * turn_units(a, b);
}

LocalPlanner::Index LocalPlanner::padded(Cell c) const {
  return static_cast<Index>((c.y - origin_.y + 1) * pw_ + (c.x - origin_.x + 1));
}

Cell LocalPlanner::cell_of(Index p) const { return Cell{origin_.x + (p % pw_) - 1, origin_.y + (p / pw_) - 1}; }

void LocalPlanner::check_inside(const char* what, Cell c) const {
  if (!contains(c)) {
    std::ostringstream os;
    os << what << " = (" << c.x << ", " << c.y << ") is invalid; accepted: a global cell inside the patch x in ["
       << origin_.x << ", " << origin_.x + width_ - 1 << "], y in [" << origin_.y << ", " << origin_.y + height_ - 1
       << "]";
    throw InvalidArgument(os.str());
  }
}

void LocalPlanner::set_escape_zone(Cell start) {
  for (Index i : escape_cells_)  // (a cell opened since, open_cells, stays passable)
    if (!traversable_(i / pw_ - 1, i % pw_ - 1)) enter_[static_cast<std::size_t>(i)] = kInf;
  escape_cells_.clear();
  // Centre distance <= radius, with a tolerance so that e.g. 0.35 m at 0.07 m reaches 5 cells
  // although 0.35 / 0.07 = 4.999... in floating point.
  const double limit = params_.start_escape_radius + 1e-9;
  const CellIndex reach = static_cast<CellIndex>(std::floor(limit / cell_));
  for (CellIndex dy = -reach; dy <= reach; ++dy) {
    for (CellIndex dx = -reach; dx <= reach; ++dx) {
      if (cell_ * std::hypot(static_cast<double>(dx), static_cast<double>(dy)) > limit) continue;
      const Cell c{start.x + dx, start.y + dy};
      if (!contains(c)) continue;
      const Index i = padded(c);
      if (occupied_[static_cast<std::size_t>(i)] || enter_[static_cast<std::size_t>(i)] < kInf) continue;
      enter_[static_cast<std::size_t>(i)] = factor_[static_cast<std::size_t>(i)];
      escape_cells_.push_back(i);
    }
  }
}

int LocalPlanner::open_cells(const std::vector<Cell>& cells) {
  int opened = 0;
  for (const Cell& c : cells) {
    if (!contains(c)) continue;
    const std::size_t i = static_cast<std::size_t>(padded(c));
    const Index r = c.y - origin_.y, col = c.x - origin_.x;
    if (occupied_[i] || traversable_(r, col)) continue;
    traversable_(r, col) = 1;
    enter_[i] = factor_[i];
    ++opened;
  }
  return opened;
}

bool LocalPlanner::move_allowed(Index u, int d) const {
  return ((moves_[static_cast<std::size_t>(u)] >> d) & 1u) && enter_[static_cast<std::size_t>(u + offset_[d])] < kInf;
}

template <bool Directional, bool AStar>
void LocalPlanner::run(Index start, Index goal, std::vector<double>& dist, std::vector<Index>& parent,
                       std::vector<std::uint32_t>* stamp, std::uint32_t gen, const std::vector<Index>* targets,
                       const std::vector<double>* offsets) {
  const std::size_t nstates = enter_.size() * (Directional ? 8 : 1);
  if (!AStar) {
    dist.assign(nstates, kInf);
    parent.resize(nstates);
  } else if (dist.size() != nstates) {
    dist.assign(nstates, kInf);
    parent.assign(nstates, -1);
    stamp->assign(nstates, 0);
  }
  double* const D = dist.data();
  Index* const P = parent.data();
  std::uint32_t* const T = AStar ? stamp->data() : nullptr;
  const double* const E = enter_.data();
  const std::uint8_t* const M = moves_.data();
  auto get = [&](std::size_t s) -> double {
    if constexpr (AStar) return T[s] == gen ? D[s] : kInf;
    return D[s];
  };
  auto put = [&](std::size_t s, double g, Index from) {
    D[s] = g;
    P[s] = from;
    if constexpr (AStar) T[s] = gen;
  };
  const Index gx = goal % pw_, gy = goal / pw_;
  const double diag_extra = (kSqrt2 - 1.0) * cell_;
  auto heuristic = [&](Index v) -> double {
    if constexpr (!AStar) {
      (void)v;
      return 0.0;
    } else {
      const Index ax = std::abs(v % pw_ - gx), ay = std::abs(v / pw_ - gy);
      return cell_ * static_cast<double>(std::max(ax, ay)) + diag_extra * static_cast<double>(std::min(ax, ay));
    }
  };

  // Dijkstra: a bucket queue one cell length wide (every step costs at least that; the factor
  // below keeps rounding from putting a successor into its parent's bucket). A*: a binary heap,
  // whose reduced step costs can be zero.
  const bool use_heap = AStar || !params_.bucket_queue;
  if (use_heap) {
    heap_.clear();
  } else {
    buckets_.reset(cell_ * (1.0 - 1e-9));
    settled_.assign(nstates, 0);
  }
  auto push = [&](double key, Index s) {
    if (use_heap) {
      heap_.push(HeapEntry{key, s});
    } else {
      buckets_.push(key, s);
    }
  };
  const double h0 = heuristic(start);
  if constexpr (Directional) {
    // The robot's heading is not modelled: the first step may go any way at no turning cost.
    for (int d = 0; d < 8; ++d) {
      put(static_cast<std::size_t>(start) * 8 + d, 0.0, -1);
      push(h0, start * 8 + d);
    }
  } else {
    put(static_cast<std::size_t>(start), 0.0, -1);
    push(h0, start);
  }
  // Early stop (Dijkstra with targets): a cell whose cheapest heading costs no more than the
  // queue's lower bound is final (every later step starts there and adds at least one cell
  // length). Checked when the bound reaches the dearest target seen last time.
  double check_at = (!use_heap && targets && !targets->empty()) ? 0.0 : kInf;
  auto targets_final = [&]() {
    if (offsets != nullptr) {
      // The least cost + offset is known once no target still open (costing at least the queue's
      // lower bound) can beat it: best < lower + the least offset of the open targets.
      const double lower = buckets_.lower_bound();
      double best = kInf, open_offset = kInf;
      for (std::size_t k = 0; k < targets->size(); ++k) {
        const double c = cheapest<Directional>(D, static_cast<std::size_t>((*targets)[k]));
        best = std::min(best, c + (*offsets)[k]);
        if (!(c < lower)) open_offset = std::min(open_offset, (*offsets)[k]);
      }
      if (best < lower + open_offset) return true;
      // Checked again at the next bucket, or when the bound may first pass best - open_offset.
      check_at = std::max(std::nextafter(lower, kInf), best < kInf ? best - open_offset : lower + 8.0 * cell_);
      return false;
    }
    double dearest = 0.0;
    for (const Index t : *targets) dearest = std::max(dearest, cheapest<Directional>(D, static_cast<std::size_t>(t)));
    const double lower = buckets_.lower_bound();
    if (dearest <= lower) return true;
    check_at = dearest < kInf ? dearest : lower + 8.0 * cell_;
    return false;
  };
  for (;;) {
    Index s;
    double g;
    if (use_heap) {
      if (heap_.empty()) break;
      const HeapEntry e = heap_.pop();
      s = e.state;
      g = get(static_cast<std::size_t>(s));
      if (e.key > g + heuristic(Directional ? (s >> 3) : s)) continue;  // stale entry
    } else {
      if (!buckets_.pop(s)) break;
      if (buckets_.lower_bound() >= check_at && targets_final()) break;
      if (settled_[static_cast<std::size_t>(s)]) continue;  // queued again since
      settled_[static_cast<std::size_t>(s)] = 1;
      g = D[s];
    }
    const Index u = Directional ? (s >> 3) : s;
    if constexpr (AStar) {
      if (u == goal) return;
    }
    const unsigned moves = M[u];
    if constexpr (Directional) {
      const int d_in = s & 7;
      for (int k = -2; k <= 2; ++k) {
        const int d = (d_in + k) & 7;
        if (!((moves >> d) & 1u)) continue;
        const Index v = u + offset_[d];
        const double ng = g + step_len_[d] * E[v] + turn_cost_[d_in][d];
        const std::size_t s2 = static_cast<std::size_t>(v) * 8 + static_cast<std::size_t>(d);
        if (!(ng < get(s2))) continue;
        // Dominance: if another heading at v is cheaper even after turning to d, every
        // continuation from (v, d) is matched from there (turn costs obey the triangle inequality).
        bool dominated = false;
        for (int d2 = 0; d2 < 8; ++d2) {
          if (d2 != d && get(s2 - d + d2) + turn_cost_[d2][d] <= ng) {
            dominated = true;
            break;
          }
        }
        if (dominated) continue;
        put(s2, ng, s);
        push(ng + heuristic(v), static_cast<Index>(s2));
      }
    } else {
      for (int d = 0; d < 8; ++d) {
        if (!((moves >> d) & 1u)) continue;
        const Index v = u + offset_[d];
        const double ng = g + step_len_[d] * E[v];
        if (ng < get(static_cast<std::size_t>(v))) {
          put(static_cast<std::size_t>(v), ng, u);
          push(ng + heuristic(v), v);
        }
      }
    }
  }
}

void LocalPlanner::search(Cell start) { search(start, {}); }

std::vector<LocalPlanner::Index> LocalPlanner::begin_search(Cell start, const std::vector<Cell>& targets,
                                                            const std::vector<double>* offsets,
                                                            std::vector<double>* kept) {
  check_inside("start", start);
  for (const Cell& c : targets) check_inside("target", c);
  if (offsets != nullptr) {
    if (offsets->size() != targets.size()) {
      throw InvalidArgument("offsets size = " + std::to_string(offsets->size()) +
                            " is invalid; accepted: one offset per target (" + std::to_string(targets.size()) + ")");
    }
    for (const double o : *offsets) require(std::isfinite(o) && o >= 0.0, "offset", o, "a finite value >= 0");
  }
  set_escape_zone(start);
  start_ = start;
  start_index_ = padded(start);
  // Targets no step can enter (blocked now) keep +inf whatever the search does: left out.
  std::vector<Index> stops;
  stops.reserve(targets.size());
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const Index i = padded(targets[k]);
    if (i == start_index_ || enter_[static_cast<std::size_t>(i)] < kInf) {
      stops.push_back(i);
      if (kept != nullptr) kept->push_back((*offsets)[k]);
    }
  }
  if (stops.empty() && !targets.empty()) {
    stops.push_back(start_index_);
    if (kept != nullptr) kept->push_back(0.0);
  }
  return stops;
}

void LocalPlanner::dijkstra(std::vector<double>& dist, std::vector<Index>& parent, const std::vector<Index>& stops,
                            const std::vector<double>* offsets) {
  if (directional_) {
    run<true, false>(start_index_, -1, dist, parent, nullptr, 0, &stops, offsets);
  } else {
    run<false, false>(start_index_, -1, dist, parent, nullptr, 0, &stops, offsets);
  }
}

double LocalPlanner::cheapest_state(const std::vector<double>& dist, std::size_t cell) const {
  return directional_ ? cheapest<true>(dist.data(), cell) : cheapest<false>(dist.data(), cell);
}

void LocalPlanner::search(Cell start, const std::vector<Cell>& targets) {
  const std::vector<Index> stops = begin_search(start, targets, nullptr, nullptr);
  dijkstra(dist_, parent_, stops, nullptr);
  finish_search();
}

int LocalPlanner::search_best(Cell start, const std::vector<Cell>& targets, const std::vector<double>& offsets) {
  std::vector<double> kept;
  const std::vector<Index> stops = begin_search(start, targets, &offsets, &kept);
  dijkstra(dist_, parent_, stops, &kept);
  finish_search();
  int best = -1;
  double best_score = kInf;
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const double score = cost(targets[k]) + offsets[k];
    if (score < best_score) {
      best_score = score;
      best = static_cast<int>(k);
    }
  }
  return best;
}

std::vector<double> LocalPlanner::costs_from(Cell source, const std::vector<Cell>& targets) {
  const Cell kept_start = start_;
  const Index kept_index = start_index_;
  const std::vector<Index> stops = begin_search(source, targets, nullptr, nullptr);
  dijkstra(m_dist_, m_parent_, stops, nullptr);
  std::vector<double> out(targets.size());
  for (std::size_t k = 0; k < targets.size(); ++k) {
    const auto i = static_cast<std::size_t>(padded(targets[k]));
    out[k] = cheapest_state(m_dist_, i);
  }
  // The last search's start and its escape zone back, as they were.
  if (searched_) set_escape_zone(kept_start);
  start_ = kept_start;
  start_index_ = kept_index;
  return out;
}

void LocalPlanner::finish_search() {
  searched_ = true;
  cell_cost_ready_ = false;  // filled on first use: a leg of a plan reads one or two cells only
}

const std::vector<double>& LocalPlanner::cell_costs() const {
  if (cell_cost_ready_) return cell_cost_;
  cell_cost_.resize(static_cast<std::size_t>(width_ * height_));
  for (CellIndex r = 0; r < height_; ++r) {
    for (CellIndex c = 0; c < width_; ++c) {
      const std::size_t i = static_cast<std::size_t>(r + 1) * pw_ + static_cast<std::size_t>(c + 1);
      cell_cost_[static_cast<std::size_t>(r * width_ + c)] = cheapest_state(dist_, i);
    }
  }
  cell_cost_ready_ = true;
  return cell_cost_;
}

double LocalPlanner::cost(Cell goal) const {
  if (!searched_) throw std::logic_error("LocalPlanner::cost called before search()");
  check_inside("goal", goal);
  const std::size_t i = static_cast<std::size_t>(padded(goal));
  return cheapest_state(dist_, i);
}

std::vector<Cell> LocalPlanner::path(Cell goal) const {
  if (!searched_) throw std::logic_error("LocalPlanner::path called before search()");
  check_inside("goal", goal);
  const Index g = padded(goal);
  Index s = g;
  if (directional_) {
    s = -1;
    double best = kInf;
    for (int d = 0; d < 8; ++d) {
      if (dist_[static_cast<std::size_t>(g) * 8 + d] < best) {
        best = dist_[static_cast<std::size_t>(g) * 8 + d];
        s = g * 8 + d;
      }
    }
    if (s < 0) return {};
  } else if (dist_[static_cast<std::size_t>(g)] == kInf) {
    return {};
  }
  std::vector<Cell> out;
  for (; s >= 0; s = parent_[static_cast<std::size_t>(s)]) out.push_back(cell_of(directional_ ? (s >> 3) : s));
  std::reverse(out.begin(), out.end());
  return out;
}

DoubleArray LocalPlanner::costs() const {
  if (!searched_) throw std::logic_error("LocalPlanner::costs called before search()");
  DoubleArray out(height_, width_);
  const std::vector<double>& all = cell_costs();
  std::copy(all.begin(), all.end(), out.data());
  return out;
}

double LocalPlanner::best_near(Cell center, int radius, const std::optional<Rect>& region, Cell* best) const {
  if (!searched_) throw std::logic_error("LocalPlanner::best_near called before search()");
  if (radius < 0) {
    throw InvalidArgument("radius = " + std::to_string(radius) + " is invalid; accepted: an integer >= 0 (cells)");
  }
  CellIndex bx0 = 0, by0 = 0, bx1 = width_, by1 = height_;
  if (region) {
    bx0 = std::max<CellIndex>(bx0, region->x0);
    by0 = std::max<CellIndex>(by0, region->y0);
    bx1 = std::min<CellIndex>(bx1, region->x0 + region->width);
    by1 = std::min<CellIndex>(by1, region->y0 + region->height);
  }
  const std::vector<double>& all = cell_costs();
  const CellIndex cx = center.x - origin_.x, cy = center.y - origin_.y;
  const CellIndex r = radius;
  double best_score = kInf;
  for (CellIndex dy = -r; dy <= r; ++dy) {
    const CellIndex y = cy + dy;
    if (y < by0 || y >= by1) continue;
    for (CellIndex dx = -r; dx <= r; ++dx) {
      const CellIndex x = cx + dx;
      if (x < bx0 || x >= bx1 || dx * dx + dy * dy > r * r) continue;  // == hypot(dx, dy) > r for integers
      const double c = all[static_cast<std::size_t>(y * width_ + x)];
      if (!(c < best_score)) continue;  // the distance term only adds
      const double score = c + 2.0 * std::hypot(static_cast<double>(dx), static_cast<double>(dy)) * cell_;
      if (score < best_score) {
        best_score = score;
        if (best) *best = Cell{origin_.x + x, origin_.y + y};
      }
    }
  }
  return best_score;
}

std::vector<Cell> LocalPlanner::plan_astar(Cell start, Cell goal, double* cost) {
  check_inside("start", start);
  check_inside("goal", goal);
  set_escape_zone(start);
  const Index s = padded(start), g = padded(goal);
  if (++a_gen_ == 0) {  // stamps wrapped: forget everything
    std::fill(a_stamp_.begin(), a_stamp_.end(), 0u);
    a_gen_ = 1;
  }
  if (directional_) {
    run<true, true>(s, g, a_dist_, a_parent_, &a_stamp_, a_gen_);
  } else {
    run<false, true>(s, g, a_dist_, a_parent_, &a_stamp_, a_gen_);
  }
  // The first goal state popped is optimal; find it as the cheapest stamped goal state.
  Index best_s = -1;
  double best = kInf;
  const int nd = directional_ ? 8 : 1;
  for (int d = 0; d < nd; ++d) {
    const std::size_t st = static_cast<std::size_t>(g) * nd + d;
    if (a_stamp_[st] == a_gen_ && a_dist_[st] < best) {
      best = a_dist_[st];
      best_s = static_cast<Index>(st);
    }
  }
  if (cost) *cost = best;
  std::vector<Cell> out;
  if (best_s < 0) return out;
  for (Index st = best_s; st >= 0; st = a_parent_[static_cast<std::size_t>(st)])
    out.push_back(cell_of(directional_ ? (st >> 3) : st));
  std::reverse(out.begin(), out.end());
  return out;
}

double LocalPlanner::path_cost(const std::vector<Cell>& cells) {
  if (cells.empty()) return kInf;
  for (const Cell& c : cells) check_inside("path cell", c);
  set_escape_zone(cells.front());
  double total = 0.0;
  int prev = -1;
  for (std::size_t k = 1; k < cells.size(); ++k) {
    const int d = direction_of(cells[k].x - cells[k - 1].x, cells[k].y - cells[k - 1].y);
    if (d < 0) return kInf;
    const Index u = padded(cells[k - 1]);
    if (!move_allowed(u, d)) return kInf;
    total += step_cost(u + offset_[d], d);
    if (prev >= 0) total += params_.w_turn * turn_units(prev, d);
    prev = d;
  }
  return total;
}

DoubleArray LocalPlanner::step_factor() const {
  DoubleArray out(height_, width_);
  for (CellIndex r = 0; r < height_; ++r)
    for (CellIndex c = 0; c < width_; ++c)
      out(r, c) = factor_[static_cast<std::size_t>(r + 1) * pw_ + static_cast<std::size_t>(c + 1)];
  return out;
}

}  // namespace hybridmap
