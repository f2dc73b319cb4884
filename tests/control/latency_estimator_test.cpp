// LatencyEstimator against known delays: JointServoPlant per joint (transport delay + first-order
// lag + encoder quantization) driven by smooth sinusoids, whose latency is known in closed form,
// and an analytic fractional delay for the parabolic refinement. Plus the validity rules, invalid
// inputs, allocation and the configuration rules.
#include "teleop/control/latency_estimator.hpp"

#include <gtest/gtest.h>

#include <alloc_counter.hpp>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/control/servo_plant.hpp"

namespace teleop::control {
namespace {

constexpr double kT = 0.001;           // sample period [s]
constexpr double kTolerance = 1.5e-4;  // [s]
constexpr double kTwoPi = 6.283185307179586;

/// Smooth joint motion: per joint a sinusoid of 0.3..1 Hz, amplitude scaled by `amplitude`.
JointVector motion(double t, double amplitude = 1.0) {
  constexpr std::array<double, kSlaveJoints> kHz{0.3, 0.45, 0.6, 0.75, 0.9, 1.0};
  constexpr std::array<double, kSlaveJoints> kAmp{0.5, 0.4, 0.3, 0.3, 0.2, 0.2};  // [rad]
  constexpr std::array<double, kSlaveJoints> kPhase{0.0, 1.0, 2.0, 3.0, 4.0, 5.0};
  JointVector q;
  for (int j = 0; j < kSlaveJoints; ++j) {
    const auto i = static_cast<std::size_t>(j);
    q[j] = 0.1 * j + amplitude * kAmp[i] * std::sin(kTwoPi * kHz[i] * t + kPhase[i]);
  }
  return q;
}

/// Which measurement update() is given with the command u_k sent at t_k = k T.
enum class Pairing {
  kAfterStep,   ///< the position step(u_k) returns (the end of the period, t_k + T)
  kSameInstant  ///< the position at t_k, read before u_k is sent
};

/// The plant's latency in closed form [s]: d cycles of transport delay plus the DC group delay of
/// the exactly discretised lag y_k = (1 - a) y_k-1 + a u_k, a = 1 - exp(-T/tau), which is
/// (1 - a) / a = 1 / (exp(T/tau) - 1) cycles (= tau - T/2 + T^2/(12 tau) + ...: the lag's tau
/// less the half period of the hold), plus one cycle when the position is read before the step.
double true_latency_s(int delay_cycles, double tau_s, Pairing pairing) {
  const double lag_cycles = tau_s > 0.0 ? 1.0 / std::expm1(kT / tau_s) : 0.0;
  const double read_cycles = pairing == Pairing::kSameInstant ? 1.0 : 0.0;
  return (delay_cycles + lag_cycles + read_cycles) * kT;
}

/// A plant with `delay_cycles` of transport delay and lag `tau_s` [s], encoder quantization on.
ServoPlantParams servo_params(int delay_cycles, double tau_s) {
  ServoPlantParams p;
  p.delay_cycles = delay_cycles;
  p.lag_time_constant_s = tau_s;
  return p;
}

struct Servo {
  explicit Servo(const ServoPlantParams& p) {
    const JointVector q0 = motion(0.0);
    for (int j = 0; j < kSlaveJoints; ++j) {
      plants[static_cast<std::size_t>(j)] = JointServoPlant(p, q0[j]);
    }
  }
  JointVector measured() const {
    JointVector y;
    for (int j = 0; j < kSlaveJoints; ++j) {
      y[j] = plants[static_cast<std::size_t>(j)].measured();
    }
    return y;
  }
  JointVector step(const JointVector& u) {
    JointVector y;
    for (int j = 0; j < kSlaveJoints; ++j) {
      y[j] = plants[static_cast<std::size_t>(j)].step(u[j], kT);
    }
    return y;
  }
  std::array<JointServoPlant, kSlaveJoints> plants{
      JointServoPlant(ServoPlantParams{}), JointServoPlant(ServoPlantParams{}),
      JointServoPlant(ServoPlantParams{}), JointServoPlant(ServoPlantParams{}),
      JointServoPlant(ServoPlantParams{}), JointServoPlant(ServoPlantParams{})};
};

/// Runs `seconds` of motion through the plant and the estimator; `offset` is added to the
/// measurement (a constant tracking offset).
LatencyEstimate identify(LatencyEstimator& est, const ServoPlantParams& p, Pairing pairing,
                         double seconds, double amplitude = 1.0,
                         const JointVector& offset = JointVector::Zero()) {
  Servo servo(p);
  const auto n = static_cast<int>(seconds / kT);
  for (int k = 0; k < n; ++k) {
    const JointVector u = motion(k * kT, amplitude);
    const JointVector before = servo.measured();
    const JointVector after = servo.step(u);
    est.update(u, (pairing == Pairing::kAfterStep ? after : before) + offset);
  }
  return est.estimate();
}

TEST(LatencyEstimator, IdentifiesTransportDelayPlusLagOfTheServoPlant) {
  for (const Pairing pairing : {Pairing::kAfterStep, Pairing::kSameInstant}) {
    for (const int d : {1, 2, 4}) {
      for (const double tau : {0.0, 0.001, 0.002}) {
        const ServoPlantParams p = servo_params(d, tau);
        LatencyEstimator est{LatencyEstimatorConfig{}};
        const LatencyEstimate e = identify(est, p, pairing, 4.0);
        const double truth = true_latency_s(d, tau, pairing);
        std::printf(
            "pairing %-12s d=%d tau=%.3f ms: identified %.4f ms, true %.4f ms "
            "(error %+.2f us; d T + tau = %.1f ms), residual %.2e, excitation %.3f s\n",
            pairing == Pairing::kAfterStep ? "after-step" : "same-instant", d, tau * 1e3,
            e.latency_s * 1e3, truth * 1e3, (e.latency_s - truth) * 1e6, (d * kT + tau) * 1e3,
            e.residual_rms, e.excitation_s);
        EXPECT_TRUE(e.valid) << "d=" << d << " tau=" << tau;
        EXPECT_NEAR(e.latency_s, truth, kTolerance) << "d=" << d << " tau=" << tau;
        EXPECT_LT(e.residual_rms, 1e-4);
        // Every cycle moves once the history is full (31 cycles): 2 s * (1 - exp(-3.969 / 2)).
        EXPECT_NEAR(e.excitation_s, 2.0 * -std::expm1(-3.969 / 2.0), 0.01);
      }
    }
  }
}

TEST(LatencyEstimator, RefinesAFractionalDelayExactly) {
  // measured(t) = commanded(t - L) in closed form, L = 3.37 cycles: the parabola's vertex.
  constexpr double kDelayCycles = 3.37;
  LatencyEstimator est{LatencyEstimatorConfig{}};
  for (int k = 0; k < 3000; ++k) {
    est.update(motion(k * kT), motion((k - kDelayCycles) * kT));
  }
  const LatencyEstimate e = est.estimate();
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.latency_s, kDelayCycles * kT, 0.005 * kT);
  // Half a cycle of error remains without the refinement: the test can tell.
  EXPECT_GT(std::abs(std::round(kDelayCycles) * kT - kDelayCycles * kT), 0.3 * kT);
}

TEST(LatencyEstimator, AConstantTrackingOffsetDoesNotBiasTheDelay) {
  const ServoPlantParams p = servo_params(2, 0.001);
  JointVector offset;
  offset << 0.02, -0.01, 0.005, 0.0, 0.03, -0.02;  // [rad], e.g. gravity sag
  LatencyEstimator est{LatencyEstimatorConfig{}};
  const LatencyEstimate e = identify(est, p, Pairing::kAfterStep, 4.0, 1.0, offset);
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.latency_s, true_latency_s(2, 0.001, Pairing::kAfterStep), kTolerance);
  EXPECT_LT(e.residual_rms, 1e-4);  // the offset is not part of the residual
}

