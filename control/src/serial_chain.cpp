// Standard-DH forward kinematics and geometric Jacobian.
#include "teleop/control/serial_chain.hpp"

#include <cmath>

namespace teleop::control {

SerialChain::SerialChain(const ChainDescription& description) {
  validate(description);
  for (int i = 0; i < kSlaveJoints; ++i) {
    const auto& j = description.joints[static_cast<std::size_t>(i)];
    joints_[static_cast<std::size_t>(i)] = j;
    q_min_[i] = j.min;
    q_max_[i] = j.max;
    qd_max_[i] = j.max_velocity;
  }
  base_ = description.base;
  tool_ = description.tool;
  name_ = description.name;
}

Isometry3 SerialChain::link(int i, double q) const noexcept {
  const DhJoint& j = joints_[static_cast<std::size_t>(i)];
  const bool revolute = j.type == JointType::kRevolute;
  const double theta = revolute ? q + j.theta_offset_rad : j.theta_offset_rad;
  const double d = revolute ? j.d_m : j.d_m + q;
  const double ct = std::cos(theta);
  const double st = std::sin(theta);
  const double ca = std::cos(j.alpha_rad);
  const double sa = std::sin(j.alpha_rad);
  Isometry3 t;
  t.matrix() << ct, -st * ca, st * sa, j.a_m * ct,  //
      st, ct * ca, -ct * sa, j.a_m * st,            //
      0.0, sa, ca, d,                               //
      0.0, 0.0, 0.0, 1.0;
  return t;
}

Isometry3 SerialChain::forward(const JointVector& q) const noexcept {
  Isometry3 t = base_;
  for (int i = 0; i < kSlaveJoints; ++i) {
    t = t * link(i, q[i]);
  }
  return t * tool_;
}

void SerialChain::forward_and_jacobian(const JointVector& q, Isometry3& tip,
                                       Matrix6& jac) const noexcept {
  // Axis z_{i-1} and origin p_{i-1} of the frame each joint moves about, in the base frame.
  std::array<Vector3, kSlaveJoints> axis{};
  std::array<Vector3, kSlaveJoints> origin{};
  Isometry3 t = base_;
  for (int i = 0; i < kSlaveJoints; ++i) {
    axis[static_cast<std::size_t>(i)] = t.linear().col(2);
    origin[static_cast<std::size_t>(i)] = t.translation();
    t = t * link(i, q[i]);
  }
  tip = t * tool_;
  const Vector3 p = tip.translation();
  for (int i = 0; i < kSlaveJoints; ++i) {
    const Vector3& z = axis[static_cast<std::size_t>(i)];
    if (joints_[static_cast<std::size_t>(i)].type == JointType::kRevolute) {
      jac.block<3, 1>(0, i) = z.cross(p - origin[static_cast<std::size_t>(i)]);
      jac.block<3, 1>(3, i) = z;
    } else {
      jac.block<3, 1>(0, i) = z;
      jac.block<3, 1>(3, i).setZero();
    }
  }
}

Matrix6 SerialChain::jacobian(const JointVector& q) const noexcept {
  Isometry3 tip;
  Matrix6 jac;
  forward_and_jacobian(q, tip, jac);
  return jac;
}

}  // namespace teleop::control
