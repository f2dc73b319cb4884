// The master's angular speed over a sliding window (MasterAngularSpeedMonitor) and the rotation
// between two quaternions, against closed forms: a turn at constant rate about a fixed axis is
// measured exactly once the window is covered, q and -q are the same orientation, a turn of more
// than half a revolution within the window is not folded back, and noise does not add up.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "alloc_counter.hpp"
#include "teleop/control/master_angular_speed_monitor.hpp"
#include "teleop/control/parameter_error.hpp"

namespace {

using teleop::Quaternion;
using teleop::Vector3;
using teleop::control::MasterAngularSpeedMonitor;

constexpr std::int64_t kMs = 1'000'000;
constexpr double kPi = std::numbers::pi;

Quaternion about(const Vector3& axis, double angle_rad) {
  return Quaternion(Eigen::AngleAxisd(angle_rad, axis.normalized()));
}

TEST(RotationBetween, IsTheAngleAboutTheAxisInTheDeviceFrame) {
  const Quaternion from = about({0.3, -0.2, 0.9}, 0.7);
  const std::array<Vector3, 4> axes{Vector3::UnitX(), Vector3::UnitY(), Vector3::UnitZ(),
                                    Vector3(1.0, -2.0, 0.5).normalized()};
  for (const Vector3& axis : axes) {
    for (const double a : {1e-9, 1e-4, 0.2, kPi / 2.0, 3.0}) {
      const Quaternion to = about(axis, a) * from;  // turned about `axis` of the device frame
      const Vector3 v = MasterAngularSpeedMonitor::rotation_between(from, to);
      EXPECT_NEAR(v.norm(), a, 1e-12) << axis.transpose() << " " << a;
      EXPECT_LT((v - a * axis).norm(), 1e-12) << axis.transpose() << " " << a;
    }
  }
}

TEST(RotationBetween, QAndMinusQAreTheSameOrientation) {
  const Quaternion from = about(Vector3::UnitZ(), 0.1);
  const Quaternion to = about(Vector3::UnitZ(), 0.3);
  Quaternion neg_to = to;
  neg_to.coeffs() = -to.coeffs();
  Quaternion neg_from = from;
  neg_from.coeffs() = -from.coeffs();
  EXPECT_NEAR(MasterAngularSpeedMonitor::rotation_between(from, neg_to).norm(), 0.2, 1e-12);
  EXPECT_NEAR(MasterAngularSpeedMonitor::rotation_between(neg_from, to).norm(), 0.2, 1e-12);
  EXPECT_NEAR(MasterAngularSpeedMonitor::rotation_between(to, neg_to).norm(), 0.0, 1e-12);
  // Past half a turn the short way round is taken: 270 deg about z is 90 deg the other way.
  const Vector3 v = MasterAngularSpeedMonitor::rotation_between(Quaternion::Identity(),
                                                                about(Vector3::UnitZ(), 1.5 * kPi));
  EXPECT_LT((v - Vector3(0.0, 0.0, -kPi / 2.0)).norm(), 1e-12);
}

TEST(MasterAngularSpeedMonitor, ConstantRateIsMeasuredExactlyOnceTheWindowIsCovered) {
  MasterAngularSpeedMonitor m(15 * kMs, 20.0);
  const Vector3 axis = Vector3(0.2, 1.0, -0.4).normalized();
  const double rate_rad_s = 15.0;
  double last = 0.0;
  {
    const teleop::test::AllocationScope scope;  // the 1 kHz path allocates nothing
    for (int i = 0; i <= 40; ++i) {
      last = m.update(i * kMs, about(axis, rate_rad_s * i * 1e-3));
      if (i < 15) {
        EXPECT_EQ(last, 0.0) << "sample " << i << ": the window is not covered yet";
      } else {
        EXPECT_NEAR(last, rate_rad_s, 1e-9) << "sample " << i;
      }
    }
    EXPECT_EQ(scope.allocations(), 0U);
  }
  EXPECT_FALSE(m.over_limit());  // 15 rad/s: a fast hand, under 20
  EXPECT_EQ(m.span_ns(), 15 * kMs);
}

TEST(MasterAngularSpeedMonitor, TwentyFiveRadPerSecondIsOverTheLimit) {
  MasterAngularSpeedMonitor m(15 * kMs, 20.0);
  for (int i = 0; i <= 15; ++i) {
    m.update(i * kMs, about(Vector3::UnitX(), 25.0 * i * 1e-3));
  }
  EXPECT_NEAR(m.speed_rad_s(), 25.0, 1e-9);
  EXPECT_TRUE(m.over_limit());
}

// 30 rad/s over a 200 ms window is 6 rad, almost a full turn: the net rotation from the first to
// the last sample would be 0.28 rad (1.4 rad/s); the summed increments give the true rate.
TEST(MasterAngularSpeedMonitor, MoreThanHalfATurnWithinTheWindowIsNotFoldedBack) {
  MasterAngularSpeedMonitor m(200 * kMs, 20.0);
  for (int i = 0; i <= 200; ++i) {
    m.update(i * kMs, about(Vector3::UnitZ(), 30.0 * i * 1e-3));
  }
  EXPECT_NEAR(m.speed_rad_s(), 30.0, 1e-9);
  EXPECT_TRUE(m.over_limit());
}

TEST(MasterAngularSpeedMonitor, AlternatingNoiseDoesNotAddUp) {
  // +-5 mrad about x every sample (10 mrad steps, 10 rad/s if each step were summed in size).
  MasterAngularSpeedMonitor m(15 * kMs, 20.0);
  for (int i = 0; i <= 30; ++i) {
    m.update(i * kMs, about(Vector3::UnitX(), (i % 2 == 0 ? 0.005 : -0.005)));
  }
  EXPECT_LT(m.speed_rad_s(), 0.01 / 0.015 + 1e-9);  // at most one step over the window
}

TEST(MasterAngularSpeedMonitor, OlderSamplesAreIgnoredAndNonFiniteClearsTheHistory) {
  MasterAngularSpeedMonitor m(10 * kMs, 20.0);
  for (int i = 0; i <= 10; ++i) {
    m.update(i * kMs, about(Vector3::UnitY(), 1.0 * i * 1e-3));
  }
  EXPECT_NEAR(m.speed_rad_s(), 1.0, 1e-9);
  EXPECT_NEAR(m.update(5 * kMs, about(Vector3::UnitY(), 3.0)), 1.0, 1e-9);  // not newer
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(m.update(11 * kMs, Quaternion(nan, 0.0, 0.0, 0.0)), 0.0);
  EXPECT_EQ(m.update(12 * kMs, about(Vector3::UnitY(), 3.0)), 0.0);  // a new history
  EXPECT_EQ(m.update(22 * kMs, about(Vector3::UnitY(), 3.0)), 0.0);
}

TEST(MasterAngularSpeedMonitor, RefusesAWindowOrLimitThatIsNotPositive) {
  EXPECT_THROW(MasterAngularSpeedMonitor(0, 20.0), teleop::control::ParameterError);
  EXPECT_THROW(MasterAngularSpeedMonitor(15 * kMs, 0.0), teleop::control::ParameterError);
  const auto issues =
      MasterAngularSpeedMonitor::validate(-1, std::numeric_limits<double>::infinity());
  ASSERT_EQ(issues.size(), 2U);
  EXPECT_EQ(issues[0].field, "window_ns");
  EXPECT_EQ(issues[1].field, "limit_rad_s");
}

}  // namespace
