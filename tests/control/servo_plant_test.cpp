// JointServoPlant against closed forms: delay, exact first-order step response, velocity limit and
// quantisation.
#include "teleop/control/servo_plant.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "teleop/control/parameter_error.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 0.001;

ServoPlantParams ideal(int delay) {
  ServoPlantParams p;
  p.delay_cycles = delay;
  p.lag_time_constant_s = 0.0;
  p.max_velocity_rad_s = 1e9;
  p.counts_per_unit = 0.0;
  return p;
}

TEST(ServoPlant, DelaysTargetByExactlyDelayCycles) {
  for (int delay : {0, 1, 3, JointServoPlant::kMaxDelayCycles}) {
    JointServoPlant plant(ideal(delay), 0.0);
    for (int k = 0; k < 200; ++k) {
      const double out = plant.step(static_cast<double>(k + 1), kDt);
      const double expected = k + 1 - delay >= 1 ? static_cast<double>(k + 1 - delay) : 0.0;
      ASSERT_DOUBLE_EQ(out, expected) << "delay " << delay << " cycle " << k;
    }
  }
}

TEST(ServoPlant, FirstOrderLagMatchesExponentialStepResponse) {
  ServoPlantParams p = ideal(0);
  p.lag_time_constant_s = 0.01;
  JointServoPlant plant(p, 0.0);
  for (int k = 1; k <= 100; ++k) {
    plant.step(1.0, kDt);
    const double expected = 1.0 - std::exp(-k * kDt / p.lag_time_constant_s);
    ASSERT_NEAR(plant.position(), expected, 1e-12) << "cycle " << k;
  }
  // After one time constant (10 cycles) the response is 1 - e^-1 = 63.2 %.
  JointServoPlant again(p, 0.0);
  for (int k = 0; k < 10; ++k) {
    again.step(1.0, kDt);
  }
  EXPECT_NEAR(again.position(), 0.6321205588, 1e-9);
}

TEST(ServoPlant, VelocityLimitCapsEveryStep) {
  ServoPlantParams p = ideal(0);
  p.max_velocity_rad_s = 2.0;  // [unit/s] -> 0.002 per 1 ms cycle
  JointServoPlant plant(p, 0.0);
  for (int k = 1; k <= 50; ++k) {
    plant.step(1.0, kDt);
    ASSERT_NEAR(plant.position(), 0.002 * k, 1e-12);
    ASSERT_NEAR(plant.velocity(), 2.0, 1e-9);
  }
  // Moving back down: the limit is symmetric.
  plant.step(-1.0, kDt);
  EXPECT_NEAR(plant.velocity(), -2.0, 1e-9);
}

TEST(ServoPlant, MeasurementIsQuantisedToEncoderCounts) {
  ServoPlantParams p = ideal(0);
  p.counts_per_unit = std::pow(2.0, 17) / (2.0 * std::numbers::pi);
  JointServoPlant plant(p, 0.0);
  const double count = 1.0 / p.counts_per_unit;  // one count [rad]
  plant.step(0.4 * count, kDt);
  EXPECT_EQ(plant.measured(), 0.0);
  EXPECT_DOUBLE_EQ(plant.position(), 0.4 * count);
  plant.step(0.6 * count, kDt);
  EXPECT_NEAR(plant.measured(), count, 1e-15);
  plant.step(12345.3 * count, kDt);
  EXPECT_NEAR(plant.measured() / count, 12345.0, 1e-6);
  // The quantisation error is never more than half a count.
  for (int k = 0; k < 1000; ++k) {
    const double target = 0.001 * k;
    plant.step(target, kDt);
    ASSERT_LE(std::abs(plant.measured() - plant.position()), 0.5 * count + 1e-15);
  }
}

TEST(ServoPlant, NonFiniteTargetHoldsLastTarget) {
  JointServoPlant plant(ideal(1), 0.0);
  plant.step(0.5, kDt);
  plant.step(std::nan(""), kDt);
  EXPECT_DOUBLE_EQ(plant.position(), 0.5);
  plant.step(std::numeric_limits<double>::infinity(), kDt);
  EXPECT_DOUBLE_EQ(plant.position(), 0.5);
  EXPECT_TRUE(std::isfinite(plant.measured()));
}

TEST(ServoPlant, ResetFillsDelayLineAndStops) {
  JointServoPlant plant(ideal(5), 0.0);
  for (int k = 0; k < 10; ++k) {
    plant.step(1.0, kDt);
  }
  plant.reset(-0.25);
  EXPECT_DOUBLE_EQ(plant.position(), -0.25);
  EXPECT_DOUBLE_EQ(plant.velocity(), 0.0);
  // The delay line holds the reset position: the next 5 outputs stay there.
  for (int k = 0; k < 5; ++k) {
    EXPECT_DOUBLE_EQ(plant.step(3.0, kDt), -0.25);
  }
  EXPECT_DOUBLE_EQ(plant.step(3.0, kDt), 3.0);
}

TEST(ServoPlant, RejectsBadParametersNamingTheField) {
  ServoPlantParams p;
  p.delay_cycles = JointServoPlant::kMaxDelayCycles + 1;
  try {
    JointServoPlant plant(p);
    FAIL() << "expected ParameterError";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("delay_cycles"), std::string::npos);
  }
  p = ServoPlantParams{};
  p.max_velocity_rad_s = 0.0;
  EXPECT_THROW(JointServoPlant{p}, ParameterError);
  p = ServoPlantParams{};
  p.lag_time_constant_s = -1.0;
  EXPECT_THROW(JointServoPlant{p}, ParameterError);
  p = ServoPlantParams{};
  p.counts_per_unit = std::nan("");
  EXPECT_THROW(JointServoPlant{p}, ParameterError);
}

}  // namespace
}  // namespace teleop::control