TEST(LatencyEstimator, NoOrTooSlowMotionIsNotValid) {
  const ServoPlantParams p = servo_params(2, 0.001);
  {
    LatencyEstimator est{LatencyEstimatorConfig{}};
    const LatencyEstimate e = identify(est, p, Pairing::kAfterStep, 3.0, 0.0);  // at rest
    EXPECT_FALSE(e.valid);
    EXPECT_EQ(e.excitation_s, 0.0);
  }
  {
    // Joint 5 is the fastest: 0.2 rad * 2 pi * 1 Hz * 0.003 = 3.8 mrad/s < 5 mrad/s.
    LatencyEstimator est{LatencyEstimatorConfig{}};
    const LatencyEstimate e = identify(est, p, Pairing::kAfterStep, 3.0, 0.003);
    EXPECT_FALSE(e.valid);
    EXPECT_EQ(e.excitation_s, 0.0);
  }
  {
    // The same motion 3x faster (11 mrad/s peak) is seen, but after 0.25 s for less than
    // min_excitation_s.
    LatencyEstimator est{LatencyEstimatorConfig{}};
    const LatencyEstimate early = identify(est, p, Pairing::kAfterStep, 0.25, 0.009);
    EXPECT_FALSE(early.valid);
    EXPECT_GT(early.excitation_s, 0.0);
    EXPECT_LT(early.excitation_s, 0.3);
  }
}

