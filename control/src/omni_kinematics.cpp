#include "teleop/control/omni_kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace teleop::control {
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

}  // namespace

Vector3 OmniKinematics::position(const Vector3& joints_rad) const noexcept {
  const double q1 = joints_rad.x();
  const double q2 = joints_rad.y();
  const double q3a = q2 + joints_rad.z();
  const double l1 = geometry_.link1_m;
  const double l2 = geometry_.link2_m;
  const double reach = l1 * std::cos(q2) + l2 * std::sin(q3a);  // horizontal, away from the user
  const double height = l1 * std::sin(q2) - l2 * std::cos(q3a);
  return geometry_.shoulder_in_device_m +
         Vector3(-std::sin(q1) * reach, height, -std::cos(q1) * reach);
}

Matrix3 OmniKinematics::jacobian(const Vector3& joints_rad) const noexcept {
  const double s1 = std::sin(joints_rad.x());
  const double c1 = std::cos(joints_rad.x());
  const double q2 = joints_rad.y();
  const double q3a = q2 + joints_rad.z();
  const double l1 = geometry_.link1_m;
  const double l2 = geometry_.link2_m;
  const double reach = l1 * std::cos(q2) + l2 * std::sin(q3a);
  // Partial derivatives with the absolute forearm angle q3a held fixed / varied.
  const Vector3 d_q1(-c1 * reach, 0.0, s1 * reach);
  const Vector3 d_q2_abs(s1 * l1 * std::sin(q2), l1 * std::cos(q2), c1 * l1 * std::sin(q2));
  const Vector3 d_q3_abs(-s1 * l2 * std::cos(q3a), l2 * std::sin(q3a), -c1 * l2 * std::cos(q3a));
  Matrix3 jac;
  jac.col(0) = d_q1;
  jac.col(1) = d_q2_abs + d_q3_abs;  // q3a = q2 + q3: moving q2 also moves the forearm
  jac.col(2) = d_q3_abs;
  return jac;
}

Matrix3 OmniKinematics::orientation(const Vector3& joints_rad,
                                    const Vector3& gimbal_rad) const noexcept {
  const double q3a = joints_rad.y() + joints_rad.z();
  return rot_y(joints_rad.x()) * rot_x(q3a) * rot_y(gimbal_rad.x()) * rot_x(gimbal_rad.y()) *
         rot_z(gimbal_rad.z());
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
  const double q1 = std::atan2(-d.x(), -d.z());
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
  const double q3a = joints_rad.y() + joints_rad.z();
  // M = Ry(g1) Rx(g2) Rz(g3): M(0,2) = s1 c2, M(2,2) = c1 c2, M(1,2) = -s2, M(1,0) = c2 s3,
  // M(1,1) = c2 c3.
  const Matrix3 m = (rot_y(joints_rad.x()) * rot_x(q3a)).transpose() * orientation;
  const double g2 = std::atan2(-m(1, 2), std::hypot(m(1, 0), m(1, 1)));
  const double g1 = std::atan2(m(0, 2), m(2, 2));
  const double g3 = std::atan2(m(1, 0), m(1, 1));
  return {g1, g2, g3};
}

}  // namespace teleop::control
