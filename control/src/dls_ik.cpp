// Damped least squares with manipulability-based damping.
#include "teleop/control/dls_ik.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

DampedLeastSquares::DampedLeastSquares(double damping_max, double manipulability_threshold)
    : damping_max_(damping_max), threshold_(manipulability_threshold) {
  const std::vector<FieldIssue> issues = validate(damping_max, manipulability_threshold);
  if (!issues.empty()) {
    throw ParameterError(describe(issues));
  }
}

std::vector<FieldIssue> DampedLeastSquares::validate(double damping_max,
                                                     double manipulability_threshold) {
  std::vector<FieldIssue> out;
  if (!std::isfinite(damping_max) || damping_max < 0.0) {
    out.push_back({"damping_max_m", "'" + format_number(damping_max) +
                                        "' is not allowed; allowed: finite and >= 0 [m]"});
  }
  if (!std::isfinite(manipulability_threshold) || manipulability_threshold < 0.0) {
    out.push_back({"manipulability_threshold",
                   "'" + format_number(manipulability_threshold) +
                       "' is not allowed; allowed: finite and >= 0 (0 disables the damping)"});
  }
  return out;
}

DlsResult DampedLeastSquares::solve(const Matrix6& jac, const Vector6& dx) const noexcept {
  DlsResult r;
  const Eigen::PartialPivLU<Matrix6> lu(jac);
  r.manipulability = std::abs(lu.determinant());
  double lambda2 = 0.0;
  if (threshold_ > 0.0 && r.manipulability < threshold_) {
    r.near_singular = true;
    const double ratio = 1.0 - r.manipulability / threshold_;
    lambda2 = damping_max_ * damping_max_ * ratio * ratio;
  }
  if (lambda2 > 0.0) {
    r.damping = std::sqrt(lambda2);
    const Matrix6 a = jac * jac.transpose() + lambda2 * Matrix6::Identity();
    r.dq = jac.transpose() * a.ldlt().solve(dx);
    return r;
  }
  r.dq = lu.solve(dx);
  if (!r.dq.allFinite()) {
    // Exactly singular with damping disabled: fall back to a tiny damping rather than inf/NaN.
    constexpr double kFallback2 = 1e-12;
    r.damping = std::sqrt(kFallback2);
    const Matrix6 a = jac * jac.transpose() + kFallback2 * Matrix6::Identity();
    r.dq = jac.transpose() * a.ldlt().solve(dx);
  }
  return r;
}

}  // namespace teleop::control
