// The force renderer against a hand-arm holding the stylus (hand_arm_model.hpp), simulated at
// 10 kHz with the force a zero-order hold of the 1 kHz renderer and the position read through the
// Omni's encoder resolution. First a plain wall (deviation = penetration of a plane), then the
// whole loop: the hand drives the TeleopController with a constrained insertion axis and a
// depth stop, and the deviation is the demanded reference minus the commanded tip, mapped back
// to the master. The hand pushes 5 mm past the wall / stop, slides, and holds to 10 s.
//
// Criteria over the last 5 s (the hand's intent is still there): the rendered force's content
// above 20 Hz below 5 mN rms. A sustained toggle between two encoder counts is a square wave of
// +-K q / 2, rms K q / 2 = 8.3 mN at the default K = 300 N/m (28 mN at 1020 N/m): the bound is
// below the smallest sustained oscillation the encoder can produce, and 0.6 % of the continuous
// rating. The hand at rest: speed rms over the last second below 1 mm/s. The passivity
// observer's energy never below -tolerance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <numbers>
#include <vector>

#include "hand_arm_model.hpp"
#include "servo_rig.hpp"
#include "teleop/control/haptic_renderer.hpp"

namespace teleop::control {
namespace {

constexpr double kDt = 0.001;          // renderer period [s]
constexpr int kSubsteps = 10;          // 10 kHz hand
constexpr int kSteps = 10000;          // 10 s
constexpr int kTail = 5000;            // the last 5 s
constexpr double kPushM = 5e-3;        // the intent goes this far past the wall / stop [m]
constexpr double kForceBoundN = 5e-3;  // content above 20 Hz, rms [N]
constexpr double kRestBoundMS = 1e-3;  // hand speed rms over the last second [m/s]

/// rms of the content of `x` (one value per kDt, mean removed) above `f_hz` [unit of x]: the
/// one-sided DFT power of the bins above f_hz (Parseval).
double rms_above(const std::vector<double>& x, double f_hz) {
  const std::size_t n = x.size();
  double mean = 0.0;
  for (const double v : x) {
    mean += v;
  }
  mean /= static_cast<double>(n);
  std::vector<double> c(n);
  std::vector<double> s(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
    c[i] = std::cos(a);
    s[i] = std::sin(a);
  }
  double power = 0.0;
  const auto first = static_cast<std::size_t>(std::floor(f_hz * static_cast<double>(n) * kDt)) + 1;
  for (std::size_t k = first; k <= n / 2; ++k) {
    double re = 0.0;
    double im = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t j = (k * i) % n;
      re += (x[i] - mean) * c[j];
      im -= (x[i] - mean) * s[j];
    }
    power += (k == n / 2 ? 1.0 : 2.0) * (re * re + im * im) / static_cast<double>(n * n);
  }
  return std::sqrt(power);
}

/// What a run measured.
struct Figures {
  std::vector<Vector3> force;  ///< rendered force, every period [N]
  double min_energy_j{0.0};
  double max_damping{0.0};
  double speed_rms_last_s{0.0};  ///< hand speed over the last second [m/s]
  Vector3 hand_end{Vector3::Zero()};
  /// Full loop: the commanded tip's largest depth past the stop [m] (< 0: short of it).
  double max_stop_excess_m{-1.0};

