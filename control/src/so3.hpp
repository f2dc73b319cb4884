#pragma once
// Private SO(3) helpers: the logarithmic map (rotation matrix -> rotation vector).
#include <cmath>

#include "teleop/core/types.hpp"

namespace teleop::control::detail {

/// log(R) as a rotation vector [rad] (axis * angle, angle in [0, pi]); robust near 0 and pi.
/// Below about 154 degrees straight from the matrix: the skew part is 2 sin(a) n and the trace
/// 1 + 2 cos(a), so a = atan2(|skew|, trace - 1) with no square root of a difference (the control
/// step takes three logs of small rotations per cycle); above it through the unit quaternion, whose
/// vector part fixes the axis where sin(a) vanishes.
inline Vector3 log_so3(const Matrix3& r) noexcept {
  const Vector3 skew(r(2, 1) - r(1, 2), r(0, 2) - r(2, 0), r(1, 0) - r(0, 1));  // 2 sin(a) n
  const double two_cos = r(0, 0) + r(1, 1) + r(2, 2) - 1.0;                     // 2 cos(a)
  if (two_cos > -1.8) {
    const double s2 = skew.squaredNorm();  // 4 sin^2(a)
    if (s2 < 1e-8) {
      // a < 5e-5: a / sin(a) = 1 + a^2 / 6 + O(a^4), a^2 ~ s2 / 4; no atan2 for the usual case
      // of a step's small rotations (relative error < 1e-18).
      return (0.5 * (1.0 + s2 / 24.0)) * skew;
    }
    const double two_sin = std::sqrt(s2);
    return (std::atan2(two_sin, two_cos) / two_sin) * skew;
  }
  Quaternion q(r);
  if (q.w() < 0.0) {
    q.coeffs() = -q.coeffs();
  }
  const Vector3 v = q.vec();
  const double n = v.norm();
  if (n < 1e-12) {
    return 2.0 * v;  // first order: angle ~ 2|v|, w ~ 1
  }
  return (2.0 * std::atan2(n, q.w()) / n) * v;
}

}  // namespace teleop::control::detail
