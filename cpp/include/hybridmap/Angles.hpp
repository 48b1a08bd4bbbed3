/// @file Angles.hpp
/// @brief pi and angle wrapping, shared by the robot, VFH+ and the tests.
#pragma once

#include <cmath>

namespace hybridmap {

constexpr double kPi = 3.14159265358979323846;
constexpr double kTwoPi = 2.0 * kPi;

/// Angle wrapped to (-pi, pi]: the one value a - k * kTwoPi in that range. Exact (fmod is exact
/// and every subtraction below is exact by Sterbenz's lemma), so it equals
/// std::remainder(a, kTwoPi) with -pi mapped to pi, except that a negative multiple of kTwoPi
/// gives +0 where remainder gives -0. The loop is cheaper for the small angles VFH+ passes.
/// NaN and infinities give NaN.
inline double wrap_angle(double a) {
  if (a > 4.0 * kPi || a < -4.0 * kPi) a = std::fmod(a, kTwoPi);
  while (a > kPi) a -= kTwoPi;
  while (a <= -kPi) a += kTwoPi;
  return a;
}

/// Angle wrapped to [0, 2 pi).
inline double wrap_positive(double a) {
  a = std::fmod(a, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  if (a >= kTwoPi) a -= kTwoPi;
  return a;
}

}  // namespace hybridmap
