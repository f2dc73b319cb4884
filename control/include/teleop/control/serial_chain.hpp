#pragma once
// Forward kinematics and the 6x6 geometric Jacobian (eq. 1-2) of a 6-joint serial chain given in
// standard DH parameters (see chain_description.hpp). Fixed-size, allocation-free, noexcept after
// construction.
#include <array>
#include <string>

#include "teleop/control/chain_description.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// A kinematic chain ready for real-time evaluation.
class SerialChain {
 public:
  /// Validates and copies `description` (may allocate; throws ParameterError).
  explicit SerialChain(const ChainDescription& description);

  /// Tip pose (base frame) for joint positions `q` [rad|m].
  [[nodiscard]] Isometry3 forward(const JointVector& q) const noexcept;

  /// Geometric Jacobian at `q`: rows 0-2 linear velocity of the tip [m/s], rows 3-5 angular
  /// velocity [rad/s], both in the base frame, reference point = tool tip.
  [[nodiscard]] Matrix6 jacobian(const JointVector& q) const noexcept;

  /// Tip pose and Jacobian in one pass (cheaper than calling both).
  void forward_and_jacobian(const JointVector& q, Isometry3& tip, Matrix6& jac) const noexcept;

  /// Joint description i (0-based).
  [[nodiscard]] const DhJoint& joint(int i) const noexcept {
    return joints_[static_cast<std::size_t>(i)];
  }
  /// Lower position limits [rad|m].
  [[nodiscard]] const JointVector& position_min() const noexcept { return q_min_; }
  /// Upper position limits [rad|m].
  [[nodiscard]] const JointVector& position_max() const noexcept { return q_max_; }
  /// Velocity limits [rad/s|m/s].
  [[nodiscard]] const JointVector& velocity_max() const noexcept { return qd_max_; }
  /// Model name.
  [[nodiscard]] const std::string& name() const noexcept { return name_; }
  /// Base transform.
  [[nodiscard]] const Isometry3& base() const noexcept { return base_; }
  /// Tool transform.
  [[nodiscard]] const Isometry3& tool() const noexcept { return tool_; }

 private:
  std::array<DhJoint, kSlaveJoints> joints_{};
  std::array<double, kSlaveJoints> cos_alpha_{};  ///< cached cos(alpha_i)
  std::array<double, kSlaveJoints> sin_alpha_{};  ///< cached sin(alpha_i)
  JointVector q_min_{JointVector::Zero()};
  JointVector q_max_{JointVector::Zero()};
  JointVector qd_max_{JointVector::Zero()};
  Isometry3 base_{Isometry3::Identity()};
  Isometry3 tool_{Isometry3::Identity()};
  std::string name_;
};

}  // namespace teleop::control
