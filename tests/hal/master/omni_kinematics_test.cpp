// Omni kinematic model against real device data, closed forms, the Jacobian against central
// finite differences, IK and gimbal round trips, the HD joint convention
// (docs/reference.md#phantom-omni-geometry).
//
// The device data:
//   * WPI-AIM/ros_geomagic, geomagic_control/geomagic1_2016-11-29-21-49-47.bag (commit 725ab0b):
//     a Geomagic Touch moved by hand, /Geomagic/joint_states and /Geomagic/end_effector_pose
//     published with the same stamp. That driver (src/omni.cpp of the commit) publishes
//     waist = -HD j1, shoulder = HD j2, elbow = HD j3 - HD j2 from float32 copies of the angles,
//     and HD_CURRENT_POSITION [mm]. Seven of its 2743 pairs are below, as HD joint angles (j3
//     relative to the base) and position.
//   * WPI-AIM/ros_geomagic issue #3 (2023-06-05): a Touch whose arm encoders read 0, with its
//     gimbal angles (from the driver's joint_states) and the quaternion of HD_CURRENT_TRANSFORM.
#include "teleop/hal/master/omni_kinematics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "alloc_counter.hpp"

namespace {

using teleop::Matrix3;
using teleop::Quaternion;
using teleop::Vector3;
using teleop::hal::OmniGeometry;
using teleop::hal::OmniKinematics;

constexpr double kPi = std::numbers::pi;
constexpr double kLinkM = 0.13335;  // 5.25 in
constexpr double kMm = 1e-3;

struct RecordedPair {
  Vector3 hd_joints_rad;  // HD j1, j2, j3 (j3 absolute)
  Vector3 position_mm;    // HD_CURRENT_POSITION
  const char* stamp;      // ROS header stamp of both messages
};

// From the bag above; the joint angles undone from the driver's convention (j1 = -waist,
// j3 = elbow + shoulder).
const std::array<RecordedPair, 7> kRecorded{{
    {{0.0, 0.268889546, -0.370812893}, {0.0, -65.5107117, -88.1141968}, "1480452589.457348940"},
    {{0.0012335967, 0.449237317, -0.183369011},
     {-0.118182689, -49.8533249, -72.5466995},
     "1480452592.287320582"},
    {{0.136106834, 0.745056629, 0.538289845},
     {-22.5760345, -0.729442358, -3.5055604},
     "1480452594.357341081"},
    {{0.571977675, 0.776474655, 0.644236386},
     {-94.8452148, 10.176384, -21.0204334},
     "1480452595.047341426"},
    {{-0.134050831, 0.463926256, 0.346363664},
     {21.9887028, -42.4116287, -5.30115604},
     "1480452596.797363363"},
    {{-0.322379917, 0.619792461, 0.483279169},
     {54.0226021, -17.2697029, -6.62155342},
     "1480452597.967341296"},
    {{0.50783062, 0.53859514, 0.511395752},
     {-87.4008102, -24.5402203, -11.2995014},
     "1480452603.087343044"},
}};

// Random joints on the model's branch: q3 in (-pi/2, pi/2) and the tip in front of the waist axis
// (horizontal reach > 1 cm; behind it the same point is also reached with q1 + pi).
Vector3 random_joints(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> q1(-1.0, 1.0);
  std::uniform_real_distribution<double> q2(-0.6, 1.2);
  std::uniform_real_distribution<double> q3(-1.3, 1.3);
  for (;;) {
    const Vector3 q(q1(rng), q2(rng), q3(rng));
    const double reach = kLinkM * std::cos(q.y()) + kLinkM * std::sin(q.y() + q.z());
    if (reach > 0.01) {
      return q;
    }
  }
}

// Largest coefficient difference of two unit quaternions, q and -q being the same rotation.
double quaternion_distance(const Quaternion& a, const Quaternion& b) {
  return std::min((a.coeffs() - b.coeffs()).cwiseAbs().maxCoeff(),
                  (a.coeffs() + b.coeffs()).cwiseAbs().maxCoeff());
}

TEST(OmniKinematics, DefaultGeometryIsTheHdApis) {
  const OmniGeometry g;
  EXPECT_DOUBLE_EQ(g.link1_m, 5.25 * 0.0254);
  EXPECT_DOUBLE_EQ(g.link2_m, 5.25 * 0.0254);
  EXPECT_LT((g.shoulder_in_device_m - Vector3(0.0, 0.02335, -0.16835)).norm(), 1e-15);
  EXPECT_EQ(g.gimbal_offset_rad, Vector3::Zero());
}

TEST(OmniKinematics, ReproducesTheRecordedTouchPositions) {
  const OmniKinematics model;
  double worst_mm = 0.0;
  for (const RecordedPair& r : kRecorded) {
    const Vector3 q = OmniKinematics::from_hd_joint_angles(r.hd_joints_rad);
    const double err_mm = (model.position(q) / kMm - r.position_mm).norm();
    worst_mm = std::max(worst_mm, err_mm);
    EXPECT_LT(err_mm, 0.001) << "stamp " << r.stamp;
  }
  std::printf("largest error over the %zu recorded pairs: %.6f mm\n", kRecorded.size(), worst_mm);
}

TEST(OmniKinematics, InverseOfTheRecordedPositionsGivesTheRecordedJoints) {
  // The IK branch is the one the device was in; the angles are float32, the positions derived
  // from them, so 1e-6 rad is far above the rounding and far below any branch or sign error.
  const OmniKinematics model;
  double worst_rad = 0.0;
  for (const RecordedPair& r : kRecorded) {
    const auto ik = model.inverse_position(r.position_mm * kMm);
    EXPECT_TRUE(ik.reachable) << "stamp " << r.stamp;
    const Vector3 hd = OmniKinematics::to_hd_joint_angles(ik.joints_rad);
    const double err_rad = (hd - r.hd_joints_rad).cwiseAbs().maxCoeff();
    worst_rad = std::max(worst_rad, err_rad);
    EXPECT_LT(err_rad, 1e-6) << "stamp " << r.stamp << ": " << hd.transpose();
  }
  std::printf("largest joint error of the IK over the recorded pairs: %.3g rad\n", worst_rad);
}

TEST(OmniKinematics, ReproducesTheUncalibratedTouchOfIssue3) {
  const OmniKinematics model;
  // Arm encoders at 0: HD_CURRENT_POSITION (0, -110, -35) mm.
  const Vector3 p_mm = model.position(Vector3::Zero()) / kMm;
  EXPECT_LT((p_mm - Vector3(0.0, -110.0, -35.0)).norm(), 0.001) << p_mm.transpose();
  // The driver's joint_states yaw, pitch, roll = pi - g1, -g2 - 3 pi / 4, g3 + pi.
  const double yaw = 2.5234922488504132;
  const double pitch = -2.9634022653083116;
  const double roll = 4.908947141962596;
  const Vector3 g(kPi - yaw, -pitch - 3.0 * kPi / 4.0, roll - kPi);
  EXPECT_LT((g - Vector3(0.6181004047393799, 0.6072077751159668, 1.7673544883728027)).norm(),
            1e-12);
  // HD_CURRENT_TRANSFORM's rotation as published (x, y, z, w).
  const Quaternion published(0.6469210967625927, -0.405031046104968, -0.036064943439096685,
                             -0.6450909096350691);
  const Quaternion q = model.pose(Vector3::Zero(), g).orientation;
  const double err = quaternion_distance(q, published.normalized());
  std::printf("issue 3: position error %.2e mm, quaternion error %.2e\n",
              (p_mm - Vector3(0.0, -110.0, -35.0)).norm(), err);
  EXPECT_LT(err, 1e-6) << q.coeffs().transpose();
}

TEST(OmniKinematics, ZeroConfigurationAndJointDirections) {
  const OmniKinematics model;
  const Vector3 s = model.geometry().shoulder_in_device_m;
  // q = 0: upper arm toward the user (+z), forearm hanging down.
  EXPECT_LT((model.position(Vector3::Zero()) - (s + Vector3(0.0, -kLinkM, kLinkM))).norm(), 1e-15);
  // Waist +90 deg: the arm points to -x, the forearm still hangs down.
  const Vector3 p = model.position(Vector3(kPi / 2, 0.0, 0.0)) - s;
  EXPECT_NEAR(p.x(), -kLinkM, 1e-12);
  EXPECT_NEAR(p.y(), -kLinkM, 1e-12);
  EXPECT_NEAR(p.z(), 0.0, 1e-12);
  // A small positive waist angle moves the tip toward -x.
  EXPECT_LT(model.position(Vector3(0.01, 0.0, 0.0)).x(), -1e-3);
  // Shoulder +90 deg, elbow relative 0: upper arm up, forearm horizontal toward the user.
  const Vector3 r = model.position(Vector3(0.0, kPi / 2, 0.0)) - s;
  EXPECT_NEAR(r.x(), 0.0, 1e-12);
  EXPECT_NEAR(r.y(), kLinkM, 1e-12);
  EXPECT_NEAR(r.z(), kLinkM, 1e-12);
  // Elbow relative +90 deg at q2 = 0: the arm stretched horizontally toward the user.
  const Vector3 t = model.position(Vector3(0.0, 0.0, kPi / 2)) - s;
  EXPECT_NEAR(t.y(), 0.0, 1e-12);
  EXPECT_NEAR(t.z(), 2.0 * kLinkM, 1e-12);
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
  std::vector<Vector3> poses;
  for (const RecordedPair& r : kRecorded) {
    poses.push_back(OmniKinematics::from_hd_joint_angles(r.hd_joints_rad));
  }
  poses.emplace_back(Vector3::Zero());
  poses.emplace_back(2.5, -0.4, 1.2);  // far outside the usual range: the formula still holds
  for (int i = 0; i < 1000; ++i) {
    poses.push_back(random_joints(rng));
  }
  constexpr double kH = 1e-6;
  double worst = 0.0;
  double worst_det = 0.0;
  for (const Vector3& q : poses) {
    const Matrix3 jac = model.jacobian(q);
    for (int c = 0; c < 3; ++c) {
      Vector3 dq = Vector3::Zero();
      dq(c) = kH;
      const Vector3 fd = (model.position(q + dq) - model.position(q - dq)) / (2.0 * kH);
      worst = std::max(worst, (fd - jac.col(c)).cwiseAbs().maxCoeff());
    }
    // det = -l1 l2 r cos q3 (r the horizontal reach): the singularities of the header.
    const double reach = kLinkM * std::cos(q.y()) + kLinkM * std::sin(q.y() + q.z());
    worst_det = std::max(worst_det,
                         std::abs(jac.determinant() + kLinkM * kLinkM * reach * std::cos(q.z())));
  }
  std::printf("Jacobian vs central differences over %zu poses: %.2e m/rad\n", poses.size(), worst);
  EXPECT_LT(worst, 1e-9);
  EXPECT_LT(worst_det, 1e-15);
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

TEST(OmniKinematics, WorkspaceAroundTheDeviceOriginIsReachable) {
  // A 10 mm grid over x -120..120, y -80..70, z -100..40 mm: around the device origin, covering
  // the positions of the recording (x -121..92, y -73..67, z -88..1 mm). Every point is reached
  // on the mechanical branch and in front of the waist axis.
  const OmniKinematics model;
  int points = 0;
  double worst_m = 0.0;
  for (int x = -120; x <= 120; x += 10) {
    for (int y = -80; y <= 70; y += 10) {
      for (int z = -100; z <= 40; z += 10) {
        const Vector3 p = Vector3(x, y, z) * kMm;
        const auto ik = model.inverse_position(p);
        ASSERT_TRUE(ik.reachable) << p.transpose();
        ASSERT_LT(std::abs(ik.joints_rad.z()), kPi / 2) << p.transpose();
        ASSERT_LT(std::abs(ik.joints_rad.x()), kPi / 2) << p.transpose();
        worst_m = std::max(worst_m, (model.position(ik.joints_rad) - p).norm());
        ++points;
      }
    }
  }
  std::printf("workspace grid: %d points, largest FK(IK(p)) - p %.2e m\n", points, worst_m);
  EXPECT_LT(worst_m, 1e-12);
}

TEST(OmniKinematics, UnreachablePointIsFlaggedAndClosestPoseReturned) {
  const OmniKinematics model;
  const Vector3 s = model.geometry().shoulder_in_device_m;
  for (const Vector3& dir : {Vector3(0.0, 0.0, 1.0), Vector3(0.3, -0.5, 0.8).normalized(),
                             Vector3(-0.6, 0.2, 0.4).normalized()}) {
    const Vector3 far = s + 0.4 * dir;  // 0.4 m > l1 + l2
    const auto ik = model.inverse_position(far);
    EXPECT_FALSE(ik.reachable) << dir.transpose();
    // Closest pose: the arm stretched toward the point, tip at distance l1 + l2 on the same ray.
    const Vector3 tip = model.position(ik.joints_rad) - s;
    EXPECT_NEAR(tip.norm(), 2.0 * kLinkM, 1e-9);
    EXPECT_LT((tip.normalized() - dir).norm(), 1e-9) << dir.transpose();
  }
  // Just inside the reach: reachable.
  EXPECT_TRUE(model.inverse_position(s + Vector3(0.0, 0.0, 2.0 * kLinkM - 1e-6)).reachable);
  // On the waist axis: q1 undefined, flagged.
  EXPECT_FALSE(model.inverse_position(s + Vector3(0.0, -0.1, 0.0)).reachable);
}

TEST(OmniKinematics, HdJointConventionConversions) {
  const Vector3 q(0.1, 0.2, 0.3);
  const Vector3 hd = OmniKinematics::to_hd_joint_angles(q);
  EXPECT_DOUBLE_EQ(hd.z(), 0.5);  // HD reports the third joint relative to the base
  EXPECT_LT((OmniKinematics::from_hd_joint_angles(hd) - q).norm(), 1e-15);
}

TEST(OmniKinematics, StylusFrameAxes) {
  const OmniKinematics model;
  EXPECT_LT((model.orientation(Vector3::Zero(), Vector3::Zero()) - Matrix3::Identity()).norm(),
            1e-15);
  // Roll g3 turns the stylus about its own axis: the z axis stays put at zero arm angles.
  const Matrix3 roll = model.orientation(Vector3::Zero(), Vector3(0.0, 0.0, 0.7));
  EXPECT_LT((roll * Vector3::UnitZ() - Vector3::UnitZ()).norm(), 1e-15);
  EXPECT_NEAR((roll * Vector3::UnitX()).y(), -std::sin(0.7), 1e-15);
  // The waist turns everything by -q1 about +y, like the tip position.
  const Matrix3 waist = model.orientation(Vector3(0.4, 0.0, 0.0), Vector3::Zero());
  EXPECT_LT((waist * Vector3::UnitZ() - Vector3(-std::sin(0.4), 0.0, std::cos(0.4))).norm(), 1e-15);
  // The forearm's -y axis points from the elbow to the tip, at any arm pose (gimbal at zero).
  const Vector3 s = model.geometry().shoulder_in_device_m;
  std::mt19937_64 rng(4);
  for (int i = 0; i < 100; ++i) {
    const Vector3 q = random_joints(rng);
    const Vector3 elbow = s + kLinkM * Vector3(-std::sin(q.x()) * std::cos(q.y()), std::sin(q.y()),
                                               std::cos(q.x()) * std::cos(q.y()));
    const Vector3 forearm = (model.position(q) - elbow) / kLinkM;
    const Matrix3 r = model.orientation(q, Vector3::Zero());
    ASSERT_LT((r * -Vector3::UnitY() - forearm).norm(), 1e-12) << q.transpose();
  }
}

TEST(OmniKinematics, GimbalRoundTripWithOffsets) {
  OmniGeometry geometry;
  geometry.gimbal_offset_rad = Vector3(0.35, -2.1, 1.4);
  const OmniKinematics model(geometry);
  const OmniKinematics plain;
  const Vector3 o = geometry.gimbal_offset_rad;
  // At g = o the stylus is in the frame of the forearm, as with no offset at g = 0.
  EXPECT_LT((model.orientation(Vector3::Zero(), o) - Matrix3::Identity()).norm(), 1e-15);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> yaw(-3.0, 3.0);
  std::uniform_real_distribution<double> pitch(-1.5, 1.5);
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    const Vector3 q = random_joints(rng);
    const Vector3 delta(yaw(rng), pitch(rng), yaw(rng));
    const Vector3 g = o + delta;
    const Matrix3 r = model.orientation(q, g);
    ASSERT_LT((r.transpose() * r - Matrix3::Identity()).norm(), 1e-12);
    ASSERT_NEAR(r.determinant(), 1.0, 1e-12);
    ASSERT_LT((r - plain.orientation(q, delta)).norm(), 1e-15);  // the offset only shifts g
    const Vector3 back = model.gimbal_for_orientation(q, r);
    worst = std::max(worst, (back - g).cwiseAbs().maxCoeff());
    ASSERT_LT((back - g).cwiseAbs().maxCoeff(), 1e-9) << g.transpose();
    const Vector3 back_plain = plain.gimbal_for_orientation(q, r);
    ASSERT_LT((back_plain - delta).cwiseAbs().maxCoeff(), 1e-9) << delta.transpose();
  }
  std::printf("gimbal round trip with offsets: largest error %.2e rad\n", worst);
  // The issue-3 reading: the gimbal angles back from the published quaternion.
  const Quaternion published(0.6469210967625927, -0.405031046104968, -0.036064943439096685,
                             -0.6450909096350691);
  const Vector3 g3 =
      plain.gimbal_for_orientation(Vector3::Zero(), published.normalized().toRotationMatrix());
  EXPECT_LT((g3 - Vector3(0.6181004047393799, 0.6072077751159668, 1.7673544883728027))
                .cwiseAbs()
                .maxCoeff(),
            1e-6)
      << g3.transpose();
}

TEST(OmniKinematics, PoseCombinesPositionAndOrientation) {
  const OmniKinematics model;
  const Vector3 q = OmniKinematics::from_hd_joint_angles(kRecorded[3].hd_joints_rad);
  const Vector3 g(0.2, -0.3, 0.9);
  const auto pose = model.pose(q, g);
  EXPECT_LT((pose.position - model.position(q)).norm(), 1e-15);
  EXPECT_NEAR(pose.orientation.norm(), 1.0, 1e-15);
  EXPECT_LT((pose.orientation.toRotationMatrix() - model.orientation(q, g)).norm(), 1e-14);
}

TEST(OmniKinematics, NoHeapAllocation) {
  const OmniKinematics model;
  const Vector3 q(0.2, 0.1, -0.3);
  const teleop::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 100; ++i) {
    sink += model.position(q).x() + model.jacobian(q)(0, 0) +
            model.inverse_position(Vector3(0.01, 0.0, 0.0)).joints_rad.x() +
            model.gimbal_for_orientation(q, Matrix3::Identity()).x() +
            model.pose(q, q).orientation.w();
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(sink));
}

}  // namespace
