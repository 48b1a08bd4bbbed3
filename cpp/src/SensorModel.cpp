#include "hybridmap/SensorModel.hpp"

#include <cmath>
#include <sstream>

#include "hybridmap/Validation.hpp"

namespace hybridmap {

SensorModel::SensorModel(double p_hit, double p_miss, double p_min, double p_max, double p_free, double p_occupied,
                         double hit_depth)
    : p_hit_(p_hit),
      p_miss_(p_miss),
      p_min_(p_min),
      p_max_(p_max),
      p_free_(p_free),
      p_occ_(p_occupied),
      hit_depth_(hit_depth) {
  require(std::isfinite(p_hit) && p_hit > 0.5 && p_hit < 1.0, "p_hit", p_hit, "a probability in (0.5, 1)");
  require(std::isfinite(p_miss) && p_miss > 0.0 && p_miss < 0.5, "p_miss", p_miss, "a probability in (0, 0.5)");
  require(std::isfinite(p_min) && p_min > 0.0 && p_min <= p_miss, "p_min", p_min, "a probability in (0, p_miss]");
  require(std::isfinite(p_max) && p_max >= p_hit && p_max < 1.0, "p_max", p_max, "a probability in [p_hit, 1)");
  require(std::isfinite(p_free) && p_free > 0.0 && p_free <= 0.5, "p_free", p_free, "a probability in (0, 0.5]");
  require(std::isfinite(p_occupied) && p_occupied >= 0.5 && p_occupied >= p_free && p_occupied < 1.0, "p_occupied",
          p_occupied, "a probability in [max(0.5, p_free), 1)");
  require(std::isfinite(hit_depth) && hit_depth >= 0.0 && hit_depth < 1.0, "hit_depth", hit_depth,
          "a depth in metres in [0, 1)");
  hit_ = static_cast<LogOdds>(logit(p_hit));
  miss_ = static_cast<LogOdds>(logit(p_miss));
  min_ = static_cast<LogOdds>(logit(p_min));
  max_ = static_cast<LogOdds>(logit(p_max));
  free_ = static_cast<LogOdds>(logit(p_free));
  occ_ = static_cast<LogOdds>(logit(p_occupied));
}

double SensorModel::logit(double p) { return std::log(p / (1.0 - p)); }
double SensorModel::probability(double l) { return 1.0 / (1.0 + std::exp(-l)); }

}  // namespace hybridmap
