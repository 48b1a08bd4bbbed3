/// @file LocalPlanner.hpp
/// @brief Local path finding on one grid's patch (paper §II-C/E): Dijkstra from the robot to all
///        cells at once, with a cost that penalises zigzag, closeness to obstacles and closeness
///        to the grid's edges; A* with the octile heuristic beside it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <optional>
#include <vector>

#include "hybridmap/SensorModel.hpp"
#include "hybridmap/types.hpp"

namespace hybridmap {

/// Weights and limits of the local planner's cost (paper §II-E: "penalizes zigzag paths and the
/// presence of occupied cells near the target cell or the proximity to the grid's edges").
///
/// A step of length s (one cell, or sqrt(2) cells diagonally, in metres) into cell v costs
///   s * (1 + w_obstacle * max(0, (obstacle_influence - clearance(v)) / obstacle_influence)
///          + w_edge * max(0, (edge_margin - edge_distance(v)) / edge_margin)
///          + w_safety * max(0, (robot_radius + safety_margin - clearance(v)) / safety_margin))
///   + w_turn * (heading change from the previous step, in multiples of 45 degrees).
/// edge_distance is the distance of v's centre to the boundary of the grid rectangle (0 outside it).
/// The first step from the start has no heading change (the robot's heading is not modelled).
struct PlannerParams {
  double robot_radius = 0.25;       ///< m; cells with clearance <= this are not traversable (>= 0)
  double w_turn = 0.05;             ///< m-equivalent per 45 degrees of heading change (>= 0; 0 = plain cell Dijkstra)
  double w_obstacle = 1.0;          ///< weight of the obstacle proximity term (>= 0)
  double obstacle_influence = 0.6;  ///< m; clearance beyond which obstacles cost nothing (> 0)
  double w_edge = 0.5;              ///< weight of the grid-edge proximity term (>= 0)
  double edge_margin = 0.35;        ///< m; distance to the grid edge beyond which it costs nothing (> 0)
  /// m; a band beyond robot_radius where the clearance costs w_safety more (0: none, >= 0). The
  /// safety distance as a cost, like costmap inflation: a passage the robot fits through stays
  /// passable, but paths keep out of the band where they can.
  double safety_margin = 0.0;
  double w_safety = 0.0;              ///< weight of the safety band term (>= 0)
  bool allow_unknown = false;         ///< unknown cells (log-odds 0) are traversable like free ones
  double start_escape_radius = 0.35;  ///< m; non-occupied cells this close to the start are traversable (>= 0)
  /// Dijkstra's queue: true = buckets one cell length wide (Dial's; every step costs at least
  /// that), false = a binary heap (DESIGN §6's anchor). The same costs; only which of several
  /// equally cheap parents a cell keeps may differ. A* always uses the heap.
  bool bucket_queue = true;

  /// @throws InvalidArgument naming the first bad field.
  void validate() const;
};

/// Dijkstra / A* over one patch, 8-connected, without cutting corners past occupied cells.
///
/// Traversable cells: free (or unknown, when allowed) with clearance > robot_radius, where the
/// clearance is the exact Euclidean distance from the cell centre to the nearest occupied cell
/// centre of the patch (distance_transform; the patch border is not an obstacle). For every search
/// the non-occupied cells within start_escape_radius of the start are added, so that a robot
/// standing too close to a wall can leave.
///
/// With w_turn > 0 the search state is (cell, incoming direction), so the zigzag penalty is exact
/// (not a per-cell approximation); with w_turn == 0 it is a plain cell Dijkstra, about 2-2.5x
/// faster. Two exact reductions keep the direction state cheap: heading changes of more than
/// 90 degrees are never expanded (such a step always has a strictly cheaper 4-connected shortcut),
/// and a label (v, d) is dropped when another heading d' at v is no dearer even after turning
/// to d (turn costs obey the triangle inequality). Both are checked against an exhaustive
/// Bellman-Ford over all (cell, direction) states in LocalPlannerTest.
class LocalPlanner {
 public:
  /// @param[in] patch      log-odds with its global origin (e.g. SuperGrid::grid_patch); read once, not kept
  /// @param[in] model      decides free / occupied / unknown
  /// @param[in] cell_size  metres per cell (> 0, finite)
  /// @param[in] params     cost weights (validated)
  /// @param[in] grid_rect  the grid inside the patch, for the edge penalty; none = no edge penalty
  /// @throws InvalidArgument for an empty patch, bad cell size, bad params or a rectangle outside the patch.
  LocalPlanner(const Patch& patch, const SensorModel& model, double cell_size,
               const PlannerParams& params = PlannerParams(), std::optional<Rect> grid_rect = std::nullopt);

