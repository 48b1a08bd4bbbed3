/// @file DistanceTransform.cpp
/// @brief Separable exact squared EDT (Felzenszwalb & Huttenlocher 2012).
#include "hybridmap/DistanceTransform.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace hybridmap {

namespace {

void check_spacing(const char* name, double v) {
  if (!(v > 0.0) || !std::isfinite(v)) {
    std::ostringstream os;
    os << name << " = " << v << " is invalid; accepted: a finite number > 0";
    throw InvalidArgument(os.str());
  }
}

/// Lower envelope of the parabolas sp2 * (p - q)^2 + f(q) over the sites q, sampled at
/// p = 0 .. n-1 (F&H 2012, Algorithm 1, restricted to sites with a finite f so that no
/// inf - inf arises). Sites are given in increasing order.
class Envelope {
 public:
  void reserve(std::size_t n) {
    v_.resize(n + 2);
    fv_.resize(n + 2);
    z_.resize(n + 3);
  }

  /// @param[in] f   n values (inf = no site), contiguous
  /// @param[in] sp2 squared spacing along this axis
  /// @param[in] border a site of value 0 at -1 and at n
  /// @param[out] out n squared distances (inf when there is no site at all)
  void run(const double* f, int n, double sp2, bool border, double* out) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    int k = -1;
    auto add = [&](double q, double fq) {
      if (k < 0) {
        k = 0;
        v_[0] = q;
        fv_[0] = fq;
        z_[0] = -kInf;
        z_[1] = kInf;
        return;
      }
      double s;
      // z_[0] = -inf, so the loop stops at k = 0 at the latest.
      for (;;) {
        s = ((fq + sp2 * q * q) - (fv_[k] + sp2 * v_[k] * v_[k])) / (2.0 * sp2 * (q - v_[k]));
        if (s > z_[k]) break;
        --k;
      }
      ++k;
      v_[k] = q;
      fv_[k] = fq;
      z_[k] = s;
      z_[k + 1] = kInf;
    };
    if (border) add(-1.0, 0.0);
    for (int q = 0; q < n; ++q)
      if (f[q] < kInf) add(static_cast<double>(q), f[q]);
    if (border) add(static_cast<double>(n), 0.0);
    if (k < 0) {
      for (int p = 0; p < n; ++p) out[p] = kInf;
      return;
    }
    int j = 0;
    for (int p = 0; p < n; ++p) {
      const double dp = static_cast<double>(p);
      while (z_[j + 1] < dp) ++j;
      const double d = dp - v_[j];
      out[p] = sp2 * d * d + fv_[j];
    }
  }

 private:
  std::vector<double> v_, fv_, z_;
};

}  // namespace

namespace {

// Pass 1, along y (columns of the array), for a binary input: the distance in rows to the nearest
// obstacle in the same column, as an integer (`none` where the column has no obstacle). Scanning
// row by row keeps memory access contiguous. D is the narrowest unsigned type that holds rows + 1.
template <typename D>
std::vector<D> column_distances(const Eigen::Ref<const StateArray>& obstacles, bool border_is_obstacle) {
  const Eigen::Index rows = obstacles.rows();
  const Eigen::Index cols = obstacles.cols();
  constexpr D none = std::numeric_limits<D>::max();
  constexpr long kNone = std::numeric_limits<long>::min() / 4;
  std::vector<D> dist(static_cast<std::size_t>(rows * cols));
  std::vector<long> last(static_cast<std::size_t>(cols), border_is_obstacle ? -1L : kNone);
  for (Eigen::Index r = 0; r < rows; ++r) {
    D* out = dist.data() + r * cols;
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (obstacles(r, c) != 0) last[c] = static_cast<long>(r);
      out[c] = last[c] == kNone ? none : static_cast<D>(static_cast<long>(r) - last[c]);
    }
  }
  std::fill(last.begin(), last.end(), border_is_obstacle ? static_cast<long>(rows) : kNone);
  for (Eigen::Index r = rows - 1; r >= 0; --r) {
    D* out = dist.data() + r * cols;
    for (Eigen::Index c = 0; c < cols; ++c) {
      if (obstacles(r, c) != 0) last[c] = static_cast<long>(r);
      if (last[c] == kNone) continue;
      const D d = static_cast<D>(last[c] - static_cast<long>(r));
      if (d < out[c]) out[c] = d;
    }
  }
  return dist;
}

}  // namespace

