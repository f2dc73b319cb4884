// Servo latency compensation: the motion tracker against its closed forms (poles, type-3
// following), the reference predictor's bounds (ramp-in, speed fade, offset clamp, horizon slew),
// and the closed loop through the servo plant: the measured slave against the hand on the paper's
// scenarios with and without compensation, with commanded and measured feedback.
#include "teleop/control/latency_compensation.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "closed_loop.hpp"
#include "hand_loop.hpp"
#include "teleop/control/motion_tracker.hpp"
#include "teleop/control/parameter_error.hpp"

namespace teleop::control {
namespace {

constexpr double kT = 0.001;

TEST(MotionTracker, GainsPutAllThreePolesAtTheDesignPole) {
  const double z0 = std::exp(-2.0 * std::numbers::pi * 8.0 * kT);
  const MotionTrackerGains g = motion_tracker_gains(z0);
  Eigen::Matrix3d f;
  f << 1.0, 1.0, 0.5, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0;
  const Eigen::Vector3d l(g.l1, g.l2, g.l3);
  const Eigen::RowVector3d c(1.0, 0.0, 0.0);
  const Eigen::Matrix3d m = (Eigen::Matrix3d::Identity() - l * c) * f;
  const Eigen::Vector3cd ev = m.eigenvalues();
  for (int i = 0; i < 3; ++i) {
    // A triple root is found to about eps^(1/3).
    EXPECT_NEAR(std::abs(ev[i] - z0), 0.0, 1e-4) << i;
  }
}

TEST(MotionTracker, FollowsARampAndAParabolaWithoutSteadyStateError) {
  MotionTracker<1> tr(std::exp(-2.0 * std::numbers::pi * 8.0 * kT));
  tr.reset(Eigen::Matrix<double, 1, 1>(0.0));
  double t = 0.0;
  for (int k = 1; k <= 2000; ++k) {
    t = k * kT;
    tr.update(Eigen::Matrix<double, 1, 1>(0.05 * t), kT);  // 50 mm/s ramp
  }
  EXPECT_NEAR(tr.velocity()[0], 0.05, 1e-9);
  EXPECT_NEAR(tr.position()[0], 0.05 * t, 1e-9);
  EXPECT_NEAR(tr.acceleration()[0], 0.0, 1e-6);
  tr.reset(Eigen::Matrix<double, 1, 1>(0.0));
  for (int k = 1; k <= 2000; ++k) {
    t = k * kT;
    tr.update(Eigen::Matrix<double, 1, 1>(0.5 * 0.3 * t * t), kT);  // 0.3 m/s^2
  }
  EXPECT_NEAR(tr.acceleration()[0], 0.3, 1e-6);
  EXPECT_NEAR(tr.velocity()[0], 0.3 * t, 1e-8);
}

LatencyCompensationConfig compensation(double latency_s) {
  LatencyCompensationConfig c;
  c.latency_s = latency_s;
  return c;
}

TEST(ReferencePredictor, PredictsTheHorizonAheadAfterTheRamp) {
  ReferencePredictor p(compensation(0.004), kT);
  p.restart();
  const Vector3 v(0.06, -0.03, 0.02);
  const Vector3 a(0.4, 0.1, -0.2);
  Vector3 off = Vector3::Zero();
  for (int k = 0; k < 200; ++k) {
    off = p.offset(v, a, kT);
  }
  const double h = 0.004;
  const double s2 = v.squaredNorm();
  const double fade = s2 / (s2 + 0.002 * 0.002);
  EXPECT_LT((off - fade * (v * h + 0.5 * h * h * a)).norm(), 1e-12);
}

TEST(ReferencePredictor, RampsInAfterAnchoringWithoutAStep) {
  LatencyCompensationConfig c = compensation(0.004);
  c.ramp_in_s = 0.05;
  ReferencePredictor p(c, kT);
  p.restart();
  const Vector3 v(0.1, 0.0, 0.0);
  double prev = 0.0;
  double max_step = 0.0;
  for (int k = 0; k < 100; ++k) {
    const double x = p.offset(v, Vector3::Zero(), kT).x();
    max_step = std::max(max_step, std::abs(x - prev));
    prev = x;
  }
  // Full offset 0.4 mm; a smoothstep over 50 cycles moves at most 1.5 / 50 of it per cycle.
  EXPECT_NEAR(prev, 0.1 * 0.004 * 0.01 / (0.01 + 0.000004), 1e-12);
  EXPECT_LE(max_step, 1.5 / 50.0 * 0.4e-3 + 1e-12);
  EXPECT_GT(max_step, 1.4 / 50.0 * 0.4e-3);
}

TEST(ReferencePredictor, FadesAtLowSpeedAndNeverExceedsItsBounds) {
  LatencyCompensationConfig c = compensation(0.02);
  c.ramp_in_s = 0.0;
  c.max_offset_m = 0.001;
  ReferencePredictor p(c, kT);
  // At 0.2 mm/s (a tenth of min_speed) the offset is 1 % of v h.
  const Vector3 slow(0.0002, 0.0, 0.0);
  EXPECT_NEAR(p.offset(slow, Vector3::Zero(), kT).x(), 0.0002 * 0.02 / 101.0, 1e-15);
  // 0.5 m/s over 20 ms would be 10 mm: clamped to 1 mm, direction kept.
  const Vector3 fast(0.3, 0.4, 0.0);
  const Vector3 off = p.offset(fast, Vector3::Zero(), kT);
  EXPECT_NEAR(off.norm(), 0.001, 1e-12);
  EXPECT_NEAR(off.normalized().dot(fast.normalized()), 1.0, 1e-12);
  // Non-finite motion estimates give no offset.
  EXPECT_EQ(p.offset(Vector3::Constant(NAN), Vector3::Zero(), kT), Vector3::Zero());
}

TEST(ReferencePredictor, TheHorizonSlewsToANewLatencyAndIsBounded) {
  LatencyCompensationConfig c = compensation(0.002);
  ReferencePredictor p(c, kT);
  EXPECT_TRUE(p.set_latency(0.006));
  for (int k = 0; k < 200; ++k) {
    p.offset(Vector3::Zero(), Vector3::Zero(), kT);
  }
  EXPECT_NEAR(p.horizon_s(), 0.002 + 200 * kT * ReferencePredictor::kHorizonSlewPerS, 1e-12);
  for (int k = 0; k < 400; ++k) {
    p.offset(Vector3::Zero(), Vector3::Zero(), kT);
  }
  EXPECT_NEAR(p.horizon_s(), 0.006, 1e-12);
  EXPECT_TRUE(p.set_latency(1.0));
  EXPECT_DOUBLE_EQ(p.target_s(), c.max_horizon_s);
  EXPECT_FALSE(p.set_latency(NAN));
  EXPECT_DOUBLE_EQ(p.target_s(), c.max_horizon_s);
}

TEST(ReferencePredictor, RefusesParametersItCannotWorkWith) {
  LatencyCompensationConfig c = compensation(0.03);
  c.max_horizon_s = 0.02;
  ASSERT_EQ(validate(c, kT).size(), 1U);
  EXPECT_EQ(validate(c, kT)[0].field, "latency_s");
  c = compensation(0.0);
  c.tracker_bandwidth_hz = 300.0;
  ASSERT_EQ(validate(c, kT).size(), 1U);
  EXPECT_EQ(validate(c, kT)[0].field, "tracker_bandwidth_hz");
  c.max_offset_m = 0.0;
  EXPECT_THROW(ReferencePredictor(c, kT), ParameterError);
  EXPECT_TRUE(validate(LatencyCompensationConfig{}, kT).empty());
}

// The paper's scenarios (no tremor, no filter) with the latency identified independently from an
// uncompensated run (least-squares delay of joint 0's plant position vs its command): the measured
// slave against the hand, from 0.1 s after engagement (past the 30 ms ramp-in).
TEST(LatencyCompensation, MeasuredSlaveMeetsTheHandOnThePaperScenarios) {
  std::printf(
      "| trajectory | k | feedback | max slave speed [mm/s] | identified latency [ms] | max "
      "measured vs hand off [mm] | on [mm] | rms off [mm] | rms on [mm] |\n"
      "|---|---|---|---|---|---|---|---|---|\n");
  for (const FeedbackSource fb : {FeedbackSource::kCommanded, FeedbackSource::kMeasured}) {
    for (const auto& traj : test::paper_trajectories()) {
      const test::HandRecording rec = test::as_recording(traj);
      for (const double k : {0.5, 1.0, 5.0}) {
        const test::HandLoopTrace off = test::run_hand_loop(test::paper_config(k, 0.0, fb), rec);
        const double latency = test::identified_plant_latency(off, rec.rate_hz);
        const test::HandLoopTrace on = test::run_hand_loop(test::paper_config(k, latency, fb), rec);
        const test::HandLoopFigures f_off = test::hand_loop_figures(off, rec.rate_hz, 100);
        const test::HandLoopFigures f_on = test::hand_loop_figures(on, rec.rate_hz, 100);
        const double speed = test::max_speed_mm_s(on);
        std::printf("| %s | %.1f | %s | %.1f | %.3f | %.4f | %.4f | %.4f | %.4f |\n",
                    traj.name.c_str(), k,
                    fb == FeedbackSource::kCommanded ? "commanded" : "measured", speed,
                    latency * 1e3, f_off.measured_max_mm, f_on.measured_max_mm,
                    f_off.measured_rms_mm, f_on.measured_rms_mm);
        // The plant: 1 cycle transport, 1 ms first-order lag, and the cycle the command waits.
        EXPECT_NEAR(latency, 0.0025, 0.0006) << traj.name;
        if (speed <= 100.0) {
          EXPECT_LE(f_on.measured_max_mm, 0.1) << traj.name << " k=" << k;
        }
        if (fb == FeedbackSource::kCommanded) {
          // Open towards the plant: the lag was the error, the compensation removes it (down to
          // the encoder's floor: 48 urad ~ 0.02 mm at the tip, about 0.012 mm rms).
          EXPECT_LE(f_on.measured_rms_mm, std::max(0.5 * f_off.measured_rms_mm, 0.015))
              << traj.name << " k=" << k;
        } else {
          // Closed through the plant, the PD already integrates the ramp lag away; the
          // compensation must not make it worse (the floor is the encoder: 48 urad ~ 0.02 mm).
          EXPECT_LE(f_on.measured_rms_mm, f_off.measured_rms_mm + 0.002) << traj.name;
        }
      }
    }
  }
}

// Engaging on a moving hand: the prediction ramps in, so the first commanded steps are no larger
// than the hand's own motion per cycle plus the ramp's share.
TEST(LatencyCompensation, EngagingOnAMovingHandDoesNotJump) {
  const test::HandRecording rec = test::as_recording(test::cone(0.030, 0.5, 0.0, 0.1, 0.3));
  const test::HandLoopTrace on =
      test::run_hand_loop(test::paper_config(1.0, 0.0025, FeedbackSource::kCommanded), rec);
  const test::HandLoopTrace off =
      test::run_hand_loop(test::paper_config(1.0, 0.0, FeedbackSource::kCommanded), rec);
  double max_on = 0.0;
  double max_off = 0.0;
  for (std::size_t s = 1; s < on.commanded.size(); ++s) {
    max_on = std::max(max_on, (on.commanded[s] - on.commanded[s - 1]).norm());
    max_off = std::max(max_off, (off.commanded[s] - off.commanded[s - 1]).norm());
  }
  // Hand speed 94 mm/s (94 um per cycle); the 0.24 mm offset ramped in over 30 ms adds at most
  // 1.5 * 0.24 / 30 = 12 um per cycle.
  EXPECT_LE(max_on, 1.15 * max_off);
  EXPECT_GT(max_on, max_off);  // it did predict
}

// The prediction leads the hand, but the predicted increment passes the workspace box like any
// other: a hand that runs into the wall at 94 mm/s with 5 ms of compensation (0.47 mm of lead)
// never takes the commanded tip past it (the wall's distance varied so it is met at speed).
TEST(LatencyCompensation, NeverCommandsPastTheWorkspace) {
  const test::HandRecording rec =
      test::as_recording(test::x_axis("x 30 mm 0.5 Hz", 0.030, 0.5, 2.0), 0.5);
  TeleopControllerConfig c = test::paper_config(1.0, 0.005, FeedbackSource::kCommanded);
  const Vector3 x0 =
      SerialChain(robots::puma560_like()).forward(test::puma_nominal()).translation();
  for (const double ahead : {0.005, 0.010, 0.020}) {
    c.slave.workspace.max_m = x0 + Vector3::Constant(ahead);
    const test::HandLoopTrace tr = test::run_hand_loop(c, rec, 500);
    const double wall = c.slave.workspace.max_m.x();
    double reached = -1.0;
    for (const Vector3& p : tr.commanded) {
      reached = std::max(reached, p.x());
    }
    // Within the first-order IK's linearisation error of one step (|dq|^2-sized: nanometres).
    std::printf("wall %.0f mm ahead: commanded tip %.3g m past it\n", ahead * 1e3, reached - wall);
    EXPECT_LE(reached, wall + 1e-9) << "wall " << ahead;
    EXPECT_GE(reached, wall - 1e-4) << "the hand reached the wall " << ahead;
  }
}

// With tremor: the prediction comes from the canceller's voluntary estimate, so compensating the
// latency passes no more tremor (<= +1 dB) while the measured slave gets closer to the hand.
TEST(LatencyCompensation, PassesNoMoreTremorWithTheCanceller) {
  std::printf(
      "| seed | compensation | tremor 8-12 Hz | lag [ms] | measured lag [ms] | commanded "
      "rms [mm] | measured rms [mm] |\n|---|---|---|---|---|---|---|\n");
  for (unsigned seed = 1; seed <= 2; ++seed) {
    test::TremorSpec spec;
    spec.seed = seed;
    const test::HandRecording rec = test::make_hand_recording(8.0, spec);
    TeleopControllerConfig c = test::paper_config(1.0, 0.0, FeedbackSource::kCommanded);
    c.filters.master.type = FilterKind::kTremorCanceller;
    const test::HandLoopTrace off = test::run_hand_loop(c, rec, 1000);
    c.mapping.latency_compensation.latency_s = test::identified_plant_latency(off, rec.rate_hz);
    const test::HandLoopTrace on = test::run_hand_loop(c, rec, 1000);
    const test::HandLoopFigures f_off = test::hand_loop_figures(off, rec.rate_hz, 1200);
    const test::HandLoopFigures f_on = test::hand_loop_figures(on, rec.rate_hz, 1200);
    for (const auto* f : {&f_off, &f_on}) {
      std::printf("| %u | %s | %.1f dB | %.2f | %.2f | %.4f | %.4f |\n", seed,
                  f == &f_off ? "off" : "on", f->attenuation_db, f->lag_ms, f->measured_lag_ms,
                  f->command_rms_mm, f->measured_rms_mm);
    }
    EXPECT_LE(f_on.attenuation_db, f_off.attenuation_db + 1.0);
    EXPECT_LE(f_on.attenuation_db, -20.0);
    EXPECT_LT(f_on.measured_rms_mm, f_off.measured_rms_mm);
    EXPECT_LE(std::abs(f_on.measured_lag_ms), 1.0);
  }
}

}  // namespace
}  // namespace teleop::control