  /// rms above 20 Hz of the force vector over the last 5 s [N].
  [[nodiscard]] double force_rms_above_20hz() const {
    double p = 0.0;
    for (int axis = 0; axis < 3; ++axis) {
      std::vector<double> x;
      x.reserve(kTail);
      for (std::size_t i = force.size() - kTail; i < force.size(); ++i) {
        x.push_back(force[i][axis]);
      }
      const double r = rms_above(x, 20.0);
      p += r * r;
    }
    return std::sqrt(p);
  }
};

/// The hand, the renderer and the hold: one 1 kHz period of either loop. `deviation(read)`
/// gives the renderer's deviation from the encoder reading; `intent(t, x, v)` the hand's.
template <typename Deviation, typename Intent>
Figures run_loop(const test::HandArmParams& hand_params, const HapticConfig& haptics,
                 const Vector3& start, Deviation deviation, Intent intent) {
  HapticConfig hc = haptics;
  hc.enabled = true;
  HapticRenderer renderer(hc, {});
  test::HandArmModel hand(hand_params, start);
  Figures f;
  f.force.reserve(kSteps);
  double v2 = 0.0;
  for (int n = 0; n < kSteps; ++n) {
    HapticInput in;
    in.hand_position_m = test::quantised(hand.position());
    in.deviation_m = deviation(in.hand_position_m);
    in.active = true;
    in.dt_s = kDt;
    const HapticOutput o = renderer.step(in);
    f.force.push_back(o.force_n);
    f.min_energy_j = std::min(f.min_energy_j, o.energy_j);
    f.max_damping = std::max(f.max_damping, o.passivity_damping);
    for (int k = 0; k < kSubsteps; ++k) {
      Vector3 x;
      Vector3 v;
      intent((n + static_cast<double>(k) / kSubsteps) * kDt, x, v);
      hand.step(kDt / kSubsteps, x, v, o.force_n);
      if (n >= kSteps - 1000) {
        v2 += hand.velocity().squaredNorm();
      }
    }
  }
  f.speed_rms_last_s = std::sqrt(v2 / (1000.0 * kSubsteps));
  f.hand_end = hand.position();
  return f;
}

/// The plain wall: z = 0, forbidden z > 0 (deviation = the reading's penetration, `lag_steps`
/// periods late). Intent: from 2 mm outside at rest, 0.5..1.5 s to `push_m` past the wall,
/// 2.5..4.5 s 30 mm along x, then hold.
Figures run_wall(const test::HandArmParams& h, const HapticConfig& hc, double push_m = kPushM,
                 int lag_steps = 0) {
  const Vector3 start(0.0, 0.0, -2e-3);
  std::deque<double> z(static_cast<std::size_t>(lag_steps) + 1, start.z());
  const auto deviation = [&z](const Vector3& read) {
    z.push_back(read.z());
    z.pop_front();
    return Vector3(0.0, 0.0, std::max(0.0, z.front()));
  };
  const auto intent = [&](double t, Vector3& x, Vector3& v) {
    const double dz = push_m - start.z();
    x = Vector3(0.03 * test::blend(t, 2.5, 4.5), 0.0, start.z() + dz * test::blend(t, 0.5, 1.5));
    v = Vector3(0.03 * test::blend_rate(t, 2.5, 4.5), 0.0, dz * test::blend_rate(t, 0.5, 1.5));
  };
  return run_loop(h, hc, start, deviation, intent);
}

TEST(HapticStability, HandPressedIntoAWallAndSlidAlongItComesToRest) {
  // Every hand, the default and the stiffest allowed wall, five phases of the encoder grid
  // (where the equilibrium falls between two counts decides whether the reading toggles).
  for (const test::HandArmParams& h : test::kHands) {
    for (const double k : {300.0, 1020.0}) {
      double worst_force = 0.0;
      double worst_speed = 0.0;
      double worst_energy = 0.0;
      for (int phase = 0; phase < 5; ++phase) {
        HapticConfig hc;
        hc.stiffness_n_per_m = k;
        const Figures f = run_wall(h, hc, kPushM + phase * 0.011e-3);
        worst_force = std::max(worst_force, f.force_rms_above_20hz());
        worst_speed = std::max(worst_speed, f.speed_rms_last_s);
        worst_energy = std::min(worst_energy, f.min_energy_j);
        // Held against the wall by the spring: the force is K times the reading's penetration
        // beyond the deadband (within the clamp), and the hand rests inside it.
        const double pen = test::quantised(f.hand_end).z();
        EXPECT_GT(f.hand_end.z(), 0.0) << h.name;
        EXPECT_NEAR(-f.force.back().z(), std::min(hc.max_force_n, k * (pen - hc.deadband_m)), 1e-9)
            << h.name;
      }
      std::printf(
          "wall, %-7s hand, K %4.0f N/m: force above 20 Hz %.2e N rms, hand speed "
          "%.2e m/s rms, min energy %.2e J\n",
          h.name, k, worst_force, worst_speed, worst_energy);
      EXPECT_LT(worst_force, kForceBoundN) << h.name << " K " << k;
      EXPECT_LT(worst_speed, kRestBoundMS) << h.name << " K " << k;
      EXPECT_GE(worst_energy, -HapticConfig{}.passivity_tolerance_j) << h.name << " K " << k;
    }
  }
}

TEST(HapticStability, TheCriteriaSeeASustainedOscillation) {
  // A negative control: the relaxed hand on the stiffest wall whose deviation comes 10 ms late
  // (a delayed spring, a negative damping of K tau = 10 N s/m), controller off, oscillates.
  HapticConfig hc;
  hc.stiffness_n_per_m = 1020.0;
  hc.passivity = false;
  const Figures f = run_wall(test::kHands[0], hc, kPushM, 10);
  std::printf(
      "10 ms late wall, relaxed hand, no controller: force above 20 Hz %.2e N rms, hand "
      "speed %.2e m/s rms, min energy %.2e J\n",
      f.force_rms_above_20hz(), f.speed_rms_last_s, f.min_energy_j);
  EXPECT_GT(f.force_rms_above_20hz(), 5.0 * kForceBoundN);
  EXPECT_GT(f.speed_rms_last_s, 10.0 * kRestBoundMS);
  EXPECT_LT(f.min_energy_j, -100.0 * HapticConfig{}.passivity_tolerance_j);
}

/// The full loop: the hand (master frame) drives the controller on the PUMA-like arm with its
/// servo plants; registration 30 degrees about z and k = 2 (so the mapping back is exercised);
/// a constrained insertion axis 10 mm long with its depth stop at the target. Intent: 0.5..2.5 s
/// along the axis to kPushM past the stop (master units), 3..4 s 2 mm sideways, then hold.
Figures run_fixture_loop(const test::HandArmParams& h) {
  TeleopControllerConfig c;
  c.mapping.k = Vector3::Constant(2.0);
  c.mapping.registration =
      Eigen::AngleAxisd(std::numbers::pi / 6.0, Vector3::UnitZ()).toRotationMatrix();
  const Vector3 entry = test::ServoRig(c).start_tip();
  const Vector3 u = Vector3(0.3, -0.2, -1.0).normalized();  // slave frame
  c.fixtures.axis.mode = AxisMode::kConstrain;
  c.fixtures.axis.entry_m = entry;
  c.fixtures.axis.target_m = entry + 0.010 * u;
  test::ServoRig rig(c);
  const Vector3 u_m = c.mapping.registration.transpose() * u;  // the axis in the master frame
  const Vector3 side_m = u_m.unitOrthogonal();
  const double reach_m = 2.0 * 0.010 + kPushM;  // the stop is 20 mm of hand motion away
  const Vector3 start = Vector3::Zero();
  Figures f;
  const auto deviation = [&](const Vector3& read) {
    const StepOutput out = rig.step(read, true);
    const double depth = u.dot(out.commanded_pose.position - entry);
    f.max_stop_excess_m = std::max(f.max_stop_excess_m, depth - 0.010);
    return Vector3(
        c.mapping.registration.transpose() *
        c.mapping.k.cwiseProduct(out.predicted_reference_position - out.commanded_pose.position));
  };
  const auto intent = [&](double t, Vector3& x, Vector3& v) {
    x = start + reach_m * test::blend(t, 0.5, 2.5) * u_m + 2e-3 * test::blend(t, 3.0, 4.0) * side_m;
    v = reach_m * test::blend_rate(t, 0.5, 2.5) * u_m +
        2e-3 * test::blend_rate(t, 3.0, 4.0) * side_m;
  };
  const Figures run = run_loop(h, HapticConfig{}, start, deviation, intent);
  const double excess = f.max_stop_excess_m;
  f = run;
  f.max_stop_excess_m = excess;
  return f;
}

TEST(HapticStability, HandPushingPastTheDepthStopAndSlidingComesToRest) {
  for (const test::HandArmParams& h : test::kHands) {
    const Figures f = run_fixture_loop(h);
    const Vector3 u_m = Eigen::AngleAxisd(-std::numbers::pi / 6.0, Vector3::UnitZ()) *
                        Vector3(0.3, -0.2, -1.0).normalized();
    const double past_m = u_m.dot(f.hand_end) - 0.020;  // the hand's excess over the stop
    std::printf(
        "fixture loop, %-7s hand: force above 20 Hz %.2e N rms, hand speed %.2e m/s rms, "
        "min energy %.2e J, hand %.2f mm past the stop, force %.3f N (%.3f along the "
        "axis), tip at most %.4f mm past the stop\n",
        h.name, f.force_rms_above_20hz(), f.speed_rms_last_s, f.min_energy_j, past_m * 1e3,
        f.force.back().norm(), f.force.back().dot(u_m), f.max_stop_excess_m * 1e3);
    EXPECT_LT(f.force_rms_above_20hz(), kForceBoundN) << h.name;
    EXPECT_LT(f.speed_rms_last_s, kRestBoundMS) << h.name;
    EXPECT_GE(f.min_energy_j, -HapticConfig{}.passivity_tolerance_j) << h.name;
    EXPECT_LE(f.max_stop_excess_m, 1e-6) << h.name;   // the slave never passes the stop
    EXPECT_GE(f.max_stop_excess_m, -1e-5) << h.name;  // and does reach it
    // The hand rests past the stop, pushed back along the axis.
    EXPECT_GT(past_m, 0.5e-3) << h.name;
    EXPECT_LT(f.force.back().dot(u_m), -0.1) << h.name;
  }
}

}  // namespace
}  // namespace teleop::control
