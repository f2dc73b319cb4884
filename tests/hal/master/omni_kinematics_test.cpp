// Omni kinematic model: closed forms, the Jacobian against central finite differences, IK and
// gimbal round trips, the HD joint convention.
#include "teleop/control/omni_kinematics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "alloc_counter.hpp"

namespace {

using teleop::control::Matrix3;
using teleop::control::OmniGeometry;
using teleop::control::OmniKinematics;
using teleop::control::Vector3;

constexpr double kPi = std::numbers::pi;

// Random joints on the model's branch: q3 in (-pi/2, pi/2) and the tip in front of the waist axis
// (horizontal reach > 1 cm; behind it the same point is also reached with q1 + pi).
Vector3 random_joints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> q1(-1.0, 1.0);
  std::uniform_real_distribution<double> q2(-0.6, 1.0);
  std::uniform_real_distribution<double> q3(-1.3, 1.3);
  for (;;) {
    const Vector3 q(q1(rng), q2(rng), q3(rng));
    const double reach = 0.133 * std::cos(q.y()) + 0.133 * std::sin(q.y() + q.z());
    if (reach > 0.01) {
      return q;
    }
  }
}

TEST(OmniKinematics, ZeroConfigurationIsDeviceOriginWithRightAngleElbow) {
  const OmniKinematics model;
  EXPECT_LT(model.position(Vector3::Zero()).norm(), 1e-15);
  // Waist turned +90 deg about +y: the upper arm points to -x, the forearm still hangs down.
  const Vector3 p = model.position(Vector3(kPi / 2, 0.0, 0.0));
  EXPECT_NEAR(p.x(), -0.133, 1e-12);
  EXPECT_NEAR(p.y(), 0.0, 1e-12);
  EXPECT_NEAR(p.z(), 0.133, 1e-12);
  // Shoulder raised by 90 deg, elbow relative 0: upper arm up, forearm points away (-z).
  const Vector3 r = model.position(Vector3(0.0, kPi / 2, 0.0));
  EXPECT_NEAR(r.x(), 0.0, 1e-12);
  EXPECT_NEAR(r.y(), 0.133 + 0.133, 1e-12);
  EXPECT_NEAR(r.z(), 0.133 - 0.133, 1e-12);
}

TEST(OmniKinematics, ShoulderToTipDistanceDependsOnlyOnRelativeElbow) {
  // Law of cosines: |tip - S|^2 = l1^2 + l2^2 + 2 l1 l2 sin(q3) (angle between links pi/2 - q3).
  OmniGeometry g;
  g.link1_m = 0.134;
  g.link2_m = 0.1325;
  const OmniKinematics model(g);
  std::mt19937_64 rng(7);
  for (int i = 0; i < 1000; ++i) {
    const Vector3 q = random_joints(rng);
    const double d = (model.position(q) - g.shoulder_in_device_m).norm();
    const double expect = std::sqrt(g.link1_m * g.link1_m + g.link2_m * g.link2_m +
                                    2.0 * g.link1_m * g.link2_m * std::sin(q.z()));
    ASSERT_NEAR(d, expect, 1e-12) << "q = " << q.transpose();
  }
}

TEST(OmniKinematics, JacobianMatchesCentralFiniteDifferences) {
  const OmniKinematics model;
  std::mt19937_64 rng(1);
  constexpr double kH = 1e-6;
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Vector3 q = random_joints(rng);
    const Matrix3 jac = model.jacobian(q);
    for (int c = 0; c < 3; ++c) {
      Vector3 dq = Vector3::Zero();
      dq(c) = kH;
      const Vector3 fd = (model.position(q + dq) - model.position(q - dq)) / (2.0 * kH);
      worst = std::max(worst, (fd - jac.col(c)).cwiseAbs().maxCoeff());
    }
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(OmniKinematics, InversePositionRoundTrips) {
  const OmniKinematics model;
  std::mt19937_64 rng(2);
  for (int i = 0; i < 1000; ++i) {
    const Vector3 q = random_joints(rng);
    const Vector3 p = model.position(q);
    const auto ik = model.inverse_position(p);
    ASSERT_TRUE(ik.reachable) << q.transpose();
    ASSERT_LT((ik.joints_rad - q).cwiseAbs().maxCoeff(), 1e-9) << q.transpose();
    ASSERT_LT((model.position(ik.joints_rad) - p).norm(), 1e-12);
  }
}

TEST(OmniKinematics, UnreachablePointIsFlaggedAndClosestPoseReturned) {
  const OmniKinematics model;
  const Vector3 s = model.geometry().shoulder_in_device_m;
  const Vector3 far = s + Vector3(0.0, 0.0, -0.4);  // 0.4 m > l1 + l2
  const auto ik = model.inverse_position(far);
  EXPECT_FALSE(ik.reachable);
  // Closest pose: arm stretched toward the point, tip at distance l1 + l2 on the same ray.
  const Vector3 tip = model.position(ik.joints_rad);
  EXPECT_NEAR((tip - s).norm(), 0.266, 1e-9);
  EXPECT_NEAR(tip.z() - s.z(), -0.266, 1e-9);
}

TEST(OmniKinematics, HdJointConventionConversions) {
  const Vector3 q(0.1, 0.2, 0.3);
  const Vector3 hd = OmniKinematics::to_hd_joint_angles(q);
  EXPECT_DOUBLE_EQ(hd.z(), 0.5);  // HD reports the third joint relative to the base
  EXPECT_LT((OmniKinematics::from_hd_joint_angles(hd) - q).norm(), 1e-15);
}

TEST(OmniKinematics, GimbalRoundTripAndStylusFrame) {
  const OmniKinematics model;
  EXPECT_LT((model.orientation(Vector3::Zero(), Vector3::Zero()) - Matrix3::Identity()).norm(),
            1e-15);
  // Roll g3 turns the stylus about its own axis: the z axis stays put at zero arm angles.
  const Matrix3 roll = model.orientation(Vector3::Zero(), Vector3(0.0, 0.0, 0.7));
  EXPECT_LT((roll * Vector3::UnitZ() - Vector3::UnitZ()).norm(), 1e-15);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> yaw(-3.0, 3.0);
  std::uniform_real_distribution<double> pitch(-1.5, 1.5);
  for (int i = 0; i < 1000; ++i) {
    const Vector3 q = random_joints(rng);
    const Vector3 g(yaw(rng), pitch(rng), yaw(rng));
    const Matrix3 r = model.orientation(q, g);
    ASSERT_LT((r.transpose() * r - Matrix3::Identity()).norm(), 1e-12);
    ASSERT_NEAR(r.determinant(), 1.0, 1e-12);
    const Vector3 back = model.gimbal_for_orientation(q, r);
    ASSERT_LT((back - g).cwiseAbs().maxCoeff(), 1e-9) << g.transpose();
  }
}

TEST(OmniKinematics, NoHeapAllocation) {
  const OmniKinematics model;
  const Vector3 q(0.2, 0.1, -0.3);
  const teleop::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 100; ++i) {
    sink += model.position(q).x() + model.jacobian(q)(0, 0) +
            model.inverse_position(Vector3(0.01, 0.0, 0.0)).joints_rad.x() +
            model.gimbal_for_orientation(q, Matrix3::Identity()).x();
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