TEST(LatencyEstimator, ALatencyBeyondTheCandidatesIsNotValid) {
  const ServoPlantParams p = servo_params(12, 0.0);
  LatencyEstimatorConfig c;
  c.max_delay_cycles = 8;
  LatencyEstimator short_est(c);
  const LatencyEstimate e = identify(short_est, p, Pairing::kAfterStep, 3.0);
  EXPECT_FALSE(e.valid);
  EXPECT_NEAR(e.latency_s, 8 * kT, 1e-12);  // the edge of the candidates
  EXPECT_GT(e.excitation_s, 1.5);
  // The same run with room for it is identified.
  c.max_delay_cycles = 16;
  LatencyEstimator long_est(c);
  const LatencyEstimate ok = identify(long_est, p, Pairing::kAfterStep, 3.0);
  EXPECT_TRUE(ok.valid);
  EXPECT_NEAR(ok.latency_s, 12 * kT, kTolerance);
}

TEST(LatencyEstimator, UnfollowedCommandsGiveNoValidMinimum) {
  // The slave does not move at all: every candidate leaves the same mismatch.
  LatencyEstimator est{LatencyEstimatorConfig{}};
  const JointVector still = motion(0.0);
  for (int k = 0; k < 3000; ++k) {
    est.update(motion(k * kT), still);
  }
  const LatencyEstimate e = est.estimate();
  EXPECT_GT(e.excitation_s, 1.5);
  EXPECT_FALSE(e.valid);
}

TEST(LatencyEstimator, APureRampCannotSeparateDelayFromOffsetAndIsNotValid) {
  // u_j = v_j t: measured = u(t - 3 T) + offset is u minus a constant, so is every candidate
  // u(t - d T), and the offset-free costs are all zero but for rounding (which, unchecked, made a
  // "valid" minimum anywhere for this ramp).
  LatencyEstimator est{LatencyEstimatorConfig{}};
  for (int k = 0; k < 3000; ++k) {
    const double t = k * kT;
    JointVector u;
    JointVector y;
    for (int j = 0; j < kSlaveJoints; ++j) {
      u[j] = 2.0 * (j + 1) * t + 0.3 * j;
      y[j] = 2.0 * (j + 1) * (t - 3 * kT) + 0.3 * j + 0.04;
    }
    est.update(u, y);
  }
  const LatencyEstimate e = est.estimate();
  EXPECT_GT(e.excitation_s, 1.5);
  EXPECT_FALSE(e.valid);
}

bool finite(const LatencyEstimate& e) {
  return std::isfinite(e.latency_s) && std::isfinite(e.residual_rms) &&
         std::isfinite(e.excitation_s);
}

TEST(LatencyEstimator, NonFiniteInputsAreSkippedAndKeepTheTimeAlignment) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const ServoPlantParams p = servo_params(2, 0.001);
  Servo servo(p);
  LatencyEstimator est{LatencyEstimatorConfig{}};
  bool always_finite = true;
  for (int k = 0; k < 6000; ++k) {
    JointVector u = motion(k * kT);
    if (k % 97 == 0) {
      u[2] = kNan;  // the plant holds its last target, as a drive does
    }
    if (k % 211 == 0) {
      u.setConstant(-kInf);
    }
    JointVector y = servo.step(u);
    if (k % 89 == 0) {
      y[0] = kInf;
    }
    if (k == 1000) {
      y[3] = 1e200;  // finite, but its square overflows: the costs start afresh
    }
    est.update(u, y);
    always_finite = always_finite && finite(est.estimate());
  }
  EXPECT_TRUE(always_finite);
  const LatencyEstimate e = est.estimate();
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.latency_s, true_latency_s(2, 0.001, Pairing::kAfterStep), kTolerance);
}

