// SerialChain FK and Jacobian against OROCOS KDL (>= 1000 random configurations per robot, max
// difference <= 1e-9) and the Jacobian against central finite differences of FK.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>
#include <stdexcept>

#include "kdl_chain.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"

namespace teleop::control {
namespace {

constexpr int kConfigurations = 2000;

JointVector random_q(const SerialChain& chain, std::mt19937_64& rng) {
  JointVector q;
  for (int i = 0; i < kSlaveJoints; ++i) {
    std::uniform_real_distribution<double> u(chain.position_min()[i], chain.position_max()[i]);
    q[i] = u(rng);
  }
  return q;
}

/// Rotation vector of r (for finite differences of orientation).
Vector3 rotation_vector(const Matrix3& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

class KinematicsVsKdl : public ::testing::TestWithParam<int> {
 protected:
  static ChainDescription model(int which) {
    return which == 0 ? robots::puma560_like() : robots::puncture_arm();
  }
};

TEST_P(KinematicsVsKdl, ForwardKinematicsMatchesKdl) {
  const ChainDescription desc = model(GetParam());
  const SerialChain chain(desc);
  const KDL::Chain kdl = test::make_kdl_chain(desc);
  ASSERT_EQ(kdl.getNrOfJoints(), 6U);
  KDL::ChainFkSolverPos_recursive fk(kdl);
  std::mt19937_64 rng(42);
  double max_pos = 0.0;
  double max_rot = 0.0;
  for (int n = 0; n < kConfigurations; ++n) {
    const JointVector q = random_q(chain, rng);
    KDL::Frame f;
    ASSERT_GE(fk.JntToCart(test::to_kdl(q), f), 0);
    const Isometry3 ref = test::from_kdl(f);
    const Isometry3 ours = chain.forward(q);
    max_pos = std::max(max_pos, (ours.translation() - ref.translation()).cwiseAbs().maxCoeff());
    max_rot = std::max(max_rot, (ours.linear() - ref.linear()).cwiseAbs().maxCoeff());
  }
  std::printf("[%s] FK vs KDL over %d configurations: max |dp| = %.3e m, max |dR| = %.3e\n",
              desc.name.c_str(), kConfigurations, max_pos, max_rot);
  EXPECT_LE(max_pos, 1e-9);
  EXPECT_LE(max_rot, 1e-9);
}

TEST_P(KinematicsVsKdl, JacobianMatchesKdl) {
  const ChainDescription desc = model(GetParam());
  const SerialChain chain(desc);
  const KDL::Chain kdl = test::make_kdl_chain(desc);
  KDL::ChainJntToJacSolver jac_solver(kdl);
  std::mt19937_64 rng(7);
  double max_diff = 0.0;
  for (int n = 0; n < kConfigurations; ++n) {
    const JointVector q = random_q(chain, rng);
    KDL::Jacobian kj(kSlaveJoints);
    ASSERT_GE(jac_solver.JntToJac(test::to_kdl(q), kj), 0);
    const Matrix6 ours = chain.jacobian(q);
    max_diff = std::max(max_diff, (ours - kj.data).cwiseAbs().maxCoeff());
    // forward_and_jacobian agrees with forward().
    Isometry3 tip;
    Matrix6 j2;
    chain.forward_and_jacobian(q, tip, j2);
    ASSERT_TRUE(tip.isApprox(chain.forward(q), 1e-14));
  }
  std::printf("[%s] Jacobian vs KDL over %d configurations: max |dJ| = %.3e\n", desc.name.c_str(),
              kConfigurations, max_diff);
  EXPECT_LE(max_diff, 1e-9);
}

TEST_P(KinematicsVsKdl, JacobianMatchesCentralFiniteDifferences) {
  const ChainDescription desc = model(GetParam());
  const SerialChain chain(desc);
  std::mt19937_64 rng(3);
  constexpr double kH = 1e-6;
  double max_diff = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const JointVector q = random_q(chain, rng);
    const Matrix6 jac = chain.jacobian(q);
    const Isometry3 t0 = chain.forward(q);
    for (int i = 0; i < kSlaveJoints; ++i) {
      JointVector qp = q;
      JointVector qm = q;
      qp[i] += kH;
      qm[i] -= kH;
      const Isometry3 tp = chain.forward(qp);
      const Isometry3 tm = chain.forward(qm);
      const Vector3 dv = (tp.translation() - tm.translation()) / (2.0 * kH);
      // Spatial angular velocity: R(q+h) R(q)^T ~ exp(w h).
      const Vector3 dw = (rotation_vector(tp.linear() * t0.linear().transpose()) -
                          rotation_vector(tm.linear() * t0.linear().transpose())) /
                         (2.0 * kH);
      max_diff = std::max(max_diff, (jac.block<3, 1>(0, i) - dv).cwiseAbs().maxCoeff());
      max_diff = std::max(max_diff, (jac.block<3, 1>(3, i) - dw).cwiseAbs().maxCoeff());
    }
  }
  std::printf("[%s] Jacobian vs central differences (h = 1e-6): max diff = %.3e\n",
              desc.name.c_str(), max_diff);
  EXPECT_LE(max_diff, 1e-7);
}

INSTANTIATE_TEST_SUITE_P(Robots, KinematicsVsKdl, ::testing::Values(0, 1));

TEST(Kinematics, PumaClosedFormAtZero) {
  // Closed form at q = 0 (worked by hand from the DH table): T1 = Rx(pi/2) makes z1 = -y0; a2
  // along x0; d3 along z2 = -y0 and a3 along x0; Rx(pi/2) Rx(-pi/2) = I so frame 3 is the base
  // orientation and d4 goes up z0; the wrist twists cancel and the tool adds 0.1 up.
  const SerialChain chain(robots::puma560_like());
  const Isometry3 t = chain.forward(JointVector::Zero());
  EXPECT_TRUE(t.linear().isApprox(Matrix3::Identity(), 1e-12));
  EXPECT_NEAR(t.translation().x(), 0.4318 + 0.0203, 1e-12);
  EXPECT_NEAR(t.translation().y(), -0.15005, 1e-12);
  EXPECT_NEAR(t.translation().z(), 0.6718 + 0.4318 + 0.10, 1e-12);
}

TEST(Kinematics, PrismaticJointTranslatesAlongItsAxis) {
  const SerialChain chain(robots::puncture_arm());
  JointVector q = JointVector::Zero();
  q << 0.3, -0.4, 0.9, 0.2, -0.7, 0.02;
  const Isometry3 t0 = chain.forward(q);
  q[5] += 0.05;
  const Isometry3 t1 = chain.forward(q);
  // Insertion moves the tip 0.05 m along the needle axis (z of frame 5 = z of the tip frame).
  EXPECT_NEAR((t1.translation() - t0.translation() - 0.05 * t0.linear().col(2)).norm(), 0.0, 1e-12);
  EXPECT_TRUE(t1.linear().isApprox(t0.linear(), 1e-14));
  const Matrix6 jac = chain.jacobian(q);
  const Vector3 axis_column = jac.col(5).head<3>();
  EXPECT_NEAR((axis_column - t0.linear().col(2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(jac.col(5).tail<3>().norm(), 0.0, 1e-15);
}

TEST(Kinematics, RejectsBadDescriptionsNamingTheField) {
  ChainDescription d = robots::puma560_like();
  d.joints[2].max_velocity = -1.0;
  try {
    const SerialChain chain(d);
    FAIL() << "expected ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("joints[2].max_velocity"), std::string::npos) << e.what();
  }
  d = robots::puma560_like();
  d.joints.pop_back();
  EXPECT_THROW(SerialChain{d}, ParameterError);
  d = robots::puma560_like();
  d.convention = "modified_dh";
  EXPECT_THROW(SerialChain{d}, ParameterError);
  d = robots::puma560_like();
  d.joints[0].min = 1.0;
  d.joints[0].max = 0.5;
  EXPECT_THROW(SerialChain{d}, ParameterError);
}

TEST(Kinematics, XyzRpyUsesUrdfConvention) {
  const Isometry3 t = transform_from_xyz_rpy(Vector3(1, 2, 3), Vector3(0.1, -0.2, 0.3));
  const KDL::Frame f(KDL::Rotation::RPY(0.1, -0.2, 0.3), KDL::Vector(1, 2, 3));
  EXPECT_TRUE(t.isApprox(test::from_kdl(f), 1e-14));
}

}  // namespace
}  // namespace teleop::control
