#include "teleop/control/tip_speed_limiter.hpp"

#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

TipSpeedLimiter::TipSpeedLimiter(double max_speed_m_s) : max_speed_m_s_(max_speed_m_s) {
  const std::vector<FieldIssue> issues = validate(max_speed_m_s);
  if (!issues.empty()) {
    throw ParameterError(describe(issues));
  }
}

std::vector<FieldIssue> TipSpeedLimiter::validate(double max_speed_m_s) {
  std::vector<FieldIssue> out;
  if (!std::isfinite(max_speed_m_s) || max_speed_m_s < 0.0) {
    out.push_back({"max_tip_speed_m_s", "tip speed limit '" + format_number(max_speed_m_s) +
                                            "' is not allowed; allowed: finite and >= 0 m/s "
                                            "(0 = no limit)"});
  }
  return out;
}

bool TipSpeedLimiter::limit(const SerialChain& chain, const Vector3& tip_from,
                            const JointVector& q_from, double dt_s,
                            JointVector& dq) const noexcept {
  if (max_speed_m_s_ <= 0.0 || !(dt_s > 0.0)) {
    return false;
  }
  const double bound = max_speed_m_s_ * dt_s;
  double d = (chain.forward(q_from + dq).translation() - tip_from).norm();
  if (d <= bound) {
    return false;
  }
  for (int i = 0; i < kMaxIterations; ++i) {
    // Aim a little inside the bound so that the curvature of the next pass rarely needs a third.
    dq *= (bound * (1.0 - 1e-9)) / d;
    d = (chain.forward(q_from + dq).translation() - tip_from).norm();
    if (d <= bound) {
      return true;
    }
  }
  dq.setZero();
  return true;
}

}  // namespace teleop::control
