// The fixtures in the closed loop (controller + servo plant, simulated time): constrain keeps the
// tip on the line, the depth stop is never passed whatever the hand, the clutch and the scale
// do, guide scales the off-axis motion, the tool is aligned without a jump (docs/fixtures.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "servo_rig.hpp"
#include "teleop/control/haptic_renderer.hpp"

namespace teleop::control {
namespace {

constexpr double kPi = std::numbers::pi;

/// An insertion axis from the start tip, 40 mm long, pointing down and sideways.
FixtureConfig insertion(const Vector3& entry, AxisMode mode, double margin_m = 0.0) {
  FixtureConfig f;
  f.axis.mode = mode;
  f.axis.entry_m = entry;
  f.axis.target_m = entry + 0.040 * Vector3(0.3, -0.2, -1.0).normalized();
  f.axis.depth_margin_m = margin_m;
  return f;
}

struct LineFigures {
  double cmd_max_m{0.0};   ///< commanded tip's largest distance from the line
  double meas_max_m{0.0};  ///< measured tip's
  double align_end_rad{0.0};
  double max_cmd_step_m{0.0};  ///< largest commanded tip move in one cycle
};

LineFigures wander_off_the_line(bool align) {
  TeleopControllerConfig c;
  test::ServoRig probe(c);
  const Vector3 e = probe.start_tip();
  c.fixtures = insertion(e, AxisMode::kConstrain);
  c.fixtures.axis.align_tool = align;
  test::ServoRig rig(c);
  const Vector3 u = (c.fixtures.axis.target_m - e).normalized();
  const Vector3 n1 = u.unitOrthogonal();
  const Vector3 n2 = u.cross(n1);
  const Vector3 m0(0.0, 0.0, 0.1);
  LineFigures f;
  Vector3 prev = e;
  const auto dist = [&](const Vector3& p) { return (p - e - u.dot(p - e) * u).norm(); };
  for (int s = 0; s < 6000; ++s) {
    const double t = s * rig.dt_s;
    // Along the axis 0..30 mm; off it +-20 mm at up to 200 mm/s (0.02 * 2 pi * 1.59 Hz).
    const double along = 0.015 * (1.0 - std::cos(2.0 * kPi * 0.4 * t));
    const Vector3 off = 0.02 * std::sin(2.0 * kPi * 1.59 * t) * n1 +
                        0.02 * std::sin(2.0 * kPi * 1.1 * t + 0.5) * n2;
    const StepOutput out = rig.step(m0 + along * u + off, true);
    const Vector3 p = out.commanded_pose.position;
    f.cmd_max_m = std::max(f.cmd_max_m, dist(p));
    f.meas_max_m = std::max(f.meas_max_m, dist(rig.measured_tip()));
    f.max_cmd_step_m = std::max(f.max_cmd_step_m, (p - prev).norm());
    prev = p;
    const Matrix3 r = out.commanded_pose.orientation.toRotationMatrix();
    f.align_end_rad = std::acos(std::clamp(r.col(2).dot(u), -1.0, 1.0));
  }
  return f;
}

TEST(FixtureLoop, ConstrainKeepsTheTipOnTheLineWhileTheHandWanders) {
  for (const bool align : {false, true}) {
    const LineFigures f = wander_off_the_line(align);
    std::printf(
        "constrain (align %d): commanded max %.4f mm, measured max %.4f mm off the line, "
        "tool %.5f rad off the axis at the end, largest step %.3f mm\n",
        align ? 1 : 0, f.cmd_max_m * 1e3, f.meas_max_m * 1e3, f.align_end_rad,
        f.max_cmd_step_m * 1e3);
    EXPECT_LE(f.cmd_max_m, 0.05e-3);
    EXPECT_LE(f.meas_max_m, 0.1e-3);
    if (align) {
      EXPECT_LT(f.align_end_rad, 1e-3);  // aligned (slewed at 0.5 rad/s: well within 6 s)
    }
    EXPECT_LT(f.max_cmd_step_m, 0.25e-3);  // 0.25 m/s at most: no jump at engagement
  }
}

struct StopFigures {
  double cmd_past_m{-1.0};
  double meas_past_m{-1.0};
  int guarded{0};
  int at_stop{0};
};

StopFigures random_strokes(AxisMode mode, FeedbackSource feedback, unsigned seed) {
  TeleopControllerConfig c;
  c.slave.feedback = feedback;
  test::ServoRig probe(c);
  const Vector3 e = probe.start_tip();
  c.fixtures = insertion(e, mode, 0.005);
  test::ServoRig rig(c);
  const Vector3 u = (c.fixtures.axis.target_m - e).normalized();
  const double stop = 0.035;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  std::uniform_real_distribution<double> freq(0.2, 3.0);
  Vector3 amp[3];
  double hz[3];
  for (int i = 0; i < 3; ++i) {
    amp[i] = 0.02 * Vector3(uni(rng), uni(rng), uni(rng));
    hz[i] = freq(rng);
  }
  Vector3 jump = Vector3::Zero();
  StopFigures f;
  bool engaged = true;
  const Vector3 m0(0.0, 0.0, 0.1);
  for (int s = 0; s < 20000; ++s) {
    const double t = s * rig.dt_s;
    if (s % 997 == 500) {  // a jump just under the 10 mm threshold, mostly down the axis
      jump += 0.0095 * (0.8 * u + 0.2 * Vector3(uni(rng), uni(rng), uni(rng))).normalized();
    }
    if (s % 1500 == 1200) {
      engaged = false;  // clutch out for 0.2 s while the hand goes back up: the next stroke
    }                   // starts deeper
    if (s % 1500 == 1400) {
      engaged = true;
    }
    if (s % 2500 == 0) {
      (void)rig.controller.set_scale(std::pow(2.0, uni(rng) * 1.5));  // k 0.35..2.8
    }
    Vector3 m = m0 + jump + 0.01 * t * u;  // a slow push down the axis: the stop is pressed on
    for (int i = 0; i < 3; ++i) {
      m += amp[i] * std::sin(2.0 * kPi * hz[i] * t);
    }
    if (!engaged) {
      jump -= 0.05 * rig.dt_s * u;
    }
    const StepOutput out = rig.step(m, engaged);
    const double dc = u.dot(out.commanded_pose.position - e) - stop;
    f.cmd_past_m = std::max(f.cmd_past_m, dc);
    f.meas_past_m = std::max(f.meas_past_m, u.dot(rig.measured_tip() - e) - stop);
    f.guarded += out.flags.fixture_guarded ? 1 : 0;
    f.at_stop += dc > -1e-4 ? 1 : 0;
  }
  return f;
}

TEST(FixtureLoop, TheDepthStopIsNeverPassed) {
  for (const AxisMode mode : {AxisMode::kGuide, AxisMode::kConstrain}) {
    for (const FeedbackSource fb : {FeedbackSource::kCommanded, FeedbackSource::kMeasured}) {
      for (unsigned seed = 1; seed <= 3; ++seed) {
        const StopFigures f = random_strokes(mode, fb, seed);
        std::printf(
            "depth stop (%s, %s feedback, seed %u): commanded %+.4f mm, measured "
            "%+.4f mm past; %d cycles at the stop, guard acted in %d\n",
            mode == AxisMode::kGuide ? "guide" : "constrain",
            fb == FeedbackSource::kCommanded ? "commanded" : "measured", seed, f.cmd_past_m * 1e3,
            f.meas_past_m * 1e3, f.at_stop, f.guarded);
        EXPECT_LE(f.cmd_past_m, 0.01e-3);
        EXPECT_LE(f.meas_past_m, 0.05e-3);
        EXPECT_GT(f.at_stop, 1000);  // the scenario does press on the stop
      }
    }
  }
}

TEST(FixtureLoop, GuideScalesTheOffAxisMotionByItsFactor) {
  for (const double g : {0.0, 0.2, 0.5, 1.0}) {
    TeleopControllerConfig c;
    test::ServoRig probe(c);
    const Vector3 e = probe.start_tip();
    c.fixtures = insertion(e, AxisMode::kGuide);
    c.fixtures.axis.guide_factor = g;
    c.fixtures.axis.depth_stop = false;
    test::ServoRig rig(c);
    const Vector3 u = (c.fixtures.axis.target_m - e).normalized();
    const Vector3 n = u.unitOrthogonal();
    const Vector3 m0(0.0, 0.0, 0.1);
    double worst = 0.0;
    double worst_force = 0.0;  // |F| against K ((1 - g) |off| - deadband), within the clamp
    HapticConfig hc;
    hc.enabled = true;
    hc.ramp_in_s = 0.0;
    hc.rate_n_per_s = 1e6;  // the law itself, not the limits (tested in haptic_renderer_test)
    hc.passivity = false;
    HapticRenderer renderer(hc, HapticDeviceLimits{});
    for (int s = 0; s < 3000; ++s) {
      const double t = s * rig.dt_s;
      const double hand_off = 0.01 * std::sin(2.0 * kPi * 0.5 * t);
      const StepOutput out =
          rig.step(m0 + 0.005 * std::sin(2.0 * kPi * 0.3 * t) * u + hand_off * n, true);
      const Vector3 d = out.commanded_pose.position - e;
      const Vector3 off = d - u.dot(d) * u;
      worst = std::max(worst, (off - g * hand_off * n).norm());  // k = 1: slave = g * hand
      // The force: the deviation the fixture took out, (1 - g) of the hand's off-axis motion.
      HapticInput hin;
      hin.active = true;
      hin.deviation_m = out.predicted_reference_position - out.commanded_pose.position;
      hin.hand_position_m = out.master_filtered;
      const double f = renderer.step(hin).force_n.norm();
      const double expect = std::min(
          hc.max_force_n,
          hc.stiffness_n_per_m * std::max(0.0, (1.0 - g) * std::abs(hand_off) - hc.deadband_m));
      if (s > 0) {
        worst_force = std::max(worst_force, std::abs(f - expect));
      }
    }
    std::printf(
        "guide %.1f: off-axis motion within %.5f mm of factor x hand; force within %.4f N "
        "of K ((1 - g) |off| - deadband)\n",
        g, worst * 1e3, worst_force);
    EXPECT_LT(worst, 0.01e-3);
    // Within the damping term: B times the deviation's largest rate, (1 - g) 10 mm * pi [1/s].
    EXPECT_LT(worst_force, hc.damping_n_s_per_m * (1.0 - g) * 0.01 * kPi + 1e-4);
  }
}

TEST(FixtureLoop, AForbiddenSphereIsNotEnteredAndTheTipSlidesOnIt) {
  TeleopControllerConfig c;
  test::ServoRig probe(c);
  const Vector3 p0 = probe.start_tip();
  c.fixtures.region_count = 1;
  c.fixtures.regions[0] = {RegionShape::kSphere, p0 + Vector3(0.03, 0.0, 0.0), Vector3::Zero(),
                           0.015, false};
  test::ServoRig rig(c);
  double deepest = -1.0;
  double slid = 0.0;
  const Vector3 m0(0.0, 0.0, 0.1);
  for (int s = 0; s < 4000; ++s) {
    const double t = s * rig.dt_s;
    // Straight into the sphere (30 mm, its surface at 15 mm), then sideways across it.
    const Vector3 m = m0 + Vector3(std::min(0.03, 0.05 * t), 0.02 * std::sin(kPi * 0.5 * t), 0.0);
    const StepOutput out = rig.step(m, true);
    const double inside = 0.015 - (out.commanded_pose.position - c.fixtures.regions[0].a).norm();
    deepest = std::max(deepest, inside);
    slid = std::max(slid, std::abs(out.commanded_pose.position.y() - p0.y()));
  }
  std::printf("sphere: deepest %.5f mm inside, slid %.1f mm sideways\n", deepest * 1e3, slid * 1e3);
  EXPECT_LE(deepest, 1e-6 + 1e-9);
  EXPECT_GT(slid, 0.010);
}

TEST(FixtureLoop, ARegionAcrossTheConstrainLineStopsTheTipAtItsNearSurface) {
  // A sphere centred on the line 15 mm deep, radius 5 mm, and the hand pushing to 30 mm: the
  // sphere is an obstacle on the path, the reference stops where the line enters it (10 mm), also
  // once the hand is beyond the sphere (a free point past it is not reachable along the line).
  TeleopControllerConfig c;
  test::ServoRig probe(c);
  const Vector3 e = probe.start_tip();
  c.fixtures = insertion(e, AxisMode::kConstrain);
  c.fixtures.axis.align_tool = false;
  const Vector3 u = (c.fixtures.axis.target_m - e).normalized();
  c.fixtures.region_count = 1;
  c.fixtures.regions[0] = {RegionShape::kSphere, e + 0.015 * u, Vector3::Zero(), 0.005, false};
  test::ServoRig rig(c);
  const Vector3 m0(0.0, 0.0, 0.1);
  double deepest = -1.0;  // inside the sphere [m]
  double furthest = 0.0;  // depth along the axis [m]
  double off_line = 0.0;
  int guarded = 0;
  for (int s = 0; s < 3000; ++s) {
    const double t = s * rig.dt_s;
    const StepOutput out = rig.step(m0 + std::min(0.03, 0.02 * t) * u, true);  // to 30 mm
    const Vector3 d = out.commanded_pose.position - e;
    deepest = std::max(deepest, 0.005 - (d - 0.015 * u).norm());
    furthest = std::max(furthest, u.dot(d));
    off_line = std::max(off_line, (d - u.dot(d) * u).norm());
    guarded += out.flags.fixture_guarded ? 1 : 0;
  }
  std::printf(
      "region across the line: deepest %.5f mm inside, furthest %.4f mm deep (the near "
      "surface at 10 mm), %.5f mm off the line, guard acted in %d cycles\n",
      deepest * 1e3, furthest * 1e3, off_line * 1e3, guarded);
  EXPECT_LE(deepest, c.fixtures.tolerance_m + 1e-9);
  EXPECT_LE(furthest, 0.010 + 1e-5);
  EXPECT_GE(furthest, 0.010 - 1e-4);  // it does reach the surface
  EXPECT_LE(off_line, 0.05e-3);
  EXPECT_LT(guarded, 10);  // the reference is consistent with the region: the guard rarely acts
}

}  // namespace
}  // namespace teleop::control