DistanceColumns::DistanceColumns(const Eigen::Ref<const StateArray>& obstacles, bool border_is_obstacle)
    : rows_(obstacles.rows()), cols_(obstacles.cols()), border_(border_is_obstacle) {
  if (rows_ == 0 || cols_ == 0) return;
  // Two bytes per cell when every column distance (at most rows + 1) fits, else four.
  if (rows_ + 1 < static_cast<Eigen::Index>(std::numeric_limits<std::uint16_t>::max())) {
    d16_ = column_distances<std::uint16_t>(obstacles, border_is_obstacle);
  } else {
    d32_ = column_distances<std::uint32_t>(obstacles, border_is_obstacle);
  }
}

// Pass 2, along x, row by row: the lower envelope of parabolas rooted at the squared column
// distances, for the rows row_at(0), ..., row_at(count - 1).
template <typename D, typename RowAt>
void DistanceColumns::emit_impl(const std::vector<D>& dist, double spacing_x, double spacing_y, Eigen::Index count,
                                RowAt row_at, const DistanceRowSink& emit) const {
  constexpr D none = std::numeric_limits<D>::max();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double sy2 = spacing_y * spacing_y;
  const double sx2 = spacing_x * spacing_x;
  std::vector<double> g(static_cast<std::size_t>(cols_));
  std::vector<double> out(static_cast<std::size_t>(cols_));
  Envelope env;
  env.reserve(static_cast<std::size_t>(cols_));
  for (Eigen::Index i = 0; i < count; ++i) {
    const Eigen::Index r = row_at(i);
    const D* d = dist.data() + r * cols_;
    for (Eigen::Index c = 0; c < cols_; ++c) {
      const double dd = static_cast<double>(d[c]);
      g[c] = d[c] == none ? kInf : sy2 * dd * dd;
    }
    env.run(g.data(), static_cast<int>(cols_), sx2, border_, out.data());
    for (double& v : out) v = std::sqrt(v);
    emit(r, out.data());
  }
}

void DistanceColumns::emit_all(double spacing_x, double spacing_y, const DistanceRowSink& emit) const {
  check_spacing("spacing_x", spacing_x);
  check_spacing("spacing_y", spacing_y);
  if (rows_ == 0 || cols_ == 0) return;
  const auto row_at = [](Eigen::Index i) { return i; };
  if (!d16_.empty()) {
    emit_impl(d16_, spacing_x, spacing_y, rows_, row_at, emit);
  } else {
    emit_impl(d32_, spacing_x, spacing_y, rows_, row_at, emit);
  }
}

void DistanceColumns::emit_rows(double spacing_x, double spacing_y, const std::vector<Eigen::Index>& which,
                                const DistanceRowSink& emit) const {
  check_spacing("spacing_x", spacing_x);
  check_spacing("spacing_y", spacing_y);
  for (const Eigen::Index r : which) {
    if (r < 0 || r >= rows_) {
      throw InvalidArgument("row " + std::to_string(r) + " is invalid; accepted: 0 to " + std::to_string(rows_ - 1));
    }
  }
  const auto row_at = [&which](Eigen::Index i) { return which[static_cast<std::size_t>(i)]; };
  const auto count = static_cast<Eigen::Index>(which.size());
  if (!d16_.empty()) {
    emit_impl(d16_, spacing_x, spacing_y, count, row_at, emit);
  } else if (!d32_.empty()) {
    emit_impl(d32_, spacing_x, spacing_y, count, row_at, emit);
  }
}

void distance_transform_rows(const Eigen::Ref<const StateArray>& obstacles, double spacing_x, double spacing_y,
                             bool border_is_obstacle, const DistanceRowSink& emit) {
  check_spacing("spacing_x", spacing_x);
  check_spacing("spacing_y", spacing_y);
  DistanceColumns(obstacles, border_is_obstacle).emit_all(spacing_x, spacing_y, emit);
}

DoubleArray distance_transform(const Eigen::Ref<const StateArray>& obstacles, double spacing_x, double spacing_y,
                               bool border_is_obstacle) {
  check_spacing("spacing_x", spacing_x);
  check_spacing("spacing_y", spacing_y);
  DoubleArray out(obstacles.rows(), obstacles.cols());
  distance_transform_rows(
      obstacles, spacing_x, spacing_y, border_is_obstacle,
      [&out](Eigen::Index r, const double* row) { std::copy(row, row + out.cols(), out.data() + r * out.cols()); });
  return out;
}

}  // namespace hybridmap
