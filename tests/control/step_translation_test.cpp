// Stage 3 of TeleopController::step(), the translation reference, and the PD law of stage 4
// (control/src/teleop_controller_translation.hpp): the displacements of eq. (4) against their
// closed forms through a known registration rotation, the feed-forward from the master velocity,
// the anchoring and locked cases, the slave point of eq. (9), and the error recurrence of the
// discretised eq. (8), e_k = (1 - Kp/Kd T) e_k-1, by iterating the law on a point tip.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "teleop_controller_translation.hpp"

namespace teleop::control {
namespace {

/// 90 degrees about z: x -> y, y -> -x.
Matrix3 quarter_turn_z() {
  Matrix3 r;
  r << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0;
  return r;
}

detail::MasterSamples samples() {
  detail::MasterSamples s;
  s.anchor = Vector3(0.10, 0.20, 0.30);
  s.filtered = Vector3(0.13, 0.18, 0.31);         // 30 mm, -20 mm, 10 mm from the anchor
  s.filtered_prev = Vector3(0.12, 0.19, 0.305);   // 20 mm, -10 mm, 5 mm
  s.predicted = Vector3(0.1304, 0.1796, 0.3102);  // filtered + (0.4, -0.4, 0.2) mm
  s.predicted_prev = Vector3(0.1203, 0.1897, 0.3051);
  s.dt_s = 0.001;
  return s;
}

TEST(StepTranslation, DisplacementsAreTheRotatedMasterMotionFromTheAnchor) {
  const detail::MasterSamples s = samples();
  const detail::MasterDisplacement d = detail::master_displacement(quarter_turn_z(), s);
  // R (x, y, z) = (-y, x, z).
  const auto rotated = [](const Vector3& v) { return Vector3(-v.y(), v.x(), v.z()); };
  EXPECT_LT((d.filtered - rotated(s.filtered - s.anchor)).norm(), 1e-16);
  EXPECT_LT((d.filtered - Vector3(0.02, 0.03, 0.01)).norm(), 1e-15);
  EXPECT_LT((d.filtered_prev - Vector3(0.01, 0.02, 0.005)).norm(), 1e-15);
  EXPECT_LT((d.predicted - rotated(s.predicted - s.anchor)).norm(), 1e-16);
  EXPECT_LT((d.predicted_prev - rotated(s.predicted_prev - s.anchor)).norm(), 1e-16);
  // The feed-forward is the predicted master's motion over the period.
  EXPECT_LT((d.step - rotated(s.predicted - s.predicted_prev)).norm(), 1e-15);
  EXPECT_LT((d.step - Vector3(0.0101, 0.0101, 0.0051)).norm(), 1e-15);
}

TEST(StepTranslation, WithoutPredictionThePredictedDisplacementsAreTheFilteredOnes) {
  detail::MasterSamples s = samples();
  s.predicted = s.filtered;
  s.predicted_prev = s.filtered_prev;
  const Matrix3 r = Eigen::AngleAxisd(0.7, Vector3(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  const detail::MasterDisplacement d = detail::master_displacement(r, s);
  EXPECT_TRUE(detail::same_bits(d.predicted, d.filtered));
  EXPECT_TRUE(detail::same_bits(d.predicted_prev, d.filtered_prev));
  const Vector3 direct = r * (s.filtered - s.anchor);
  EXPECT_TRUE(detail::same_bits(d.filtered, direct));
  EXPECT_LT((d.step - r * (s.filtered - s.filtered_prev)).norm(), 1e-16);
}

TEST(StepTranslation, MasterVelocityFeedForwardKeepsThePredictionOffsets) {
  detail::MasterSamples s = samples();
  const Vector3 v(0.2, -0.1, 0.05);  // [m/s]
  s.velocity = &v;
  const detail::MasterDisplacement d = detail::master_displacement(quarter_turn_z(), s);
  // R (v T + (Xp,k - Xm,k) - (Xp,k-1 - Xm,k-1)): v T = (0.2, -0.1, 0.05) mm, offsets
  // (0.4, -0.4, 0.2) mm now and (0.3, -0.3, 0.1) mm before.
  const Vector3 expected_master(0.2e-3 + 0.1e-3, -0.1e-3 - 0.1e-3, 0.05e-3 + 0.1e-3);
  const Vector3 expected(-expected_master.y(), expected_master.x(), expected_master.z());
  EXPECT_LT((d.step - expected).norm(), 1e-15);
}

TEST(StepTranslation, AnchoringStepHoldsAndLockedTranslationIsZero) {
  detail::MasterSamples s = samples();
  const Vector3 v(0.2, -0.1, 0.05);
  s.velocity = &v;
  s.anchored = true;
  detail::MasterDisplacement d = detail::master_displacement(quarter_turn_z(), s);
  EXPECT_EQ(d.step, Vector3::Zero());
  EXPECT_GT(d.filtered.norm(), 0.01);  // the displacements themselves are reported
  s.anchored = false;
  s.lock_translation = true;
  d = detail::master_displacement(quarter_turn_z(), s);
  for (const Vector3* x :
       {&d.filtered, &d.filtered_prev, &d.predicted, &d.predicted_prev, &d.step}) {
    EXPECT_EQ(*x, Vector3::Zero());
  }
}

TEST(StepTranslation, SlavePointDividesByTheScalePerAxis) {
  const Vector3 xs0(0.4, -0.1, 0.3);
  const Vector3 k(1.0, 2.0, 4.0);
  const Vector3 p = detail::slave_point(xs0, Vector3(0.01, 0.01, -0.02), k);
  EXPECT_DOUBLE_EQ(p.x(), 0.41);
  EXPECT_DOUBLE_EQ(p.y(), -0.095);
  EXPECT_DOUBLE_EQ(p.z(), 0.295);
}

TEST(StepTranslation, PolePerStepIsClampedToDeadBeat) {
  EXPECT_DOUBLE_EQ(detail::pd_pole_step(300.0, 0.001), 0.3);  // the paper's Kp/Kd at 1 kHz
  EXPECT_DOUBLE_EQ(detail::pd_pole_step(300.0, 0.002), 0.6);
  EXPECT_DOUBLE_EQ(detail::pd_pole_step(300.0, 0.01), 1.0);  // 3 would diverge
}

TEST(StepTranslation, PdLawErrorDecaysGeometricallyAndFollowsARampWithItsInitialError) {
  // A point tip x moved by dp each step (the IK exact): e_k = r_k - x_k obeys
  // e_k = (1 - p) e_k-1 with p = Kp/Kd T, for a constant reference and for a ramp alike (the
  // feed-forward carries the ramp; the PD term sees only the error).
  const double p = detail::pd_pole_step(300.0, 0.001);
  for (const double speed : {0.0, 0.05}) {  // [m/s]
    const Vector3 e0(1e-3, -2e-3, 0.5e-3);
    Vector3 r_prev(0.4, 0.0, 0.3);
    Vector3 x = r_prev - e0;
    for (int k = 1; k <= 40; ++k) {
      const Vector3 r_now = r_prev + Vector3(speed * 0.001, 0.0, 0.0);
      x += detail::pd_translation(r_now, r_prev, r_prev, x, p);
      const Vector3 expected = std::pow(1.0 - p, k) * e0;
      EXPECT_LT((r_now - x - expected).norm(), 1e-15) << "speed " << speed << " step " << k;
      r_prev = r_now;
    }
  }
}

TEST(StepTranslation, SameBitsTellsSignedZerosApart) {
  EXPECT_TRUE(detail::same_bits(Vector3(1.0, 0.0, -2.0), Vector3(1.0, 0.0, -2.0)));
  EXPECT_FALSE(detail::same_bits(Vector3(1.0, 0.0, -2.0), Vector3(1.0, -0.0, -2.0)));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(detail::same_bits(Vector3(nan, 0.0, 0.0), Vector3(nan, 0.0, 0.0)));
}

}  // namespace
}  // namespace teleop::control
