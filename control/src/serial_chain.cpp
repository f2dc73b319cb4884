// Standard-DH forward kinematics and geometric Jacobian.
#include "teleop/control/serial_chain.hpp"

#include <cmath>

namespace teleop::control {

SerialChain::SerialChain(const ChainDescription& description) {
  validate(description);
  for (int i = 0; i < kSlaveJoints; ++i) {
    const auto& j = description.joints[static_cast<std::size_t>(i)];
    joints_[static_cast<std::size_t>(i)] = j;
    cos_alpha_[static_cast<std::size_t>(i)] = std::cos(j.alpha_rad);
    sin_alpha_[static_cast<std::size_t>(i)] = std::sin(j.alpha_rad);
    q_min_[i] = j.min;
    q_max_[i] = j.max;
    qd_max_[i] = j.max_velocity;
  }
  base_ = description.base;
  tool_ = description.tool;
  name_ = description.name;
}

namespace {

/// Advances (r, p) by one standard-DH link without forming 4x4 products:
/// R' = R Rz(theta) Rx(alpha), p' = p + d z + a x'.
inline void advance(Matrix3& r, Vector3& p, double theta, double d, double a, double ca,
                    double sa) noexcept {
  const double ct = std::cos(theta);
  const double st = std::sin(theta);
  const Vector3 x = ct * r.col(0) + st * r.col(1);
  const Vector3 u = ct * r.col(1) - st * r.col(0);
  const Vector3 z = r.col(2);
  p += d * z + a * x;
  r.col(0) = x;
  r.col(1) = ca * u + sa * z;
  r.col(2) = ca * z - sa * u;
}

}  // namespace

Isometry3 SerialChain::forward(const JointVector& q) const noexcept {
  Matrix3 r = base_.linear();
  Vector3 p = base_.translation();
  for (int i = 0; i < kSlaveJoints; ++i) {
    const auto n = static_cast<std::size_t>(i);
    const DhJoint& j = joints_[n];
    const bool revolute = j.type == JointType::kRevolute;
    advance(r, p, revolute ? q[i] + j.theta_offset_rad : j.theta_offset_rad,
            revolute ? j.d_m : j.d_m + q[i], j.a_m, cos_alpha_[n], sin_alpha_[n]);
  }
  Isometry3 tip = Isometry3::Identity();
  tip.translation() = p + r * tool_.translation();
  tip.linear() = r * tool_.linear();
  return tip;
}

void SerialChain::forward_and_jacobian(const JointVector& q, Isometry3& tip,
                                       Matrix6& jac) const noexcept {
  // Axis z_{i-1} and origin p_{i-1} of the frame each joint moves about, in the base frame.
  std::array<Vector3, kSlaveJoints> axis{};
  std::array<Vector3, kSlaveJoints> origin{};
  Matrix3 r = base_.linear();
  Vector3 p = base_.translation();
  for (int i = 0; i < kSlaveJoints; ++i) {
    const auto n = static_cast<std::size_t>(i);
    const DhJoint& j = joints_[n];
    axis[n] = r.col(2);
    origin[n] = p;
    const bool revolute = j.type == JointType::kRevolute;
    advance(r, p, revolute ? q[i] + j.theta_offset_rad : j.theta_offset_rad,
            revolute ? j.d_m : j.d_m + q[i], j.a_m, cos_alpha_[n], sin_alpha_[n]);
  }
  tip.setIdentity();
  tip.translation() = p + r * tool_.translation();
  tip.linear() = r * tool_.linear();
  const Vector3 pe = tip.translation();
  for (int i = 0; i < kSlaveJoints; ++i) {
    const auto n = static_cast<std::size_t>(i);
    if (joints_[n].type == JointType::kRevolute) {
      jac.block<3, 1>(0, i) = axis[n].cross(pe - origin[n]);
      jac.block<3, 1>(3, i) = axis[n];
    } else {
      jac.block<3, 1>(0, i) = axis[n];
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
