#pragma once
// Stage 7 of TeleopController::step(), the slave filter: the slave-side filter on the integrated
// joint command, then the joint limits and the tip speed limit again, against the previous output
// (the filter's lag must not let the output step past them). noexcept, allocation-free.
#include "teleop/control/joint_limits.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/control/tip_speed_limiter.hpp"
#include "teleop/control/vector_filter.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control::detail {

/// What stage 7 made of the integrated command.
struct SlaveStage {
  JointVector command{JointVector::Zero()};  ///< the new output before the fixture guard [rad|m]
  LimitFlags limits{};                       ///< the joint limits that acted on the output step
  bool tip_speed_limited{false};             ///< the tip speed limit scaled the output step
};

/// The slave filter `filter` on the integrated command `q_int` over `dt_s` [s], the output step
/// from the previous output `q_out` (tip `tip_out` [m], its forward kinematics) within `limits`
/// and `tip_limiter`. Filter kind kNone: `q_int` itself, untouched.
[[nodiscard]] inline SlaveStage filter_slave(VectorFilter<kSlaveJoints>& filter,
                                             const JointLimits& limits,
                                             const TipSpeedLimiter& tip_limiter,
                                             const SerialChain& chain, const JointVector& q_int,
                                             const JointVector& q_out, const Vector3& tip_out,
                                             double dt_s) noexcept {
  SlaveStage out;
  if (filter.kind() == FilterKind::kNone) {
    out.command = q_int;
    return out;
  }
  JointVector dq_out = filter.filter(q_int, dt_s) - q_out;
  out.limits = apply_joint_limits(limits, q_out, dt_s, dq_out);
  if (tip_limiter.max_speed_m_s() > 0.0) {
    out.tip_speed_limited = tip_limiter.limit(chain, tip_out, q_out, dt_s, dq_out);
  }
  out.command = q_out + dq_out;
  return out;
}

}  // namespace teleop::control::detail
