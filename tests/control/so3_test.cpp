// The private SO(3) logarithm (control/src/so3.hpp) against rotations built from a known axis and
// angle by Eigen's AngleAxis: every angle from 1e-14 rad to pi, both sides of the switch from the
// matrix formula to the quaternion one (154 degrees), and rotations that are orthonormal only to
// rounding (products of many).
#include "so3.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

namespace teleop::control {
namespace {

TEST(LogSo3, RecoversAxisTimesAngleOverTheWholeRange) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  double worst = 0.0;
  const double angles[] = {0.0, 1e-14, 1e-9, 1e-5, 1e-3, 0.1, 1.0,
                           2.0, 2.68,  2.69, 2.7,  3.0,  3.1, std::numbers::pi - 1e-6};
  for (const double angle : angles) {
    for (int i = 0; i < 200; ++i) {
      const Vector3 axis = Vector3(g(rng), g(rng), g(rng)).normalized();
      const Matrix3 r = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      const Vector3 w = detail::log_so3(r);
      const double err = (w - angle * axis).norm();
      worst = std::max(worst, err / std::max(angle, 1e-300) * (angle > 0.0 ? 1.0 : 0.0));
      // Absolute accuracy: rounding of the matrix entries; near pi the axis is found through the
      // quaternion, whose accuracy there is sqrt(eps)-like in the angle's distance to pi.
      EXPECT_LT(err, angle > 3.0 ? 1e-7 : 1e-14) << "angle " << angle;
    }
  }
  std::printf("largest relative error below pi: %.2g\n", worst);
}

TEST(LogSo3, AtPiGivesARotationVectorOfThatRotation) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Vector3 axis = Vector3(g(rng), g(rng), g(rng)).normalized();
    const Matrix3 r = Eigen::AngleAxisd(std::numbers::pi, axis).toRotationMatrix();
    const Vector3 w = detail::log_so3(r);
    EXPECT_NEAR(w.norm(), std::numbers::pi, 1e-7);
    const Matrix3 back = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    EXPECT_LT((back - r).norm(), 1e-7);
  }
}

TEST(LogSo3, ARotationOrthonormalOnlyToRoundingStillGivesItsAngle) {
  // 10 000 small rotations about one axis: the product has drifted off SO(3) by rounding only.
  const Vector3 axis = Vector3(1.0, -2.0, 0.5).normalized();
  const Matrix3 step = Eigen::AngleAxisd(2e-4, axis).toRotationMatrix();
  Matrix3 r = Matrix3::Identity();
  for (int i = 0; i < 10000; ++i) {
    r = r * step;
  }
  const Vector3 w = detail::log_so3(r);
  EXPECT_NEAR(w.norm(), 2.0, 1e-10);
  EXPECT_LT((w.normalized() - axis).norm(), 1e-10);
}

}  // namespace
}  // namespace teleop::control