  /// Dijkstra from `start` (global cell) to every cell of the patch.
  /// @throws InvalidArgument if start is outside the patch.
  void search(Cell start);
  /// Dijkstra from `start` that stops as soon as the costs of all of `targets` (global cells of
  /// the patch) are final: cost() and path() are exact for them and for every cell no dearer than
  /// the dearest reachable one; other cells may read +inf or more than their cost. The targets'
  /// costs and paths are those of search(start). An empty list, or the binary-heap queue
  /// (PlannerParams::bucket_queue false), searches the whole patch.
  /// @throws InvalidArgument if start or a target is outside the patch.
  void search(Cell start, const std::vector<Cell>& targets);
  /// Dijkstra from `start` that stops as soon as the target of least cost + offset is known: once
  /// the best cost(targets[k]) + offsets[k] found is below the queue's lower bound plus the least
  /// offset of the targets whose cost is not final yet (none of them can beat it). cost() and
  /// path() are then exact for every target whose cost + offset is that least value, so the first
  /// index of the minimum of cost(targets[k]) + offsets[k] is what a whole search gives; any other
  /// target may read more than its cost or +inf. With the binary-heap queue the whole patch is
  /// searched.
  /// @return the first index k of least cost + offset, or -1 if no target is reachable.
  /// @throws InvalidArgument if start or a target is outside the patch, or offsets is not one
  ///         finite value >= 0 per target.
  int search_best(Cell start, const std::vector<Cell>& targets, const std::vector<double>& offsets);
  /// The least costs from `source` to each of `targets` (global cells of the patch; +inf where
  /// unreachable): a search stopped once they are final, as search(source, targets) gives them,
  /// run in buffers of its own. The last search() (its start, costs and paths) is left as it was.
  /// @throws InvalidArgument if source or a target is outside the patch.
  std::vector<double> costs_from(Cell source, const std::vector<Cell>& targets);
  bool searched() const { return searched_; }
  /// Start of the last search().
  Cell start() const { return start_; }

  /// Least cost from the last search's start to `goal` (min over incoming directions); +inf if
  /// unreachable. @throws InvalidArgument outside the patch; std::logic_error before search().
  double cost(Cell goal) const;
  /// Cells of a least-cost path from the start to `goal`, both included; empty if unreachable.
  std::vector<Cell> path(Cell goal) const;
  /// cost() of every cell, shaped like the patch (rows = y).
  DoubleArray costs() const;
  /// The cheapest cell to reach near `center` (a global cell; it may lie outside the patch):
  /// among the patch cells within `radius` cells of it (centre distance, so a disc), and inside
  /// `region` (x0, y0, width, height in patch columns / rows) if given, the one that minimises
  /// cost() + 2 * distance to `center` in metres; the first in row-major order on ties.
  /// @param[out] best the cell (global), left alone when nothing within reach is reachable
  /// @return its score, or +inf when no such cell is reachable.
  /// @throws InvalidArgument for radius < 0; std::logic_error before search().
  double best_near(Cell center, int radius, const std::optional<Rect>& region, Cell* best) const;

