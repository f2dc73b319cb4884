// Clutch / increment control: no jump at engagement, exact hold while disengaged, repeated
// strokes reach a target beyond the master workspace, and set_scale() re-anchors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "servo_rig.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 0.001;
const double kCount = 2.0 * std::numbers::pi / std::pow(2.0, 17);  // one encoder count [rad]

using Rig = test::ServoRig;  // the controller and the paper's servo plant

/// Smooth 0 -> 1 ramp over [0, 1].
double smooth(double s) {
  return s <= 0.0 ? 0.0 : s >= 1.0 ? 1.0 : 0.5 - 0.5 * std::cos(std::numbers::pi * s);
}

void strokes(FeedbackSource feedback) {
  TeleopControllerConfig config;
  config.slave.feedback = feedback;
  Rig rig(config);
  const Vector3 start(0.0, 0.0, 0.1);
  const double stroke = 0.020;  // master workspace used: 20 mm along x
  const int strokes = 4;        // target 60 mm = 3x the master workspace, reached with 4 strokes
  const int half = 500;         // 0.5 s per half stroke
  const Vector3 tip0 = rig.chain.forward(rig.q_meas).translation();
  double max_engage_jump = 0.0;
  double max_hold_change = 0.0;
  JointVector previous = rig.controller.command();
  for (int s = 0; s < strokes; ++s) {
    // Engaged: master moves +20 mm.
    for (int c = 0; c <= half; ++c) {
      const Vector3 m = start + Vector3(stroke * smooth(c / double(half)), 0.0, 0.0);
      const StepOutput out = rig.step(m, true);
      if (out.flags.anchored) {
        max_engage_jump =
            std::max(max_engage_jump, (out.joint_command - previous).cwiseAbs().maxCoeff());
      }
      previous = out.joint_command;
    }
    // Disengaged: master returns; the command must not change at all.
    const JointVector held = rig.controller.command();
    for (int c = 0; c <= half; ++c) {
      const Vector3 m = start + Vector3(stroke * (1.0 - smooth(c / double(half))),
                                        0.002 * std::sin(c * 0.01), 0.0);
      const StepOutput out = rig.step(m, false);
      EXPECT_TRUE(out.flags.held);
      max_hold_change = std::max(max_hold_change, (out.joint_command - held).cwiseAbs().maxCoeff());
      previous = out.joint_command;
    }
  }
  // Settle the plant, then measure how far the slave went.
  for (int c = 0; c < 100; ++c) {
    rig.step(start, false);
  }
  const Vector3 cmd_tip = rig.chain.forward(rig.controller.command()).translation();
  const Vector3 meas_tip = rig.chain.forward(rig.q_meas).translation();
  const double travelled = cmd_tip.x() - tip0.x();
  std::printf(
      "clutch (%s feedback): %d strokes of %.0f mm -> slave moved %.4f mm in x (target "
      "%.0f mm = 3x the master stroke reached: %s), off-axis %.2e mm; measured %.4f mm; "
      "max jump at engagement %.3e rad (1 count = %.3e rad); max change while held %.1e\n",
      feedback == FeedbackSource::kCommanded ? "commanded" : "measured", strokes, stroke * 1e3,
      travelled * 1e3, 3 * stroke * 1e3, travelled >= 3 * stroke ? "yes" : "no",
      (cmd_tip - tip0).tail<2>().norm() * 1e3, (meas_tip.x() - tip0.x()) * 1e3, max_engage_jump,
      kCount, max_hold_change);
  EXPECT_LE(max_engage_jump, kCount);
  EXPECT_EQ(max_hold_change, 0.0);
  EXPECT_GE(travelled, 3.0 * stroke);
  if (feedback == FeedbackSource::kCommanded) {
    EXPECT_NEAR(travelled, strokes * stroke, 1e-8);
    EXPECT_LE((cmd_tip - tip0).tail<2>().norm(), 1e-8);
  } else {
    // With measured feedback each stroke ends a servo lag short (the slave is re-anchored where it
    // is, not where it was commanded); the loss per stroke is the residual at disengagement.
    EXPECT_NEAR(travelled, strokes * stroke, 1e-4);
  }
}

TEST(Clutch, StrokesReachThreeTimesTheMasterWorkspaceCommandedFeedback) {
  strokes(FeedbackSource::kCommanded);
}

TEST(Clutch, StrokesReachThreeTimesTheMasterWorkspaceMeasuredFeedback) {
  strokes(FeedbackSource::kMeasured);
}

TEST(Clutch, EngagingWhileMasterIsMovingFastDoesNotJump) {
  Rig rig(TeleopControllerConfig{});
  // Master oscillates 30 mm at 2 Hz; clutch toggles every 137 ms.
  JointVector previous = rig.controller.command();
  double max_jump_at_engage = 0.0;
  for (int c = 0; c < 3000; ++c) {
    const double t = c * kDt;
    const Vector3 m(0.03 * std::sin(4.0 * std::numbers::pi * t), 0.0, 0.0);
    const bool engaged = (c / 137) % 2 == 1;
    const StepOutput out = rig.step(m, engaged);
    if (out.flags.anchored) {
      max_jump_at_engage =
          std::max(max_jump_at_engage, (out.joint_command - previous).cwiseAbs().maxCoeff());
    }
    previous = out.joint_command;
  }
  EXPECT_LE(max_jump_at_engage, kCount);
}

TEST(Clutch, SetScaleReAnchorsWithoutJumpAndScalesFurtherMotion) {
  Rig rig(TeleopControllerConfig{});
  Vector3 m(0.0, 0.0, 0.0);
  for (int c = 0; c <= 500; ++c) {
    m.x() = 0.01 * smooth(c / 500.0);
    rig.step(m, true);
  }
  const Vector3 tip_before = rig.chain.forward(rig.controller.command()).translation();
  ASSERT_TRUE(rig.controller.set_scale(5.0));
  EXPECT_FALSE(rig.controller.set_scale(0.0));
  EXPECT_FALSE(rig.controller.set_scale(Vector3(1.0, std::nan(""), 1.0)));
  const StepOutput first = rig.step(m, true);
  EXPECT_TRUE(first.flags.anchored);
  EXPECT_LE(first.increment.cwiseAbs().maxCoeff(), kCount);
  for (int c = 0; c <= 500; ++c) {
    rig.step(m + Vector3(0.0, 0.01 * smooth(c / 500.0), 0.0), true);
  }
  const Vector3 tip_after = rig.chain.forward(rig.controller.command()).translation();
  // 10 mm of master motion in y at k = 5 moves the slave 2 mm; x stays.
  EXPECT_NEAR(tip_after.y() - tip_before.y(), 0.002, 1e-8);
  EXPECT_NEAR(tip_after.x() - tip_before.x(), 0.0, 1e-8);
}

}  // namespace
}  // namespace teleop::control
