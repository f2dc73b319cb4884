#pragma once
// Plain description of a serial chain in standard (distal) Denavit-Hartenberg parameters, as parsed
// from config/robots/*.yaml by the daemon or built by the factories in robots.hpp.
//
// Convention (standard DH, the one of KDL's Frame::DH): the transform from link frame i-1 to link
// frame i is  T_i = Rz(theta_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i),  and joint i moves about / along
// the z axis of frame i-1.  Revolute joint: theta_i = q_i + theta_offset_rad, d_i = d_m.
// Prismatic joint: theta_i = theta_offset_rad, d_i = d_m + q_i.
// Tip pose = base * T_1 * ... * T_6 * tool.
#include <string>
#include <vector>

#include "teleop/core/types.hpp"

namespace teleop::control {

/// Kind of a joint.
enum class JointType {
  kRevolute,   ///< rotation about z_{i-1}; position [rad]
  kPrismatic,  ///< translation along z_{i-1}; position [m]
};

/// One row of a standard DH table plus the joint's limits.
struct DhJoint {
  JointType type{JointType::kRevolute};  ///< revolute or prismatic
  double a_m{0.0};                       ///< link length a_i [m] (along x_i)
  double alpha_rad{0.0};                 ///< link twist alpha_i [rad] (about x_i)
  double d_m{0.0};               ///< link offset d_i [m] (along z_{i-1}); added to q if prismatic
  double theta_offset_rad{0.0};  ///< joint angle offset [rad]; added to q if revolute
  double min{-3.14159};          ///< lower position limit [rad] or [m]
  double max{3.14159};           ///< upper position limit [rad] or [m]
  double max_velocity{1.0};      ///< velocity limit [rad/s] or [m/s], > 0
};

/// A complete chain: name, convention tag, joints (exactly kSlaveJoints), base and tool transforms.
struct ChainDescription {
  std::string name;                       ///< model name, e.g. "puma560_like"
  std::string convention{"standard_dh"};  ///< only "standard_dh" is supported
  std::vector<DhJoint> joints;            ///< one entry per joint, base to tip
  Isometry3 base{Isometry3::Identity()};  ///< world/base -> frame 0
  Isometry3 tool{Isometry3::Identity()};  ///< frame 6 -> tool tip (tool offset)
};

/// Transform from a translation `xyz_m` [m] and roll-pitch-yaw angles `rpy_rad` [rad] with the
/// URDF convention R = Rz(yaw) * Ry(pitch) * Rx(roll) (the `base`/`tool` keys of the robot YAML).
Isometry3 transform_from_xyz_rpy(const Vector3& xyz_m, const Vector3& rpy_rad) noexcept;

/// Checks a description; throws ParameterError naming the offending field
/// (e.g. "joints[2].max_velocity must be > 0").
void validate(const ChainDescription& chain);

}  // namespace teleop::control
