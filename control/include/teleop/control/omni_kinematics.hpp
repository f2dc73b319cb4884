#pragma once
// Kinematic model of the Phantom Omni / Geomagic Touch master
// (docs/reference.md#openhaptics-hd-api, #phantom-omni-geometry). Pure Eigen, no I/O, no
// allocation.
//
// Frames (all right-handed):
//   * Device frame D = the frame of HD_CURRENT_POSITION. Facing the device: +x right, +y up,
//     +z toward the user. Positions [m] (the HD API reports mm; the HAL converts).
//   * Shoulder point S: intersection of the waist axis (vertical, +y) with the shoulder axis
//     (horizontal). The model places S at `shoulder_in_device_m` in D.
//
// Joints (the convention of MasterSample::joint_angles_rad):
//   q1 waist     rotation about +y of D; q1 > 0 turns the arm toward -x (right-hand rule about +y).
//   q2 shoulder  elevation of the upper arm (link 1); q2 > 0 raises it.
//   q3 elbow     angle of the forearm (link 2) RELATIVE to the upper arm. The HD API reports the
//                third joint relative to the base (absolute forearm pitch q3_abs = q2 + q3);
//                use from_hd_joint_angles() / to_hd_joint_angles() to convert.
// Zero configuration (q = 0): the upper arm is horizontal, pointing away from the user (-z), the
// forearm hangs straight down (-y): the tip is at S + (0, -l2, -l1). Elbow at right angle: the best
// conditioned posture. Singular when the links are collinear (q3 = +-pi/2) or the tip is on the
// waist axis (horizontal reach 0).
//
//   p(q) = S + Ry(q1) * (0, l1 sin q2 - l2 cos q3a, -(l1 cos q2 + l2 sin q3a)),   q3a = q2 + q3.
//
// Gimbal (stylus orientation, MasterSample::gimbal_angles_rad = g1, g2, g3):
//   R(q, g) = Ry(q1) * Rx(q3a) * Ry(g1) * Rx(g2) * Rz(g3)
// i.e. the forearm frame Ry(q1)Rx(q3a) (its -y axis points along the forearm), then yaw g1, pitch
// g2, roll g3 of the stylus about its own axis (z). With all angles zero the stylus frame coincides
// with the device frame.
#include "teleop/control/types.hpp"

namespace teleop::control {

/// Geometry of the Omni model.
struct OmniGeometry {
  double link1_m{0.133};  ///< upper arm length, shoulder axis to elbow axis [m]
  double link2_m{0.133};  ///< forearm length, elbow axis to gimbal centre (tip) [m]
  /// Shoulder point S in the device frame [m]. Default: the tip of the zero configuration is the
  /// device-frame origin (S = (0, l2, l1)).
  Vector3 shoulder_in_device_m{0.0, 0.133, 0.133};
};

/// Result of the position inverse kinematics.
struct OmniIkResult {
  Vector3 joints_rad{Vector3::Zero()};  ///< q1, q2, q3 (q3 relative to q2) [rad]
  bool reachable{false};  ///< false when the point is out of reach (the result is the closest pose)
};

/// The Phantom Omni kinematic model (see the file comment for frames and conventions).
class OmniKinematics {
 public:
  /// Model with the default geometry (links 0.133 m).
  OmniKinematics() noexcept = default;
  /// Model with the given geometry.
  explicit OmniKinematics(const OmniGeometry& geometry) noexcept : geometry_(geometry) {}

  /// The geometry.
  [[nodiscard]] const OmniGeometry& geometry() const noexcept { return geometry_; }

  /// Tip position [m] in the device frame from the position joints (q3 relative) [rad].
  [[nodiscard]] Vector3 position(const Vector3& joints_rad) const noexcept;

  /// 3x3 position Jacobian dp/dq [m/rad] w.r.t. (q1, q2, q3 relative): eq. 2 on the master side,
  /// tip velocity = jacobian(q) * qdot.
  [[nodiscard]] Matrix3 jacobian(const Vector3& joints_rad) const noexcept;

  /// Stylus orientation from the position joints and the gimbal angles [rad].
  [[nodiscard]] Matrix3 orientation(const Vector3& joints_rad,
                                    const Vector3& gimbal_rad) const noexcept;

  /// Full stylus pose (position and orientation).
  [[nodiscard]] Pose pose(const Vector3& joints_rad, const Vector3& gimbal_rad) const noexcept;

  /// Position inverse kinematics: the Omni's mechanically possible branch, q3 in (-pi/2, pi/2)
  /// (elbow bent, forearm below the upper-arm line), reach > 0. Unreachable points give the
  /// closest pose on the same ray and reachable = false.
  [[nodiscard]] OmniIkResult inverse_position(const Vector3& position_m) const noexcept;

  /// Gimbal angles [rad] that give the stylus orientation `orientation` at the position joints
  /// `joints_rad` (inverse of orientation(); g2 in [-pi/2, pi/2]).
  [[nodiscard]] Vector3 gimbal_for_orientation(const Vector3& joints_rad,
                                               const Matrix3& orientation) const noexcept;

  /// Converts HD joint angles (third joint relative to the base) to this model's (relative to q2).
  [[nodiscard]] static Vector3 from_hd_joint_angles(const Vector3& hd_rad) noexcept {
    return {hd_rad.x(), hd_rad.y(), hd_rad.z() - hd_rad.y()};
  }
  /// Converts this model's joint angles to the HD convention (third joint relative to the base).
  [[nodiscard]] static Vector3 to_hd_joint_angles(const Vector3& joints_rad) noexcept {
    return {joints_rad.x(), joints_rad.y(), joints_rad.z() + joints_rad.y()};
  }

 private:
  OmniGeometry geometry_{};
};

}  // namespace teleop::control
