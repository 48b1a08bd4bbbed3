/// @file DistanceTransform.cpp
/// @brief Separable exact squared EDT (Felzenszwalb & Huttenlocher 2012).
#include "hybridmap/DistanceTransform.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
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

DoubleArray distance_transform(const Eigen::Ref<const StateArray>& obstacles, double spacing_x, double spacing_y,
                               bool border_is_obstacle) {
  check_spacing("spacing_x", spacing_x);
  check_spacing("spacing_y", spacing_y);
  const int rows = static_cast<int>(obstacles.rows());
  const int cols = static_cast<int>(obstacles.cols());
  DoubleArray out(rows, cols);
  if (rows == 0 || cols == 0) return out;
  constexpr double kInf = std::numeric_limits<double>::infinity();

  // Pass 1, along y (columns of the array), for a binary input: the squared distance to the
  // nearest obstacle in the same column. Scanning row by row keeps memory access contiguous.
  const double sy2 = spacing_y * spacing_y;
  constexpr long kNone = std::numeric_limits<long>::min() / 4;
  std::vector<long> last(static_cast<std::size_t>(cols), border_is_obstacle ? -1L : kNone);
  DoubleArray g(rows, cols);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (obstacles(r, c) != 0) last[c] = r;
      const long d = (last[c] == kNone) ? -1 : r - last[c];
      g(r, c) = d < 0 ? kInf : sy2 * static_cast<double>(d) * static_cast<double>(d);
    }
  }
  std::fill(last.begin(), last.end(), border_is_obstacle ? static_cast<long>(rows) : kNone);
  for (int r = rows - 1; r >= 0; --r) {
    for (int c = 0; c < cols; ++c) {
      if (obstacles(r, c) != 0) last[c] = r;
      if (last[c] == kNone) continue;
      const double d = static_cast<double>(last[c] - r);
      const double v = sy2 * d * d;
      if (v < g(r, c)) g(r, c) = v;
    }
  }

  // Pass 2, along x: lower envelope of parabolas rooted at the column-pass values.
  const double sx2 = spacing_x * spacing_x;
  Envelope env;
  env.reserve(static_cast<std::size_t>(cols));
  for (int r = 0; r < rows; ++r) env.run(&g(r, 0), cols, sx2, border_is_obstacle, &out(r, 0));
  for (Eigen::Index i = 0; i < out.size(); ++i) out.data()[i] = std::sqrt(out.data()[i]);
  return out;
}

}  // namespace hybridmap
