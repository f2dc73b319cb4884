#pragma once
// Private SO(3) helpers: the logarithmic map (rotation matrix -> rotation vector).
#include <cmath>

#include "teleop/control/types.hpp"

namespace teleop::control::detail {

/// log(R) as a rotation vector [rad] (axis * angle, angle in [0, pi]); robust near 0 and pi.
inline Vector3 log_so3(const Matrix3& r) noexcept {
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
