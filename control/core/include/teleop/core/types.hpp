#pragma once
// Fixed-size Eigen types shared by the whole project. Units: lengths [m], angles [rad],
// prismatic joints [m]; velocities per second.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace teleop {

/// Number of joints of the slave arm (6-DOF).
inline constexpr int kSlaveJoints = 6;

using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Quaternion = Eigen::Quaterniond;
using Isometry3 = Eigen::Isometry3d;

/// Slave joint vector: [rad] for revolute joints, [m] for prismatic joints.
using JointVector = Eigen::Matrix<double, kSlaveJoints, 1>;

/// A rigid pose: position [m] and orientation (unit quaternion).
struct Pose {
  Vector3 position{Vector3::Zero()};               ///< [m]
  Quaternion orientation{Quaternion::Identity()};  ///< unit quaternion
};

}  // namespace teleop