  /// A* from `start` to `goal` with the octile-distance heuristic (admissible and consistent:
  /// every step costs at least its length). Same optimal cost as search() + cost(); leaves the
  /// last search()'s results untouched.
  /// @param[out] cost if not null, the path's cost (+inf if unreachable)
  /// @return the path (start and goal included), empty if unreachable.
  /// @throws InvalidArgument if start or goal is outside the patch.
  std::vector<Cell> plan_astar(Cell start, Cell goal, double* cost = nullptr);

  /// Cost of walking `cells` (8-adjacent steps) under this planner's cost function.
  /// +inf if a step is not a legal move (non-adjacent, into a non-traversable cell or cutting a
  /// corner); the traversable set includes the escape zone of `cells.front()`.
  double path_cost(const std::vector<Cell>& cells);

  /// Makes the non-occupied cells of `cells` (global; those outside the patch are ignored)
  /// traversable whatever their clearance: the cells the robot's centre has been in (its disc
  /// fitted there). A robot that got through a gap the map now draws too narrow for the disc
  /// can plan its way back through it. Call before search(); returns how many cells it opened.
  int open_cells(const std::vector<Cell>& cells);

  /// Clearance of every cell in metres (+inf when the patch has no occupied cell).
  const DoubleArray& clearance() const { return clearance_; }
  /// 1 where a cell is traversable (without any start escape zone; with the opened cells), else 0.
  const StateArray& traversable() const { return traversable_; }
  /// Per-metre cost factor of stepping into each cell (>= 1).
  DoubleArray step_factor() const;

  bool contains(Cell c) const {
    return c.x >= origin_.x && c.y >= origin_.y && c.x < origin_.x + width_ && c.y < origin_.y + height_;
  }
  Cell origin() const { return origin_; }
  CellIndex width() const { return width_; }
  CellIndex height() const { return height_; }
  double cell_size() const { return cell_; }
  const PlannerParams& params() const { return params_; }
  /// Whether searches carry the incoming direction (w_turn > 0).
  bool directional() const { return directional_; }

 private:
  using Index = std::int32_t;
  Index padded(Cell c) const;
  Cell cell_of(Index padded_index) const;
  void check_inside(const char* what, Cell c) const;
  void set_escape_zone(Cell start);
  bool move_allowed(Index u, int dir) const;
  double step_cost(Index v, int dir) const { return step_len_[dir] * enter_[static_cast<std::size_t>(v)]; }

  template <bool Directional, bool AStar>
  void run(Index start, Index goal, std::vector<double>& dist, std::vector<Index>& parent,
           std::vector<std::uint32_t>* stamp, std::uint32_t gen, const std::vector<Index>* targets = nullptr,
           const std::vector<double>* offsets = nullptr);
  /// The search's start and the padded indices of `targets` a step can enter (or the start itself);
  /// with `offsets`, `kept` receives the offsets of the targets kept.
  std::vector<Index> begin_search(Cell start, const std::vector<Cell>& targets, const std::vector<double>* offsets,
                                  std::vector<double>* kept);
  void finish_search();
  /// Dijkstra from start_index_ into `dist` / `parent`, stopped at `stops` (see run).
  void dijkstra(std::vector<double>& dist, std::vector<Index>& parent, const std::vector<Index>& stops,
                const std::vector<double>* offsets);
  /// The cheapest cost of `cell` (padded index) over its states in `dist`.
  double cheapest_state(const std::vector<double>& dist, std::size_t cell) const;

  Cell origin_;
  CellIndex width_ = 0, height_ = 0;
  Index pw_ = 0;  // padded width (width + 2)
  double cell_;
  PlannerParams params_;
  bool directional_;

  DoubleArray clearance_;
  StateArray traversable_;
  // Padded by one blocked cell on every side, so neighbours never need bounds checks.
  std::vector<std::uint8_t> occupied_;  // 1 = occupied (padding: 0)
  std::vector<std::uint8_t> moves_;     // bit d: the corner rule allows direction d from this cell
  std::vector<double> factor_;          // per-metre cost factor of entering a cell
  std::vector<double> enter_;           // factor_ where passable now (traversable or escape zone), else +inf
  std::vector<Index> escape_cells_;     // cells currently opened in enter_ by the escape zone
  Index offset_[8];
  double step_len_[8];
  double turn_cost_[8][8];  // w_turn * heading change in 45 degree units

