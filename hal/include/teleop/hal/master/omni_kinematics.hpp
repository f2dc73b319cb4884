#pragma once
// Kinematic model of the Phantom Omni / Geomagic Touch master, as the HD API itself computes
// HD_CURRENT_POSITION and the rotation of HD_CURRENT_TRANSFORM from the joint and gimbal angles
// (docs/reference.md#openhaptics-hd-api, #phantom-omni-geometry: the sources, and the recorded
// device data the model reproduces). Pure Eigen, no I/O, no allocation.
//
// Frames (all right-handed):
//   * Device frame D = the frame of HD_CURRENT_POSITION. Facing the device: +x right, +y up,
//     +z toward the user. Positions [m] (the HD API reports mm; the HAL converts).
//   * Shoulder point S: intersection of the waist axis (vertical, +y) with the shoulder axis
//     (horizontal); `shoulder_in_device_m`, by default (0, 23.35, -168.35) mm: 170 mm behind the
//     device origin, so the workspace around the origin is well inside the reach l1 + l2.
//
// Joints (the convention of MasterSample::joint_angles_rad, q = (q1, q2, q3)):
//   q1 waist     rotation about the vertical; q1 > 0 swings the tip toward -x (the arm turns by
//                -q1 about +y). HD joint 1.
//   q2 shoulder  elevation of the upper arm (link 1) above the horizontal; q2 > 0 raises the
//                elbow. HD joint 2.
//   q3 elbow     angle of the forearm (link 2) RELATIVE to the upper arm. The HD API reports the
//                third joint relative to the base (the absolute forearm angle q3a = q2 + q3);
//                use from_hd_joint_angles() / to_hd_joint_angles() to convert.
// Zero configuration (q = 0): the upper arm is horizontal and points from the shoulder TOWARD the
// user (+z), the forearm hangs straight down (-y), the tip is at S + (0, -l2, l1) =
// (0, -110, -35) mm. Elbow at a right angle: the best conditioned posture.
//
//   r    = l1 cos q2 + l2 sin q3a                         (horizontal reach from the waist axis)
//   p(q) = S + (-r sin q1, l1 sin q2 - l2 cos q3a, r cos q1)
//
// |p - S|^2 = l1^2 + l2^2 + 2 l1 l2 sin q3, and det(dp/dq) = -l1 l2 r cos q3: singular when the
// links are collinear (q3 = +-pi/2: arm stretched or folded) or the tip is on the waist axis
// (r = 0, where q1 is undefined; behind the workspace, at x = 0, z = S.z).
//
// Gimbal (stylus orientation, MasterSample::gimbal_angles_rad = g1, g2, g3 as the HD API reports
// them in HD_CURRENT_GIMBAL_ANGLES; offsets o = `gimbal_offset_rad`):
//   R(q, g) = Ry(-q1) * Rx(-q3a) * Ry(g1 - o1) * Rx(-(g2 - o2)) * Rz(-(g3 - o3))
// i.e. the forearm frame Ry(-q1) Rx(-q3a) (its -y axis points along the forearm, from the elbow to
// the tip), then the stylus yaw about the forearm's y, its pitch about the yoke's x and its roll
// about the stylus's own axis (z). R = I when every angle is zero (o = 0): the stylus frame is
// then the device frame. The gimbal is singular (yaw and roll about one axis) at
// g2 - o2 = +-pi/2.
#include "teleop/core/types.hpp"

namespace teleop::hal {

/// Geometry of the Omni model (defaults: the HD API's own,
/// docs/reference.md#phantom-omni-geometry).
struct OmniGeometry {
  double link1_m{0.13335};  ///< upper arm length, shoulder axis to elbow axis [m] (5.25 in)
  double link2_m{0.13335};  ///< forearm length, elbow axis to gimbal centre (tip) [m] (5.25 in)
  /// Shoulder point S in the device frame [m]: with the default links the tip of the zero
  /// configuration is at (0, -0.110, -0.035) m, where the HD API puts it.
  Vector3 shoulder_in_device_m{0.0, 0.02335, -0.16835};
  /// Gimbal angle zero offsets o [rad], subtracted from the reported gimbal angles before they
  /// rotate the stylus (device-dependent; 0 reproduces HD_CURRENT_TRANSFORM of the HD API).
  Vector3 gimbal_offset_rad{0.0, 0.0, 0.0};
};

/// Result of the position inverse kinematics.
struct OmniIkResult {
  Vector3 joints_rad{Vector3::Zero()};  ///< q1, q2, q3 (q3 relative to q2) [rad]
  bool reachable{false};  ///< false when the point is out of reach (the result is the closest pose)
};

/// The Phantom Omni kinematic model (see the file comment for frames and conventions).
class OmniKinematics {
 public:
  /// Model with the default geometry (links 0.13335 m, the HD API's shoulder point).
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

  /// Stylus orientation (the rotation of HD_CURRENT_TRANSFORM) from the position joints and the
  /// gimbal angles as reported [rad].
  [[nodiscard]] Matrix3 orientation(const Vector3& joints_rad,
                                    const Vector3& gimbal_rad) const noexcept;

  /// Full stylus pose (position and orientation).
  [[nodiscard]] Pose pose(const Vector3& joints_rad, const Vector3& gimbal_rad) const noexcept;

  /// Position inverse kinematics: the Omni's mechanically possible branch, q3 in (-pi/2, pi/2)
  /// (the elbow bent, the forearm below the upper-arm line), horizontal reach r > 0, q1 in
  /// (-pi, pi]. Unreachable points (farther than l1 + l2 from S, or on the waist axis) give the
  /// closest pose on the same ray from S and reachable = false.
  [[nodiscard]] OmniIkResult inverse_position(const Vector3& position_m) const noexcept;

  /// Gimbal angles [rad] (as the device reports them, offsets included) that give the stylus
  /// orientation `orientation` at the position joints `joints_rad`: the inverse of orientation(),
  /// with g2 - o2 in [-pi/2, pi/2] and g1 - o1, g3 - o3 within +-pi.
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

}  // namespace teleop::hal
