// Closed-loop reproduction of the paper's tracking claims in simulated time (1 kHz, Kp = 0.3,
// Kd = 0.001), slave = the PUMA-like arm through the servo plant model (1 cycle delay, 1 ms lag,
// 2^17 counts/rev). Prints every figure (collected in docs/performance.md).
#include "closed_loop.hpp"

#include <gtest/gtest.h>

#include <cstdio>

namespace teleop::control {
namespace {

TeleopControllerConfig paper_config(double k, bool with_pd) {
  TeleopControllerConfig c;
  c.mapping.kp = with_pd ? 0.3 : 0.0;
  c.mapping.kd = 0.001;
  c.mapping.k = Vector3::Constant(k);
  return c;
}

std::vector<test::MasterTrajectory> paper_trajectories() {
  return {test::x_axis("x slow (30 mm, 0.1 Hz)", 0.030, 0.1, 10.0),
          test::x_axis("x fast (30 mm, 1 Hz)", 0.030, 1.0, 3.0),
          test::cone(0.030, 0.5, 0.010, 0.1, 10.0)};
}

TEST(ClosedLoop, PaperTrackingClaims) {
  std::printf(
      "| trajectory | k | max slave speed [mm/s] | max command error [mm] | max measured "
      "error [mm] | RMS measured error [mm] | no-PD command drift [mm] | drift ratio |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& traj : paper_trajectories()) {
    for (const double k : {0.5, 1.0, 5.0}) {
      const test::RunResult pd = test::run_closed_loop(paper_config(k, true), traj);
      const test::RunResult open = test::run_closed_loop(paper_config(k, false), traj);
      const double ratio = open.max_command_error_m / pd.max_command_error_m;
      std::printf("| %s | %.1f | %.1f | %.6f | %.4f | %.4f | %.4f | %.0f |\n", traj.name.c_str(), k,
                  pd.max_slave_speed_mps * 1e3, pd.max_command_error_m * 1e3,
                  pd.max_measured_error_m * 1e3, pd.rms_measured_error_m * 1e3,
                  open.max_command_error_m * 1e3, ratio);
      EXPECT_FALSE(pd.any_non_finite);
      EXPECT_LE(pd.max_command_error_m, 1e-5) << traj.name << " k=" << k;
      if (pd.max_slave_speed_mps <= 0.100) {
        EXPECT_LT(pd.max_measured_error_m, 4e-4) << traj.name << " k=" << k;
      }
      EXPECT_GE(ratio, 10.0) << traj.name << " k=" << k;
      EXPECT_LE(pd.max_orientation_error_rad, 1e-6) << traj.name << " k=" << k;
    }
  }
}

TEST(ClosedLoop, MeasuredFeedbackIsStableThroughTheServoDelay) {
  // The same runs with Xs = FK(measured joints): the PD loop now contains the plant's delay and
  // lag; it must stay stable (bounded error) and is reported for comparison.
  std::printf(
      "| trajectory (measured feedback) | k | max command error [mm] | max measured error "
      "[mm] | RMS measured error [mm] |\n|---|---|---|---|---|\n");
  for (const auto& traj : paper_trajectories()) {
    for (const double k : {0.5, 1.0, 5.0}) {
      TeleopControllerConfig c = paper_config(k, true);
      c.slave.feedback = FeedbackSource::kMeasured;
      const test::RunResult r = test::run_closed_loop(c, traj);
      std::printf("| %s | %.1f | %.4f | %.4f | %.4f |\n", traj.name.c_str(), k,
                  r.max_command_error_m * 1e3, r.max_measured_error_m * 1e3,
                  r.rms_measured_error_m * 1e3);
      EXPECT_FALSE(r.any_non_finite);
      // Bounded: the measured error stays within 4 cycles of motion at the peak slave speed.
      EXPECT_LT(r.max_measured_error_m, 0.004 * r.max_slave_speed_mps + 1e-4) << traj.name;
    }
  }
}

TEST(ClosedLoop, WithThePapersMovingAverageOnTheMaster) {
  // Master filter = moving average n = 15 (eq. 10). The command tracks the filtered master
  // (reference = window mean computed independently); against the raw master the filter's 7 ms
  // delay shows.
  std::printf(
      "| trajectory (master MA n=15) | k | max command error vs filtered master [mm] | "
      "max command error vs raw master [mm] | max measured error vs raw master [mm] "
      "|\n|---|---|---|---|---|\n");
  for (const auto& traj : paper_trajectories()) {
    for (const double k : {0.5, 1.0, 5.0}) {
      TeleopControllerConfig c = paper_config(k, true);
      c.filters.master.type = FilterKind::kMovingAverage;
      c.filters.master.order = 15;
      const test::RunResult filtered =
          test::run_closed_loop(c, traj, test::puma_nominal(), 0.001, 15);
      const test::RunResult raw = test::run_closed_loop(c, traj);
      std::printf("| %s | %.1f | %.6f | %.4f | %.4f |\n", traj.name.c_str(), k,
                  filtered.max_command_error_m * 1e3, raw.max_command_error_m * 1e3,
                  raw.max_measured_error_m * 1e3);
      EXPECT_LE(filtered.max_command_error_m, 1e-5) << traj.name << " k=" << k;
      // The delay against the raw master is about 7 ms of motion.
      EXPECT_LE(raw.max_command_error_m, 0.0075 * raw.max_slave_speed_mps + 1e-5);
    }
  }
}

}  // namespace
}  // namespace teleop::control