TEST(LatencyEstimator, AGapInTheCommandsDoesNotMisalignTheHistory) {
  // measured = commanded exactly 3 cycles earlier: with the gaps kept as gaps, every cost sample
  // pairs the right command and the minimum leaves no residual (a history that skipped the
  // gaps would pair commands one cycle off for the next 30 cycles).
  LatencyEstimator est{LatencyEstimatorConfig{}};
  for (int k = 0; k < 3000; ++k) {
    JointVector u = motion(k * kT);
    if (k % 250 == 0) {
      u[4] = std::numeric_limits<double>::quiet_NaN();
    }
    est.update(u, motion((k - 3) * kT));
  }
  const LatencyEstimate e = est.estimate();
  EXPECT_TRUE(e.valid);
  EXPECT_NEAR(e.latency_s, 3 * kT, 1e-3 * kT);
  EXPECT_LT(e.residual_rms, 1e-9);
}

TEST(LatencyEstimator, ResetForgetsEverything) {
  const ServoPlantParams p = servo_params(3, 0.001);
  LatencyEstimator est{LatencyEstimatorConfig{}};
  ASSERT_TRUE(identify(est, p, Pairing::kAfterStep, 2.0).valid);
  est.reset();
  const LatencyEstimate e = est.estimate();
  EXPECT_FALSE(e.valid);
  EXPECT_EQ(e.excitation_s, 0.0);
  EXPECT_EQ(e.latency_s, 0.0);
}

TEST(LatencyEstimator, UpdateEstimateAndResetNeverAllocate) {
  LatencyEstimatorConfig c;
  c.max_delay_cycles = 256;
  LatencyEstimator est(c);  // may allocate
  const teleop::test::AllocationScope scope;
  for (int k = 0; k < 3000; ++k) {
    JointVector y = motion((k - 2.5) * kT);
    if (k % 101 == 0) {
      y[1] = std::numeric_limits<double>::quiet_NaN();
    }
    est.update(motion(k * kT), y);
    const LatencyEstimate e = est.estimate();
    if (k == 2000) {
      EXPECT_TRUE(e.valid);
      est.reset();
    }
  }
  EXPECT_EQ(scope.allocations(), 0U);
}

/// The field of the only issue `config` has ("" if none or several).
std::string bad_field(const LatencyEstimatorConfig& config) {
  const std::vector<FieldIssue> issues = validate(config);
  return issues.size() == 1 ? issues.front().field : std::string();
}

TEST(LatencyEstimator, ValidateNamesTheBadField) {
  EXPECT_TRUE(validate(LatencyEstimatorConfig{}).empty());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto with = [](auto set) {
    LatencyEstimatorConfig c;
    set(c);
    return c;
  };
  EXPECT_EQ(bad_field(with([](auto& c) { c.sample_period_s = 0.0; })), "sample_period_s");
  EXPECT_EQ(bad_field(with([&](auto& c) { c.sample_period_s = nan; })), "sample_period_s");
  EXPECT_EQ(bad_field(with([](auto& c) { c.max_delay_cycles = 1; })), "max_delay_cycles");
  EXPECT_EQ(bad_field(with([](auto& c) { c.max_delay_cycles = 257; })), "max_delay_cycles");
  EXPECT_TRUE(validate(with([](auto& c) { c.max_delay_cycles = 2; })).empty());
  EXPECT_TRUE(validate(with([](auto& c) { c.max_delay_cycles = 256; })).empty());
  EXPECT_EQ(bad_field(with([](auto& c) { c.window_s = -1.0; })), "window_s");
  EXPECT_EQ(bad_field(with([](auto& c) {
              c.window_s = 0.0005;
              c.min_excitation_s = 0.0;
            })),
            "window_s");
  EXPECT_EQ(bad_field(with([](auto& c) { c.min_joint_speed = -0.1; })), "min_joint_speed");
  EXPECT_EQ(bad_field(with([&](auto& c) { c.min_joint_speed = nan; })), "min_joint_speed");
  EXPECT_EQ(bad_field(with([](auto& c) { c.min_excitation_s = 2.0; })), "min_excitation_s");
  EXPECT_EQ(bad_field(with([](auto& c) { c.min_excitation_s = -0.1; })), "min_excitation_s");

  LatencyEstimatorConfig bad;
  bad.max_delay_cycles = 0;
  try {
    const LatencyEstimator est(bad);
    ADD_FAILURE() << "no exception";
  } catch (const ParameterError& e) {
    EXPECT_NE(std::string(e.what()).find("max_delay_cycles"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace teleop::control
