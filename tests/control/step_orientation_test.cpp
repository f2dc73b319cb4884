// Stage 5 of TeleopController::step(), the orientation (control/src/
// teleop_controller_orientation.hpp): R_des against its closed form R_ms (Rm Rm0^T) R_ms^T Rs0,
// the error and the increment against rotations of known axis and angle, the PD recurrence of the
// orientation error, and the kept results (RotationMemo) bit for bit the computed ones.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <random>

#include "teleop_controller_orientation.hpp"

namespace teleop::control {
namespace {

Matrix3 rotation(double angle, const Vector3& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

bool same_bits(const Vector3& a, const Vector3& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}

TEST(StepOrientation, DesiredRotationMovesTheSlaveAnchorByTheRegisteredMasterRotation) {
  const Matrix3 reg = rotation(0.8, Vector3(0.0, 0.0, 1.0));
  const Matrix3 rm0 = rotation(0.3, Vector3(1.0, 1.0, 0.0));
  const Matrix3 rs0 = rotation(1.1, Vector3(0.2, -1.0, 0.4));
  const Matrix3 tail = rm0.transpose() * reg.transpose() * rs0;  // as take_anchor() forms it
  // The master turned by 0.2 rad about its own x axis after the anchor.
  const Matrix3 rm = rm0 * rotation(0.2, Vector3::UnitX());
  const Matrix3 r_des = detail::desired_rotation(reg, rm, tail);
  const Matrix3 expected = reg * (rm * rm0.transpose()) * reg.transpose() * rs0;
  EXPECT_LT((r_des - expected).norm(), 1e-15);
  // The slave turned by the same 0.2 rad, about the registered master axis in the base frame.
  const Eigen::AngleAxisd turn(r_des * rs0.transpose());
  EXPECT_NEAR(turn.angle(), 0.2, 1e-14);
  EXPECT_LT((turn.axis() - reg * rm0 * Vector3::UnitX()).norm(), 1e-13);
  // At the anchor: R_des = Rs0.
  EXPECT_LT((detail::desired_rotation(reg, rm0, tail) - rs0).norm(), 1e-15);
}

TEST(StepOrientation, ErrorAndFeedForwardAreAxisTimesAngle) {
  const Vector3 n = Vector3(0.3, -0.5, 0.8).normalized();
  const Matrix3 rs = rotation(0.9, Vector3(1.0, 0.0, 1.0));
  Isometry3 slave = Isometry3::Identity();
  slave.linear() = rs;
  slave.translation() = Vector3(0.4, 0.1, 0.3);
  for (const double angle : {1e-7, 1e-3, 0.05, 0.5}) {
    const Matrix3 desired = rotation(angle, n) * rs;
    EXPECT_LT((detail::rotation_error(desired, slave) - angle * n).norm(), 1e-15 + 1e-15 * angle);
    // Feed-forward over a step of w T = angle about n, no error: the increment is angle n.
    const Vector3 dphi = detail::rotation_increment(desired, rs, Vector3::Zero(), 0.3);
    EXPECT_LT((dphi - angle * n).norm(), 1e-15 + 1e-15 * angle);
  }
}

TEST(StepOrientation, ErrorDecaysByThePolePerStep) {
  // A slave that turns by exactly the increment each step, desired rotation held: the error
  // obeys e_k = (1 - p) e_k-1, p = gain T (= 0.3 at 300 1/s, 1 ms).
  const double p = detail::orientation_pole_step(300.0, 0.001);
  EXPECT_DOUBLE_EQ(p, 0.3);
  EXPECT_DOUBLE_EQ(detail::orientation_pole_step(300.0, 0.01), 1.0);
  const Vector3 n = Vector3(1.0, 2.0, -1.0).normalized();
  const Matrix3 desired = rotation(0.4, Vector3(0.0, 1.0, 1.0));
  Isometry3 slave = Isometry3::Identity();
  slave.linear() = rotation(-0.02, n) * desired;  // 20 mrad off about n
  for (int k = 1; k <= 30; ++k) {
    const Vector3 e = detail::rotation_error(desired, slave);
    const Vector3 dphi = detail::rotation_increment(desired, desired, e, p);
    slave.linear() = rotation(dphi.norm(), dphi) * slave.linear();
    const Vector3 e_next = detail::rotation_error(desired, slave);
    EXPECT_LT((e_next - std::pow(1.0 - p, k) * 0.02 * n).norm(), 1e-13) << k;
  }
}

TEST(StepOrientation, KeptResultsAreTheComputedOnesBitForBit) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  const Matrix3 reg = rotation(0.4, Vector3(1.0, 0.0, 0.0));
  const Matrix3 tail_a = rotation(0.7, Vector3(0.0, 1.0, 0.0));
  const Matrix3 tail_b = rotation(-0.2, Vector3(1.0, 1.0, 1.0));
  detail::RotationMemo memo;
  Matrix3 rm = rotation(0.1, Vector3::UnitZ());
  Matrix3 prev = detail::desired_rotation(reg, rm, tail_a);
  for (int k = 0; k < 400; ++k) {
    if (k % 7 == 0) {  // the stylus turns on some steps only
      rm = rotation(0.01 * g(rng), Vector3(g(rng), g(rng), g(rng))) * rm;
    }
    const Matrix3& tail = k < 200 ? tail_a : tail_b;  // a new anchor half-way
    const Matrix3 kept = detail::desired_rotation(reg, rm, tail, memo);
    const Matrix3 fresh = detail::desired_rotation(reg, rm, tail);
    ASSERT_EQ(std::memcmp(kept.data(), fresh.data(), sizeof(double) * 9), 0) << k;
    const Vector3 e(1e-4 * g(rng), 1e-4 * g(rng), 1e-4 * g(rng));
    const Vector3 a = detail::rotation_increment(kept, prev, e, 0.3, memo);
    const Vector3 b = detail::rotation_increment(kept, prev, e, 0.3);
    ASSERT_TRUE(same_bits(a, b)) << k;
    prev = kept;
  }
  // A still desired rotation R: its feed-forward log(R R^T) (rounding-small) is kept.
  const Vector3 still = detail::rotation_increment(prev, prev, Vector3::Zero(), 0.3, memo);
  EXPECT_EQ(std::memcmp(memo.still.data(), prev.data(), sizeof(double) * 9), 0);
  const Vector3 fresh = detail::log_so3(prev * prev.transpose()) + 0.3 * Vector3::Zero();
  EXPECT_TRUE(same_bits(still, fresh));
  EXPECT_LT(still.norm(), 1e-15);
}

}  // namespace
}  // namespace teleop::control