  // Dijkstra results (states: cell, or cell * 8 + direction).
  bool searched_ = false;
  Cell start_;
  Index start_index_ = -1;
  std::vector<double> dist_;
  std::vector<Index> parent_;
  std::vector<double> m_dist_;  // costs_from's own search
  std::vector<Index> m_parent_;
  mutable std::vector<double> cell_cost_;  // cost() of every cell, row-major (rows = y), once asked for
  mutable bool cell_cost_ready_ = false;
  /// cost() of every cell of the last search (computed on the first call after it).
  const std::vector<double>& cell_costs() const;

  struct HeapEntry {
    double key;
    Index state;
  };
  /// Binary min-heap on key with lazy deletion (a 4-ary heap measured no faster here).
  class MinHeap {
   public:
    bool empty() const { return v_.empty(); }
    void clear() { v_.clear(); }
    void push(HeapEntry e) {
      v_.push_back(e);
      std::push_heap(v_.begin(), v_.end(), Greater());
    }
    HeapEntry pop() {
      std::pop_heap(v_.begin(), v_.end(), Greater());
      const HeapEntry top = v_.back();
      v_.pop_back();
      return top;
    }

   private:
    struct Greater {
      bool operator()(const HeapEntry& a, const HeapEntry& b) const { return a.key > b.key; }
    };
    std::vector<HeapEntry> v_;
  };
  MinHeap heap_;

  /// Dial's bucket queue for Dijkstra: bucket k holds states whose cost was in [k w, (k+1) w)
  /// when they were queued, w being no more than the cheapest step (one cell length: every cost
  /// factor is >= 1). A step from bucket k lands in bucket k+1 or later, so while bucket k is
  /// settled no cost in it changes: its states may be expanded in any order (here first in,
  /// first out), each once, with its cost read from the cost array. The costs are those of a
  /// heap's order; only which of several equally cheap parents a state keeps may differ.
  class BucketQueue {
   public:
    void reset(double width) {
      for (std::size_t b = cur_; b <= top_ && b < buckets_.size(); ++b) buckets_[b].clear();
      inv_ = 1.0 / width;
      cur_ = pos_ = top_ = 0;
    }
    /// No state still queued costs less than this.
    double lower_bound() const { return static_cast<double>(cur_) / inv_; }
    void push(double key, Index s) {
      std::size_t b = static_cast<std::size_t>(key * inv_);
      if (b < cur_) b = cur_;  // rounding at a bucket boundary: never behind the scan
      if (b >= buckets_.size()) buckets_.resize(b + 1);
      if (b > top_) top_ = b;
      buckets_[b].push_back(s);
    }
    /// The next state in bucket order; false when every bucket is empty.
    bool pop(Index& s) {
      while (cur_ <= top_ && cur_ < buckets_.size()) {
        std::vector<Index>& v = buckets_[cur_];
        if (pos_ < v.size()) {
          s = v[pos_++];
          return true;
        }
        v.clear();
        ++cur_;
        pos_ = 0;
      }
      return false;
    }

   private:
    std::vector<std::vector<Index>> buckets_;
    double inv_ = 1.0;
    std::size_t cur_ = 0, pos_ = 0, top_ = 0;
  };
  BucketQueue buckets_;
  std::vector<std::uint8_t> settled_;  // Dijkstra: 1 once a state has been expanded

  // A* scratch (generation-stamped, so a query costs only what it explores).
  std::vector<double> a_dist_;
  std::vector<Index> a_parent_;
  std::vector<std::uint32_t> a_stamp_;
  std::uint32_t a_gen_ = 0;
};

}  // namespace hybridmap
