// TeleopController behaviour: configuration validation, invalid inputs, registration, locks,
// orientation tracking, limits (velocity scaling keeps direction, position, increment, workspace),
// master-Jacobian velocity source, slave-side filter.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "closed_loop.hpp"
#include "teleop/control/config_names.hpp"
#include "teleop/control/joint_limits.hpp"
#include "teleop/control/parameter_error.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 0.001;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

StepInput engaged_at(const Vector3& master, const JointVector& measured) {
  StepInput in;
  in.master_position = master;
  in.engaged = true;
  in.measured_joints = measured;
  in.dt_s = kDt;
  return in;
}

void expect_rejects(const TeleopControllerConfig& c, const std::string& field) {
  try {
    const TeleopController controller(robots::puma560_like(), c);
    ADD_FAILURE() << "expected ParameterError naming " << field;
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, RejectsBadFieldsNamingThem) {
  TeleopControllerConfig c;
  c.mapping.k = Vector3(1.0, 0.0, 1.0);
  expect_rejects(c, "mapping.k[1]");
  c = {};
  c.mapping.kd = 0.0;
  expect_rejects(c, "mapping.kd");
  c = {};
  c.mapping.kp = 3.0;  // Kp/Kd T = 3 -> unstable discrete pole
  expect_rejects(c, "kp/kd");
  c = {};
  c.mapping.registration = Matrix3::Identity();
  c.mapping.registration(0, 0) = -1.0;  // reflection
  expect_rejects(c, "mapping.registration");
  c = {};
  c.velocity_limits = JointVector::Constant(100.0);
  expect_rejects(c, "velocity_limits[0]");
  c = {};
  JointVector lo = robots::puma560_like().joints[0].min * JointVector::Ones();
  lo[3] = -10.0;
  c.position_min = lo;
  expect_rejects(c, "position_min");
  c = {};
  c.slave.ik.max_increment[5] = 0.0;
  expect_rejects(c, "slave.ik.max_increment[5]");
  c = {};
  c.slave.workspace.min_m.z() = 3.0;
  expect_rejects(c, "slave.workspace.min_m[2]");
  c = {};
  c.filters.master.type = FilterKind::kMovingAverage;
  c.filters.master.order = 0;
  expect_rejects(c, "filters.master.order: moving_average");
  c = {};
  c.filters.slave.type = FilterKind::kButterworth;
  c.filters.slave.cutoff_hz = 900.0;
  expect_rejects(c, "filters.slave.cutoff_hz: butterworth");
  c = {};
  c.slave.ik.damping_max_m = -1.0;
  expect_rejects(c, "slave.ik.damping_max_m");
  c = {};
  c.mapping.orientation_gain_per_s = 5000.0;
  expect_rejects(c, "mapping.orientation_gain_per_s");
}

TEST(Controller, ResetSetsCommandToMeasuredAndDisengages) {
  TeleopController controller(robots::puma560_like(), {});
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  EXPECT_EQ(controller.command(), q);
  StepInput in = engaged_at(Vector3::Zero(), q);
  in.engaged = false;
  const StepOutput out = controller.step(in);
  EXPECT_EQ(out.joint_command, q);
  EXPECT_TRUE(out.flags.held);
  EXPECT_FALSE(out.flags.engaged);
  // Out-of-range measured joints are clamped into the limits.
  JointVector wild = q;
  wild[1] = 10.0;
  controller.reset(wild);
  EXPECT_DOUBLE_EQ(controller.command()[1], controller.limits().position_max[1]);
}

TEST(Controller, NonFiniteInputsAreHeldAndNeverReachTheOutput) {
  TeleopController controller(robots::puma560_like(), {});
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  for (int c = 0; c < 100; ++c) {
    controller.step(engaged_at(Vector3(0.0001 * c, 0.0, 0.0), q));
  }
  const JointVector before = controller.command();
  for (int which = 0; which < 7; ++which) {
    StepInput in = engaged_at(Vector3(0.0101, 0.0, 0.0), q);
    switch (which) {
      case 0:
        in.master_position.x() = kNan;
        break;
      case 1:
        in.master_position.z() = kInf;
        break;
      case 2:
        in.master_orientation.coeffs()[1] = kNan;
        break;
      case 3:
        in.measured_joints[2] = kNan;
        break;
      case 4:
        in.dt_s = kNan;
        break;
      case 5:
        in.dt_s = -0.001;
        break;
      default:
        in.has_master_velocity = true;
        in.master_velocity.y() = kInf;
        break;
    }
    const StepOutput out = controller.step(in);
    EXPECT_TRUE(out.flags.input_invalid) << which;
    EXPECT_TRUE(out.flags.held) << which;
    EXPECT_EQ(out.joint_command, before) << which;
    EXPECT_TRUE(out.joint_command.allFinite());
    EXPECT_TRUE(out.increment.isZero());
  }
  // A quaternion of zero norm and a dt beyond max_dt_s are rejected too.
  StepInput bad = engaged_at(Vector3(0.0101, 0.0, 0.0), q);
  bad.master_orientation.coeffs().setZero();
  EXPECT_TRUE(controller.step(bad).flags.input_invalid);
  bad = engaged_at(Vector3(0.0101, 0.0, 0.0), q);
  bad.dt_s = 1.0;
  EXPECT_TRUE(controller.step(bad).flags.input_invalid);
  // Valid input afterwards re-anchors: no jump although the master moved while invalid.
  const StepOutput resumed = controller.step(engaged_at(Vector3(0.05, 0.0, 0.0), q));
  EXPECT_TRUE(resumed.flags.anchored);
  EXPECT_EQ(resumed.joint_command, before);
}

/// Omni-like master frame (+x right, +y up, +z toward the user) to a slave base with +x away from
/// the user, +z up: master y -> slave z, master z -> slave -x, master x -> slave -y; k = 2.
TeleopControllerConfig omni_registration_k2() {
  TeleopControllerConfig c;
  c.mapping.registration << 0, 0, -1,  //
      -1, 0, 0,                        //
      0, 1, 0;
  c.mapping.k = Vector3(2.0, 2.0, 2.0);
  return c;
}

TEST(Controller, RegistrationRotatesMasterMotionIntoTheSlaveBase) {
  TeleopController controller(robots::puma560_like(), omni_registration_k2());
  const SerialChain chain(robots::puma560_like());
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  const Vector3 p0 = chain.forward(q).translation();
  for (int s = 0; s <= 1000; ++s) {
    const double u = 0.5 - 0.5 * std::cos(std::numbers::pi * s / 1000.0);
    controller.step(engaged_at(Vector3(0.004 * u, 0.010 * u, -0.006 * u), q));
  }
  const Vector3 d = chain.forward(controller.command()).translation() - p0;
  EXPECT_NEAR(d.x(), 0.003, 1e-9);   // -(-6 mm)/2
  EXPECT_NEAR(d.y(), -0.002, 1e-9);  // -(4 mm)/2
  EXPECT_NEAR(d.z(), 0.005, 1e-9);   // 10 mm / 2
}

// The two references of a step: from the filtered master (what the controller tracks) and from
// the raw sample (the hand), both Xs0 + R (Xm - Xm0) / k. A moving average of order 4 after a
// 8 mm master step along y: the filtered reference moves 1/4, 2/4, ... of the 4 mm slave step
// (k = 2, master y -> slave z), the hand's all of it at once.
TEST(Controller, ReferencesFromTheFilteredAndTheRawMaster) {
  TeleopControllerConfig c = omni_registration_k2();
  c.filters.master.type = FilterKind::kMovingAverage;
  c.filters.master.order = 4;
  TeleopController controller(robots::puma560_like(), c);
  const SerialChain chain(robots::puma560_like());
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  const Vector3 xs0 = chain.forward(q).translation();
  StepOutput out = controller.step(engaged_at(Vector3::Zero(), q));  // anchors at the origin
  EXPECT_LT((out.reference_position - xs0).norm(), 1e-15);
  EXPECT_LT((out.hand_reference_position - xs0).norm(), 1e-15);
  for (int s = 1; s <= 5; ++s) {
    out = controller.step(engaged_at(Vector3(0.0, 0.008, 0.0), q));
    const double filtered_fraction = std::min(s, 4) / 4.0;
    EXPECT_NEAR(out.reference_position.z() - xs0.z(), 0.004 * filtered_fraction, 1e-12) << s;
    EXPECT_NEAR(out.hand_reference_position.z() - xs0.z(), 0.004, 1e-12) << s;
    EXPECT_NEAR(out.hand_reference_position.x() - xs0.x(), 0.0, 1e-12) << s;
    // With feedback from the command, the controller's reference is the command plus its error.
    EXPECT_LT(
        (out.commanded_pose.position + out.error_slave.head<3>() - out.reference_position).norm(),
        1e-12);
  }
}

TEST(Controller, OrientationFollowsMasterRotationAndLocksHold) {
  for (const bool lock_t : {false, true}) {
    for (const bool lock_o : {false, true}) {
      TeleopControllerConfig c;
      c.mapping.lock_translation = lock_t;
      c.mapping.lock_orientation = lock_o;
      TeleopController controller(robots::puma560_like(), c);
      const SerialChain chain(robots::puma560_like());
      const JointVector q = test::puma_nominal();
      controller.reset(q);
      const Isometry3 x0 = chain.forward(q);
      const Vector3 axis = Vector3(1.0, 2.0, -0.5).normalized();
      Matrix3 rm = Matrix3::Identity();
      for (int s = 0; s <= 1500; ++s) {
        const double u = 0.5 - 0.5 * std::cos(std::numbers::pi * std::min(1.0, s / 1000.0));
        rm = Eigen::AngleAxisd(0.4 * u, axis).toRotationMatrix();
        StepInput in = engaged_at(Vector3(0.01 * u, 0.0, 0.0), q);
        in.master_orientation = Quaternion(rm);
        controller.step(in);
      }
      const Isometry3 x = chain.forward(controller.command());
      const Matrix3 expected_r = lock_o ? x0.linear() : Matrix3(rm * x0.linear());
      const Vector3 expected_p =
          x0.translation() + (lock_t ? Vector3::Zero() : Vector3(0.01, 0, 0));
      EXPECT_LE(Eigen::AngleAxisd(x.linear() * expected_r.transpose()).angle(), 1e-9)
          << lock_t << lock_o;
      EXPECT_LE((x.translation() - expected_p).norm(), 1e-9) << lock_t << lock_o;
    }
  }
}

TEST(Controller, VelocityLimitScalesTheWholeStepKeepingItsDirection) {
  // Unit check of apply_joint_limits: direction kept, bound met exactly.
  JointLimits l;
  l.velocity_max = JointVector::Constant(1.0);
  l.max_increment = JointVector::Constant(1.0);
  JointVector dq;
  dq << 0.004, -0.002, 0.001, 0.0, 0.0005, 0.0;
  const JointVector original = dq;
  const LimitFlags f = apply_joint_limits(l, JointVector::Zero(), 0.001, dq);
  EXPECT_TRUE(f.velocity);
  EXPECT_NEAR(dq.cwiseAbs().maxCoeff(), 0.001, 1e-15);
  EXPECT_NEAR((dq.normalized() - original.normalized()).norm(), 0.0, 1e-12);
  // In the controller: a 50 mm master jump is spread over many cycles at the joint limits.
  TeleopController controller(robots::puma560_like(), {});
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  controller.step(engaged_at(Vector3::Zero(), q));
  bool limited = false;
  for (int s = 0; s < 500; ++s) {
    const StepOutput out = controller.step(engaged_at(Vector3(0.05, 0.0, 0.0), q));
    limited = limited || out.flags.velocity_limited;
    for (int i = 0; i < kSlaveJoints; ++i) {
      ASSERT_LE(std::abs(out.increment[i]),
                controller.limits().velocity_max[i] * kDt * (1 + 1e-12));
    }
  }
  EXPECT_TRUE(limited);
  const SerialChain chain(robots::puma560_like());
  EXPECT_NEAR(
      (chain.forward(controller.command()).translation() - chain.forward(q).translation()).x(),
      0.05, 1e-6);
}

TEST(Controller, PositionLimitsAreNeverExceeded) {
  TeleopControllerConfig c;
  JointVector hi = robots::puma560_like().joints[0].max * JointVector::Ones();
  for (int i = 0; i < kSlaveJoints; ++i) {
    hi[i] = robots::puma560_like().joints[static_cast<std::size_t>(i)].max;
  }
  hi[0] = 0.05;  // joint 1 may turn only 0.05 rad
  c.position_max = hi;
  TeleopController controller(robots::puma560_like(), c);
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  bool flagged = false;
  for (int s = 0; s <= 2000; ++s) {
    // Master moves in +y: needs joint 1 to turn positive beyond 0.05 rad.
    const StepOutput out = controller.step(engaged_at(Vector3(0.0, 0.1 * s / 2000.0, 0.0), q));
    ASSERT_LE(out.joint_command[0], 0.05);
    flagged = flagged || out.flags.position_limited;
  }
  EXPECT_TRUE(flagged);
  EXPECT_NEAR(controller.command()[0], 0.05, 1e-12);
}

TEST(Controller, IncrementLimitAndWorkspaceBox) {
  TeleopControllerConfig c;
  c.slave.ik.max_increment = JointVector::Constant(0.0002);
  const SerialChain chain(robots::puma560_like());
  const JointVector q = test::puma_nominal();
  const Vector3 p0 = chain.forward(q).translation();
  c.slave.workspace.min_m = p0 - Vector3(0.1, 0.1, 0.1);
  c.slave.workspace.max_m = p0 + Vector3(0.02, 0.1, 0.1);  // only 20 mm of room in +x
  TeleopController controller(robots::puma560_like(), c);
  controller.reset(q);
  bool inc = false;
  bool box = false;
  for (int s = 0; s <= 3000; ++s) {
    const StepOutput out = controller.step(engaged_at(Vector3(0.2 * s / 1000.0, 0.0, 0.0), q));
    ASSERT_LE(out.increment.cwiseAbs().maxCoeff(), 0.0002 * (1 + 1e-12));
    ASSERT_LE(out.commanded_pose.position.x(), c.slave.workspace.max_m.x() + 1e-6);
    inc = inc || out.flags.increment_limited;
    box = box || out.flags.workspace_limited;
  }
  EXPECT_TRUE(inc);
  EXPECT_TRUE(box);
  EXPECT_NEAR(chain.forward(controller.command()).translation().x(), c.slave.workspace.max_m.x(),
              1e-5);
}

TEST(Controller, MasterJacobianVelocitySourceTracks) {
  TeleopControllerConfig c;
  c.master_velocity_source = MasterVelocitySource::kMasterJacobian;
  TeleopController controller(robots::puma560_like(), c);
  const SerialChain chain(robots::puma560_like());
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  const Vector3 p0 = chain.forward(q).translation();
  double max_err = 0.0;
  const double w = 2.0 * std::numbers::pi;
  for (int s = 0; s <= 2000; ++s) {
    const double t = s * kDt;
    StepInput in = engaged_at(Vector3(0.03 * std::sin(w * t), 0.0, 0.0), q);
    in.has_master_velocity = true;
    in.master_velocity = Vector3(0.03 * w * std::cos(w * t), 0.0, 0.0);  // analytic (eq. 2)
    const StepOutput out = controller.step(in);
    max_err = std::max(max_err, (out.commanded_pose.position - p0 - in.master_position).norm());
  }
  // Velocity feed-forward is a rectangle-rule integral: PD keeps the error at O(v T)/(Kp/Kd T).
  EXPECT_LE(max_err, 1e-5);
}

TEST(Controller, SlaveFilterSmoothsAndStaysWithinLimits) {
  TeleopControllerConfig c;
  c.filters.slave.type = FilterKind::kMovingAverage;
  c.filters.slave.order = 15;
  TeleopController controller(robots::puma560_like(), c);
  const JointVector q = test::puma_nominal();
  controller.reset(q);
  const SerialChain chain(robots::puma560_like());
  for (int s = 0; s <= 1000; ++s) {
    const StepOutput out = controller.step(engaged_at(Vector3(0.01 * s / 1000.0, 0.0, 0.0), q));
    for (int i = 0; i < kSlaveJoints; ++i) {
      ASSERT_LE(std::abs(out.increment[i]),
                controller.limits().velocity_max[i] * kDt * (1 + 1e-12));
    }
  }
  for (int s = 0; s < 100; ++s) {
    controller.step(engaged_at(Vector3(0.01, 0.0, 0.0), q));
  }
  // After settling the filtered command sits at the target.
  EXPECT_NEAR(
      (chain.forward(controller.command()).translation() - chain.forward(q).translation()).x(),
      0.01, 1e-6);
}

TEST(ConfigNames, RoundTripAndRejectUnknown) {
  for (const FilterKind k : {FilterKind::kNone, FilterKind::kMovingAverage,
                             FilterKind::kButterworth, FilterKind::kOneEuro}) {
    EXPECT_EQ(filter_kind_from_string(to_string(k)), k);
  }
  EXPECT_EQ(to_string(FilterKind::kMovingAverage), "moving_average");
  EXPECT_FALSE(filter_kind_from_string("kalman").has_value());
  EXPECT_EQ(master_velocity_source_from_string("master_jacobian"),
            MasterVelocitySource::kMasterJacobian);
  EXPECT_EQ(master_velocity_source_from_string("filtered_difference"),
            MasterVelocitySource::kFilteredDifference);
  EXPECT_FALSE(master_velocity_source_from_string("device").has_value());
  EXPECT_EQ(feedback_source_from_string("measured"), FeedbackSource::kMeasured);
  EXPECT_EQ(feedback_source_from_string("commanded"), FeedbackSource::kCommanded);
  EXPECT_FALSE(feedback_source_from_string("both").has_value());
  EXPECT_EQ(joint_type_from_string("prismatic"), JointType::kPrismatic);
  EXPECT_EQ(to_string(JointType::kRevolute), "revolute");
  EXPECT_FALSE(joint_type_from_string("spherical").has_value());
}

}  // namespace
}  // namespace teleop::control
