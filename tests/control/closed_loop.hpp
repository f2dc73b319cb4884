#pragma once
// Closed-loop simulation in simulated time for the control tests: a scripted master, the
// TeleopController at 1 kHz, and one JointServoPlant per slave joint. Reports the command and the
// measured tracking error against the master reference mapped by 1/k.
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "teleop/control/robots.hpp"
#include "teleop/control/servo_plant.hpp"
#include "teleop/control/teleop_controller.hpp"

namespace teleop::control::test {

/// A scripted master motion: tip position [m] (master frame) at time t [s], relative to its start.
struct MasterTrajectory {
  std::string name;
  std::function<Vector3(double)> position;  ///< displacement from the start point [m]
  double duration_s{1.0};
};

/// x-axis sine of amplitude `amplitude_m` at `hz`.
inline MasterTrajectory x_axis(const std::string& name, double amplitude_m, double hz,
                               double duration_s) {
  return {name,
          [=](double t) {
            return Vector3(amplitude_m * std::sin(2.0 * std::numbers::pi * hz * t), 0.0, 0.0);
          },
          duration_s};
}

/// Nearly conical pendulum: tip on a circle of `radius_m` at `hz` in the x-y plane, starting at the
/// circle's point on +x, with a slow height oscillation (`height_m` at `height_hz`).
inline MasterTrajectory cone(double radius_m, double hz, double height_m, double height_hz,
                             double duration_s) {
  return {"cone",
          [=](double t) {
            const double w = 2.0 * std::numbers::pi * hz;
            return Vector3(radius_m * (std::cos(w * t) - 1.0), radius_m * std::sin(w * t),
                           height_m * std::sin(2.0 * std::numbers::pi * height_hz * t));
          },
          duration_s};
}

/// A PUMA pose well inside the joint limits and away from singularities (smallest singular value
/// of J 0.23, |det J| 0.05): tip at (0.45, -0.15, 0.30) m.
inline JointVector puma_nominal() {
  JointVector q;
  q << 0.0, 0.3, 2.8, 0.0, 0.9, 0.0;
  return q;
}

/// Plant parameters of the paper-setting tests: 1 cycle delay, 1 ms lag, 2^17 counts/rev.
inline ServoPlantParams paper_plant(double max_velocity) {
  ServoPlantParams p;
  p.delay_cycles = 1;
  p.lag_time_constant_s = 0.001;
  p.max_velocity_rad_s = max_velocity;
  p.counts_per_unit = std::pow(2.0, 17) / (2.0 * std::numbers::pi);
  return p;
}

/// Figures of one closed-loop run.
struct RunResult {
  double max_command_error_m{0.0};        ///< max |FK(q_cmd) - reference|
  double max_measured_error_m{0.0};       ///< max |FK(q_measured) - reference| (after 50 ms)
  double rms_measured_error_m{0.0};       ///< RMS of the same
  double max_slave_speed_mps{0.0};        ///< max |d reference / dt|
  double max_orientation_error_rad{0.0};  ///< max angle of R_cmd R_ref^T
  double max_joint_speed_ratio{0.0};      ///< max |dq/dt| / limit over joints and cycles
  bool any_non_finite{false};
  int limited_cycles{0};
};

/// Runs `traj` through a controller on the PUMA-like arm, engaged from t = 0. With
/// `reference_ma_order` > 0 the reference is built from the window mean of the last n master
/// samples (computed directly here, the start sample repeated before t = 0), i.e. what a master
/// moving-average filter of that order should deliver.
inline RunResult run_closed_loop(const TeleopControllerConfig& config, const MasterTrajectory& traj,
                                 const JointVector& q0 = puma_nominal(), double dt = 0.001,
                                 int reference_ma_order = 0) {
  const ChainDescription desc = robots::puma560_like();
  TeleopController controller(desc, config);
  const SerialChain chain(desc);
  std::vector<JointServoPlant> plants;
  plants.reserve(kSlaveJoints);
  for (int i = 0; i < kSlaveJoints; ++i) {
    plants.emplace_back(paper_plant(chain.velocity_max()[i]), q0[i]);
  }
  controller.reset(q0);
  const Vector3 master_start(0.05, -0.02, 0.10);
  const Isometry3 x0 = chain.forward(q0);
  const Matrix3& reg = config.mapping.registration;
  const Vector3 k = config.mapping.k;
  auto master_ref = [&](double t) -> Vector3 {
    if (reference_ma_order <= 0) {
      return traj.position(t);
    }
    Vector3 sum = Vector3::Zero();
    for (int j = 0; j < reference_ma_order; ++j) {
      const double tj = std::round(t / dt - j) * dt;
      sum += traj.position(std::max(tj, 0.0));
    }
    return sum / reference_ma_order;
  };
  auto reference = [&](double t) -> Vector3 {
    return x0.translation() + (reg * master_ref(t)).cwiseQuotient(k);
  };

  RunResult r;
  double sum2 = 0.0;
  int n2 = 0;
  const int steps = static_cast<int>(std::lround(traj.duration_s / dt));
  JointVector q_meas = q0;
  for (int s = 0; s <= steps; ++s) {
    const double t = s * dt;
    StepInput in;
    in.master_position = master_start + traj.position(t);
    in.engaged = true;
    in.measured_joints = q_meas;
    in.dt_s = dt;
    const StepOutput out = controller.step(in);
    r.any_non_finite = r.any_non_finite || !out.joint_command.allFinite();
    if (out.flags.limited()) {
      ++r.limited_cycles;
    }
    for (int i = 0; i < kSlaveJoints; ++i) {
      r.max_joint_speed_ratio =
          std::max(r.max_joint_speed_ratio,
                   std::abs(out.increment[i]) / dt / controller.limits().velocity_max[i]);
    }
    const Isometry3 x_cmd = chain.forward(out.joint_command);
    r.max_command_error_m =
        std::max(r.max_command_error_m, (x_cmd.translation() - reference(t)).norm());
    r.max_orientation_error_rad =
        std::max(r.max_orientation_error_rad,
                 Eigen::AngleAxisd(x_cmd.linear() * x0.linear().transpose()).angle());
    const Vector3 v_ref =
        (reg * (traj.position(t + 1e-4) - traj.position(t - 1e-4))).cwiseQuotient(k) / 2e-4;
    r.max_slave_speed_mps = std::max(r.max_slave_speed_mps, v_ref.norm());
    // Plant: the command takes effect after the transport delay.
    for (int i = 0; i < kSlaveJoints; ++i) {
      q_meas[i] = plants[static_cast<std::size_t>(i)].step(out.joint_command[i], dt);
    }
    if (t + dt > 0.05) {
      const double e = (chain.forward(q_meas).translation() - reference(t + dt)).norm();
      r.max_measured_error_m = std::max(r.max_measured_error_m, e);
      sum2 += e * e;
      ++n2;
    }
  }
  r.rms_measured_error_m = n2 > 0 ? std::sqrt(sum2 / n2) : 0.0;
  return r;
}

}  // namespace teleop::control::test
