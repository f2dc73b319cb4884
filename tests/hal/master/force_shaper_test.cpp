// ForceShaper: the device-side force path of the haptic master (clamp, rate limit, stale command,
// force-fault latch), tick by tick against hand-computed values.
#include "teleop/hal/master/force_shaper.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

using teleop::hal::ForceLimits;
using teleop::hal::ForceShaper;
using teleop::hal::TimeNs;
using teleop::hal::Vec3Array;

constexpr TimeNs kMs = 1'000'000;
constexpr double kDt = 1e-3;

double norm(const Vec3Array& f) {
  return std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
}

TEST(ForceShaper, RisesAtTheRateLimitUpToTheClamp) {
  ForceShaper s(ForceLimits{0.88, 20.0, 0.01});
  Vec3Array out{};
  for (int k = 1; k <= 60; ++k) {
    const TimeNs now = k * kMs;
    out = s.next({0.0, 3.0, 4.0}, now, now, kDt);  // 5 N, fresh every tick
    const double expect = std::min(0.02 * k, 0.88);
    EXPECT_NEAR(norm(out), expect, 1e-12) << k;
    EXPECT_NEAR(out[2] / out[1], 4.0 / 3.0, 1e-12) << k;  // direction kept
  }
  EXPECT_NEAR(norm(out), 0.88, 1e-12);
}

TEST(ForceShaper, FallsToZeroAtOnceAndOnStaleOrInvalidCommands) {
  ForceShaper s(ForceLimits{1.0, 1000.0, 0.01});
  Vec3Array out = s.next({0.5, 0.0, 0.0}, 0, 0, kDt);
  EXPECT_NEAR(out[0], 0.5, 1e-12);
  out = s.next({0.0, 0.0, 0.0}, kMs, kMs, kDt);  // the control asks for zero: no ramp down
  EXPECT_EQ(norm(out), 0.0);
  s.next({0.5, 0.0, 0.0}, 2 * kMs, 2 * kMs, kDt);
  out = s.next({0.5, 0.0, 0.0}, 2 * kMs, 12 * kMs, kDt);  // 10 ms old: still valid
  EXPECT_NEAR(out[0], 0.5, 1e-12);
  out = s.next({0.5, 0.0, 0.0}, 2 * kMs, 12 * kMs + 1, kDt);  // older: zero
  EXPECT_EQ(norm(out), 0.0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out = s.next({nan, 0.0, 0.0}, 13 * kMs, 13 * kMs, kDt);
  EXPECT_EQ(norm(out), 0.0);
  // A rise after zero is rate-limited again (1000 N/s: 1 N per tick, clamp 1 N).
  out = s.next({0.0, 0.0, 0.8}, 14 * kMs, 14 * kMs, kDt);
  EXPECT_NEAR(out[2], 0.8, 1e-12);
}

TEST(ForceShaper, ADirectionChangeIsRateLimitedAShrinkIsNot) {
  ForceShaper s(ForceLimits{1.0, 100.0, 0.01});  // 0.1 N per tick
  Vec3Array out{};
  for (int k = 0; k < 10; ++k) {
    out = s.next({0.8, 0.0, 0.0}, k * kMs, k * kMs, kDt);
  }
  EXPECT_NEAR(out[0], 0.8, 1e-12);
  out = s.next({0.0, 0.8, 0.0}, 10 * kMs, 10 * kMs, kDt);  // 90 degrees: a 1.13 N step
  EXPECT_NEAR(std::hypot(out[0] - 0.8, out[1]), 0.1, 1e-12);
  out = s.next({0.0, 0.2, 0.0}, 11 * kMs, 11 * kMs, kDt);  // not collinear: still limited
  EXPECT_LT(std::hypot(out[0], out[1] - 0.2), 1.0);
  ForceShaper t(ForceLimits{1.0, 100.0, 0.01});
  for (int k = 0; k < 10; ++k) {
    out = t.next({0.8, 0.0, 0.0}, k * kMs, k * kMs, kDt);
  }
  out = t.next({0.2, 0.0, 0.0}, 10 * kMs, 10 * kMs, kDt);  // same direction, smaller: at once
  EXPECT_NEAR(out[0], 0.2, 1e-12);
  // A reversal through zero (0.2 N -> -0.15 N) is a rise the other way: limited to 0.1 N.
  out = t.next({-0.15, 0.0, 0.0}, 11 * kMs, 11 * kMs, kDt);
  EXPECT_NEAR(out[0], 0.1, 1e-12);
}

TEST(ForceShaper, AFaultLatchesUntilCleared) {
  ForceShaper s(ForceLimits{1.0, 1000.0, 0.01});
  s.next({0.5, 0.0, 0.0}, 0, 0, kDt);
  s.latch_fault();
  EXPECT_TRUE(s.faulted());
  for (int k = 1; k < 5; ++k) {
    EXPECT_EQ(norm(s.next({0.5, 0.0, 0.0}, k * kMs, k * kMs, kDt)), 0.0);
  }
  s.clear_fault();
  EXPECT_NEAR(s.next({0.5, 0.0, 0.0}, 5 * kMs, 5 * kMs, kDt)[0], 0.5, 1e-12);
}

TEST(ForceShaper, UnusableLimitsFallBackToTheDefaults) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const ForceShaper s(ForceLimits{nan, -1.0, 0.0});
  const ForceLimits d{};
  EXPECT_EQ(s.limits().max_force_n, d.max_force_n);
  EXPECT_EQ(s.limits().rate_n_per_s, d.rate_n_per_s);
  EXPECT_EQ(s.limits().stale_s, d.stale_s);
}

}  // namespace
