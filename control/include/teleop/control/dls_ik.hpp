#pragma once
// Inverse differential kinematics (eq. 3) by damped least squares:
//   dq = J^T (J J^T + lambda^2 I)^-1 dx
// with the damping rising near singularities from the manipulability w = sqrt(det(J J^T)) = |det J|
// (Nakamura & Hanafusa):  lambda^2 = lambda_max^2 (1 - w / w0)^2  for w < w0, else 0 (plain J^-1).
#include <vector>

#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Result of one DLS solve.
struct DlsResult {
  JointVector dq{JointVector::Zero()};  ///< joint increment [rad|m]
  double manipulability{0.0};           ///< w = |det J|
  double damping{0.0};                  ///< lambda used
  bool near_singular{false};            ///< w < w0
};

/// Damped-least-squares solver for a 6x6 Jacobian. Allocation-free.
class DampedLeastSquares {
 public:
  /// `damping_max` lambda_max >= 0 and `manipulability_threshold` w0 >= 0 (0 disables damping);
  /// throws ParameterError naming the bad value.
  DampedLeastSquares(double damping_max, double manipulability_threshold);

  /// The constructor's rules (fields "damping_max_m", "manipulability_threshold", as the `slave.ik`
  /// keys); empty = ok.
  static std::vector<FieldIssue> validate(double damping_max, double manipulability_threshold);

  /// Solves J dq = dx (dx = [dp [m]; dphi [rad]]).
  [[nodiscard]] DlsResult solve(const Matrix6& jac, const Vector6& dx) const noexcept;

  /// lambda_max.
  [[nodiscard]] double damping_max() const noexcept { return damping_max_; }
  /// w0.
  [[nodiscard]] double manipulability_threshold() const noexcept { return threshold_; }

 private:
  double damping_max_;
  double threshold_;
};

}  // namespace teleop::control
