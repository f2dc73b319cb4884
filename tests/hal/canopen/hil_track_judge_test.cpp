// The HIL track judgement on made-up runs: a drive with a plant lag, a guest stall in the middle,
// a drive that really lags more, and a run so disturbed that little is left to judge.
#include "hil_track_judge.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace teleop::hil {
namespace {

constexpr int kCycles = 5000;
constexpr double kPeriodS = 0.001;

double target_at(int k, int j) {
  const double t = static_cast<double>(k) * kPeriodS;
  return (0.2 + 0.02 * j) * std::sin(2.0 * std::numbers::pi * (0.5 + 0.1 * j) * t);
}

/// A run whose drives answer with `lag` cycles of delay, 9 of 10 TPDOs on time.
std::vector<TrackCycle> run_with_lag(int lag) {
  std::vector<TrackCycle> run(kCycles);
  for (int k = 0; k < kCycles; ++k) {
    for (int j = 0; j < kTrackJoints; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      run[static_cast<std::size_t>(k)].target.at(jj) = target_at(k, j);
      run[static_cast<std::size_t>(k)].measured.at(jj) = target_at(std::max(0, k - lag), j);
      run[static_cast<std::size_t>(k)].fresh.at(jj) = (k + j) % 10 != 0;
    }
    run[static_cast<std::size_t>(k)].late_ns = 50'000;
  }
  return run;
}

/// A guest stall at `at`: the loop wakes 30 ms late, and for 12 cycles the emulator's answers
/// are those of a burst of queued SYNCs (positions 10 cycles older than the plant's lag).
void add_stall(std::vector<TrackCycle>& run, int at, int lag) {
  run[static_cast<std::size_t>(at)].late_ns = 30'000'000;
  for (int k = at; k < at + 12 && k < kCycles; ++k) {
    for (int j = 0; j < kTrackJoints; ++j) {
      run[static_cast<std::size_t>(k)].measured.at(static_cast<std::size_t>(j)) =
          target_at(k - lag - 10, j);
    }
  }
}

TrackLimits limits() {
  TrackLimits l;
  l.judge_from_cycle = 600;
  l.max_lag = 15;
  l.late_ns = 1'000'000;
  l.quiet_window = 15;
  return l;
}

TEST(HilTrackJudge, APlantLagIsFoundExactly) {
  const TrackVerdict v = judge_track(run_with_lag(5), limits());
  EXPECT_EQ(v.best_lag, 5);
  EXPECT_NEAR(v.residual, 0.0, 1e-12);
  EXPECT_EQ(v.disturbed_cycles, 0);
  // 5 cycles behind at up to 0.3 * 2 pi rad/s, judged against the previous target: 4 cycles.
  EXPECT_GT(v.worst_error, 0.004);
  EXPECT_LT(v.worst_error, 4 * kPeriodS * 0.3 * 2 * std::numbers::pi + 1e-9);
  EXPECT_EQ(v.fresh[0], kCycles - kCycles / 10);
}

TEST(HilTrackJudge, AGuestStallIsLeftOutAndCounted) {
  std::vector<TrackCycle> run = run_with_lag(5);
  add_stall(run, 2000, 5);
  add_stall(run, 3500, 5);
  const TrackVerdict v = judge_track(run, limits());
  EXPECT_EQ(v.best_lag, 5);
  EXPECT_NEAR(v.residual, 0.0, 1e-12);
  EXPECT_EQ(v.disturbed_cycles, 30);
  EXPECT_GT(v.worst_disturbed_error, 0.01);  // the stall's answers were off by 10 cycles
  // Without the quiet window (as the judgement was), the same run fails the residual bound of the
  // HIL test (3 mrad + 3 cycles at 1.9 rad/s = 8.7 mrad).
  TrackLimits no_window = limits();
  no_window.quiet_window = 0;
  const TrackVerdict old = judge_track(run, no_window);
  EXPECT_GT(old.residual, 0.0087);
}

TEST(HilTrackJudge, ADriveThatReallyLagsIsStillSeen) {
  std::vector<TrackCycle> run = run_with_lag(12);
  add_stall(run, 2500, 12);
  const TrackVerdict v = judge_track(run, limits());
  EXPECT_EQ(v.best_lag, 12);  // outside the plant's 2..8 cycles: the HIL check fails
}

TEST(HilTrackJudge, AStallEveryFewCyclesLeavesLittleToJudge) {
  std::vector<TrackCycle> run = run_with_lag(5);
  for (int k = 100; k < kCycles; k += 20) {
    add_stall(run, k, 5);
  }
  const TrackVerdict v = judge_track(run, limits());
  EXPECT_GT(v.disturbed_cycles, kCycles * 7 / 10);
  // Fewer than half of the cycles judged: the HIL check "judged in at least 50 %" fails.
  EXPECT_LT(2 * v.judged[0], kCycles);
}

TEST(HilTrackJudge, DisturbedWindowStartsAtTheLateWakeUp) {
  std::vector<TrackCycle> run = run_with_lag(5);
  run[100].late_ns = 2'000'000;
  const std::vector<bool> d = disturbed_cycles(run, limits());
  EXPECT_FALSE(d[99]);
  EXPECT_TRUE(d[100]);
  EXPECT_TRUE(d[114]);
  EXPECT_FALSE(d[115]);
}

}  // namespace
}  // namespace teleop::hil
