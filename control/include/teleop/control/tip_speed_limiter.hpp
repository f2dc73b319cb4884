#pragma once
// Cartesian speed limit of a chain's tip: a joint increment whose tip displacement in one cycle
// exceeds v_max * dt is scaled down uniformly (its direction in joint space kept) until the tip
// moves at most v_max * dt. Allocation-free; the forward kinematics is evaluated at most
// kMaxIterations + 1 times.
#include <vector>

#include "teleop/control/serial_chain.hpp"
#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Limits the commanded tip speed of a serial chain.
class TipSpeedLimiter {
 public:
  /// Scaling passes before the increment is dropped (the kinematics is nearly linear over one
  /// cycle: one pass normally suffices, the second corrects the curvature).
  static constexpr int kMaxIterations = 4;

  /// `max_speed_m_s` [m/s]: finite and > 0, or 0 = no limit; throws ParameterError.
  explicit TipSpeedLimiter(double max_speed_m_s);

  /// The constructor's rule (field "max_tip_speed_m_s"); empty = ok.
  static std::vector<FieldIssue> validate(double max_speed_m_s);

  /// Scales `dq` (in place) so that |tip(q_from + dq) - tip_from| <= max_speed * dt_s, where
  /// `tip_from` [m] is the tip position of `q_from` (base frame). Returns true if it scaled. An
  /// increment that does not come within the bound after kMaxIterations passes is set to zero.
  bool limit(const SerialChain& chain, const Vector3& tip_from, const JointVector& q_from,
             double dt_s, JointVector& dq) const noexcept;

  /// The limit [m/s] (0 = none).
  [[nodiscard]] double max_speed_m_s() const noexcept { return max_speed_m_s_; }

 private:
  double max_speed_m_s_;
};

}  // namespace teleop::control
