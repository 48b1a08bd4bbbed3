/// @file SensorModel.hpp
/// @brief Inverse sensor model in log-odds with clamping (OctoMap's defaults).
#pragma once

#include "hybridmap/types.hpp"

namespace hybridmap {

/// Probabilities in, log-odds stored. A hit adds logit(p_hit), a miss adds logit(p_miss);
/// the result is clamped to [logit(p_min), logit(p_max)]. A cell whose log-odds is exactly 0
/// has never been observed (unknown).
class SensorModel {
 public:
  /// @param[in] p_hit   probability of occupancy after a hit, in (0.5, 1)
  /// @param[in] p_miss  probability of occupancy after a pass-through, in (0, 0.5)
  /// @param[in] p_min   lower clamp, in (0, p_miss]
  /// @param[in] p_max   upper clamp, in [p_hit, 1)
  /// @param[in] p_free  below this probability a cell is free, in (0, 0.5]
  /// @param[in] p_occupied above this probability a cell is occupied, in [p_free, 1) and >= 0.5
  /// @param[in] hit_depth  metres, in [0, 1): a hit is credited to the cell this far beyond the
  ///            measured end point along the beam (capped at the max range), and the cells up to
  ///            there count as passed through. Range noise scatters the end points of a surface
  ///            that lies on a cell boundary over both cells; with a hit winning over the
  ///            pass-throughs of a scan, the free cell in front then turns occupied and walls
  ///            grow by a cell. A depth of about twice the noise keeps them where they are.
  /// @throws InvalidArgument naming the bad value.
  explicit SensorModel(double p_hit = 0.7, double p_miss = 0.4, double p_min = 0.12, double p_max = 0.97,
                       double p_free = 0.45, double p_occupied = 0.55, double hit_depth = 0.0);

  static double logit(double p);
  static double probability(double log_odds);

  LogOdds hit() const { return hit_; }
  LogOdds miss() const { return miss_; }
  LogOdds clamp_min() const { return min_; }
  LogOdds clamp_max() const { return max_; }
  LogOdds free_threshold() const { return free_; }
  LogOdds occupied_threshold() const { return occ_; }
  double p_hit() const { return p_hit_; }
  double p_miss() const { return p_miss_; }
  double p_min() const { return p_min_; }
  double p_max() const { return p_max_; }
  double p_free() const { return p_free_; }
  double p_occupied() const { return p_occ_; }
  double hit_depth() const { return hit_depth_; }
  /// Length of a returned beam of range r, for the cells it updates: r + hit_depth, at most max_range.
  double hit_length(double r, double max_range) const {
    const double l = r + hit_depth_;
    return l < max_range ? l : max_range;
  }

  /// Adds an update to a stored value and clamps, leaving never-updated cells untouched.
  LogOdds apply(LogOdds stored, LogOdds update) const {
    float v = stored + update;
    return v < min_ ? min_ : (v > max_ ? max_ : v);
  }
  CellState classify(LogOdds l) const {
    if (l == 0.0f) return CellState::Unknown;
    if (l < free_) return CellState::Free;
    if (l > occ_) return CellState::Occupied;
    return CellState::Uncertain;
  }
  bool is_free(LogOdds l) const { return l != 0.0f && l < free_; }
  bool is_occupied(LogOdds l) const { return l > occ_; }

 private:
  double p_hit_, p_miss_, p_min_, p_max_, p_free_, p_occ_, hit_depth_;
  LogOdds hit_, miss_, min_, max_, free_, occ_;
};

}  // namespace hybridmap
