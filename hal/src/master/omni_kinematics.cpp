#include "teleop/hal/master/omni_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace teleop::hal {
namespace {

Matrix3 rot_x(double a) noexcept {
  return Eigen::AngleAxisd(a, Vector3::UnitX()).matrix();
}
Matrix3 rot_y(double a) noexcept {
  return Eigen::AngleAxisd(a, Vector3::UnitY()).matrix();
}
Matrix3 rot_z(double a) noexcept {
  return Eigen::AngleAxisd(a, Vector3::UnitZ()).matrix();
}

/// Orientation of the forearm frame, Ry(-q1) Rx(-q3a) (see the header).
Matrix3 forearm_frame(const Vector3& joints_rad) noexcept {
  const double q3a = joints_rad.y() + joints_rad.z();
  return rot_y(-joints_rad.x()) * rot_x(-q3a);
}

}  // namespace

Vector3 OmniKinematics::position(const Vector3& joints_rad) const noexcept {
  const double q1 = joints_rad.x();
  const double q2 = joints_rad.y();
  const double q3a = q2 + joints_rad.z();
  const double l1 = geometry_.link1_m;
  const double l2 = geometry_.link2_m;
  const double reach = l1 * std::cos(q2) + l2 * std::sin(q3a);  // horizontal, toward the user
  const double height = l1 * std::sin(q2) - l2 * std::cos(q3a);
  return geometry_.shoulder_in_device_m +
         Vector3(-std::sin(q1) * reach, height, std::cos(q1) * reach);
}

Matrix3 OmniKinematics::jacobian(const Vector3& joints_rad) const noexcept {
  const double s1 = std::sin(joints_rad.x());
  const double c1 = std::cos(joints_rad.x());
  const double q2 = joints_rad.y();
  const double q3a = q2 + joints_rad.z();
  const double l1 = geometry_.link1_m;
  const double l2 = geometry_.link2_m;
  const double reach = l1 * std::cos(q2) + l2 * std::sin(q3a);
  // Partial derivatives w.r.t. q1, q2 with the absolute forearm angle q3a held fixed, and q3a.
  // The horizontal unit vector of the arm plane is (-s1, 0, c1).
  const Vector3 d_q1(-c1 * reach, 0.0, -s1 * reach);
  const double dr_q2 = -l1 * std::sin(q2);
  const Vector3 d_q2_abs(-s1 * dr_q2, l1 * std::cos(q2), c1 * dr_q2);
  const double dr_q3a = l2 * std::cos(q3a);
  const Vector3 d_q3_abs(-s1 * dr_q3a, l2 * std::sin(q3a), c1 * dr_q3a);
  Matrix3 jac;
  jac.col(0) = d_q1;
  jac.col(1) = d_q2_abs + d_q3_abs;  // q3a = q2 + q3: moving q2 also turns the forearm
  jac.col(2) = d_q3_abs;
  return jac;
}

Matrix3 OmniKinematics::orientation(const Vector3& joints_rad,
                                    const Vector3& gimbal_rad) const noexcept {
  const Vector3 g = gimbal_rad - geometry_.gimbal_offset_rad;
  return forearm_frame(joints_rad) * rot_y(g.x()) * rot_x(-g.y()) * rot_z(-g.z());
}

Pose OmniKinematics::pose(const Vector3& joints_rad, const Vector3& gimbal_rad) const noexcept {
  Pose out;
  out.position = position(joints_rad);
  out.orientation = Quaternion(orientation(joints_rad, gimbal_rad)).normalized();
  return out;
}

OmniIkResult OmniKinematics::inverse_position(const Vector3& position_m) const noexcept {
  const Vector3 d = position_m - geometry_.shoulder_in_device_m;
  const double l1 = geometry_.link1_m;
  const double l2 = geometry_.link2_m;
  OmniIkResult out;
  const double reach = std::hypot(d.x(), d.z());
  const double q1 = std::atan2(-d.x(), d.z());  // d = (-r sin q1, h, r cos q1)
  const double height = d.y();
  // Planar two-link arm in the (reach, height) plane with absolute link angles a1 = q2 and
  // a2 = q3a - pi/2; the relative angle beta = a2 - a1 = q3 - pi/2 lies in (-pi, 0).
  const double dist2 = reach * reach + height * height;
  const double cos_beta = (dist2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
  out.reachable = std::isfinite(cos_beta) && cos_beta >= -1.0 && cos_beta <= 1.0 && reach > 0.0;
  const double beta = -std::acos(std::clamp(cos_beta, -1.0, 1.0));
  const double q2 =
      std::atan2(height, reach) - std::atan2(l2 * std::sin(beta), l1 + l2 * std::cos(beta));
  out.joints_rad = Vector3(q1, q2, beta + std::numbers::pi / 2.0);
  return out;
}

Vector3 OmniKinematics::gimbal_for_orientation(const Vector3& joints_rad,
                                               const Matrix3& orientation) const noexcept {
  // M = Ry(a) Rx(b) Rz(c) with a = g1 - o1, b = -(g2 - o2), c = -(g3 - o3):
  // M(0,2) = sa cb, M(2,2) = ca cb, M(1,2) = -sb, M(1,0) = cb sc, M(1,1) = cb cc.
  const Matrix3 m = forearm_frame(joints_rad).transpose() * orientation;
  const double a = std::atan2(m(0, 2), m(2, 2));
  const double b = std::atan2(-m(1, 2), std::hypot(m(1, 0), m(1, 1)));
  const double c = std::atan2(m(1, 0), m(1, 1));
  return geometry_.gimbal_offset_rad + Vector3(a, -b, -c);
}

}  // namespace teleop::hal
