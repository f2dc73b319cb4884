// Joint-space limits: scale the whole step for velocity and increment limits, clamp positions.
#include "teleop/control/joint_limits.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::control {

LimitFlags apply_joint_limits(const JointLimits& limits, const JointVector& q, double dt_s,
                              JointVector& dq) noexcept {
  LimitFlags flags;
  double velocity_scale = 1.0;
  double increment_scale = 1.0;
  for (int i = 0; i < kSlaveJoints; ++i) {
    const double mag = std::abs(dq[i]);
    const double v_bound = limits.velocity_max[i] * dt_s;
    if (mag > v_bound) {
      velocity_scale = std::max(velocity_scale, mag / v_bound);
    }
    const double inc_bound = limits.max_increment[i];
    if (mag > inc_bound) {
      increment_scale = std::max(increment_scale, mag / inc_bound);
    }
  }
  const double scale = std::max(velocity_scale, increment_scale);
  if (scale > 1.0) {
    dq /= scale;
    flags.velocity = velocity_scale > 1.0;
    flags.increment = increment_scale > 1.0;
  }
  for (int i = 0; i < kSlaveJoints; ++i) {
    const double next = q[i] + dq[i];
    if (next > limits.position_max[i] && dq[i] > 0.0) {
      dq[i] = std::max(limits.position_max[i] - q[i], 0.0);
      flags.position = true;
    } else if (next < limits.position_min[i] && dq[i] < 0.0) {
      dq[i] = std::min(limits.position_min[i] - q[i], 0.0);
      flags.position = true;
    }
  }
  return flags;
}

bool within_position_limits(const JointLimits& limits, const JointVector& q) noexcept {
  return q.allFinite() &&
         (q.array() >= limits.position_min.array() - kPositionLimitTolerance).all() &&
         (q.array() <= limits.position_max.array() + kPositionLimitTolerance).all();
}

JointVector clamp_to_position_limits(const JointLimits& limits, const JointVector& q) noexcept {
  return q.cwiseMax(limits.position_min).cwiseMin(limits.position_max);
}

}  // namespace teleop::control
