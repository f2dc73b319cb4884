// Every mock scenario produces the geometry it claims, measured from the samples; tremor has the
// requested spectrum; joint and gimbal angles agree with the Omni model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "mock_helpers.hpp"
#include "teleop/hal/master/omni_kinematics.hpp"

namespace {

using teleop::Vector3;
using teleop::hal::MasterConfig;
using teleop::hal::MasterSample;
using teleop::hal::MockScenario;
using teleop::hal::OmniKinematics;
using teleop::test::dft_amplitude;
using teleop::test::run_stepped;
using teleop::test::t_of;
using teleop::test::zero_crossing_frequency;

struct Series {
  std::vector<double> t, x, y, z;
};

Series series(const std::vector<MasterSample>& samples) {
  Series s;
  for (const MasterSample& m : samples) {
    s.t.push_back(t_of(m));
    s.x.push_back(m.position_m[0]);
    s.y.push_back(m.position_m[1]);
    s.z.push_back(m.position_m[2]);
  }
  return s;
}

double half_range(const std::vector<double>& v) {
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  return (*hi - *lo) / 2.0;
}

MasterConfig scenario(MockScenario sc, double f_hz) {
  MasterConfig c;
  c.mock.scenario = sc;
  c.mock.frequency_hz = f_hz;
  c.mock.centre_m = Vector3(0.01, -0.02, 0.005);
  return c;
}

TEST(MockScenarios, HoldStaysAtCentre) {
  const auto samples = run_stepped(scenario(MockScenario::kHold, 0.0), 1.0);
  for (const MasterSample& s : samples) {
    ASSERT_LT((s.position() - Vector3(0.01, -0.02, 0.005)).norm(), 1e-15);
    ASSERT_LT(s.velocity().norm(), 1e-15);
  }
}

TEST(MockScenarios, LineXSlowAndFastAsInThePaper) {
  for (const double f : {0.1, 1.0}) {
    const auto s = series(run_stepped(scenario(MockScenario::kLineX, f), 2.0 / f));
    EXPECT_NEAR(half_range(s.x), 0.030, 1e-8) << f;  // 30 mm amplitude
    EXPECT_NEAR(zero_crossing_frequency(s.t, s.x), f, 1e-4 * f);
    EXPECT_LT(half_range(s.y), 1e-15);
    EXPECT_LT(half_range(s.z), 1e-15);
  }
}

TEST(MockScenarios, CircleRadiusFrequencyAndPlane) {
  const auto samples = run_stepped(scenario(MockScenario::kCircle, 0.5), 4.0);
  const Series s = series(samples);
  // Centre from the mean over two whole turns, radius from every sample.
  double cx = 0.0;
  double cz = 0.0;
  for (std::size_t i = 1; i < s.x.size(); ++i) {
    cx += s.x[i];
    cz += s.z[i];
  }
  cx /= static_cast<double>(s.x.size() - 1);
  cz /= static_cast<double>(s.z.size() - 1);
  EXPECT_NEAR(cx, 0.01, 1e-9);
  EXPECT_NEAR(cz, 0.005, 1e-9);
  double angle = 0.0;
  double prev = std::atan2(s.z[0] - cz, s.x[0] - cx);
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    ASSERT_NEAR(std::hypot(s.x[i] - cx, s.z[i] - cz), 0.030, 1e-9);
    const double a = std::atan2(s.z[i] - cz, s.x[i] - cx);
    angle += std::remainder(a - prev, 2.0 * std::numbers::pi);
    prev = a;
  }
  EXPECT_NEAR(angle / (2.0 * std::numbers::pi) / (s.t.back() - s.t.front()), 0.5, 1e-9);
  EXPECT_LT(half_range(s.y), 1e-15);  // horizontal
}

TEST(MockScenarios, ConicalPendulumCircleWithSlowHeightOscillation) {
  MasterConfig c = scenario(MockScenario::kConicalPendulum, 0.5);
  c.mock.height_amplitude_m = 0.004;
  c.mock.height_frequency_hz = 0.1;
  const Series s = series(run_stepped(c, 20.0));
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    ASSERT_NEAR(std::hypot(s.x[i] - 0.01, s.z[i] - 0.005), 0.030, 1e-9);
  }
  EXPECT_NEAR(zero_crossing_frequency(s.t, s.x), 0.5, 1e-4);
  EXPECT_NEAR(half_range(s.y), 0.004, 1e-9);
  EXPECT_NEAR(zero_crossing_frequency(s.t, s.y), 0.1, 1e-4);
  EXPECT_NEAR(dft_amplitude(s.t, s.y, 0.1), 0.004, 1e-6);
}

TEST(MockScenarios, FigureEightLissajous) {
  const Series s = series(run_stepped(scenario(MockScenario::kFigureEight, 0.5), 4.0));
  EXPECT_NEAR(half_range(s.x), 0.030, 1e-8);
  EXPECT_NEAR(half_range(s.y), 0.015, 1e-8);
  EXPECT_NEAR(zero_crossing_frequency(s.t, s.x), 0.5, 1e-4);
  EXPECT_NEAR(zero_crossing_frequency(s.t, s.y), 1.0, 1e-4);  // twice the x frequency
  EXPECT_LT(half_range(s.z), 1e-15);
  // The curve crosses itself at the centre: at t = 0 and t = 1 s (half a period).
  EXPECT_NEAR(s.x[1000], 0.01, 1e-12);
  EXPECT_NEAR(s.y[1000], -0.02, 1e-12);
}

TEST(MockScenarios, TremorSpectrumWithinFivePercent) {
  MasterConfig c = scenario(MockScenario::kHold, 0.0);
  c.mock.tremor.components = {{8.0, 100.0, 0.3, Vector3(1, 0, 0)},
                              {10.0, 60.0, 1.1, Vector3(1, 1, 0)},
                              {12.0, 150.0, -0.7, Vector3(1, 0, 0)}};
  c.mock.tremor.noise_rms_um = 20.0;
  c.mock.tremor.seed = 42;
  auto samples = run_stepped(c, 2.0);
  samples.pop_back();  // exactly 2000 samples: 16, 20 and 24 whole periods
  Series s = series(samples);
  for (double& v : s.x) {
    v -= 0.01;
  }
  const double kUm = 1e-6;
  const double a8 = dft_amplitude(s.t, s.x, 8.0) / kUm;
  const double a10 = dft_amplitude(s.t, s.x, 10.0) / kUm;
  const double a12 = dft_amplitude(s.t, s.x, 12.0) / kUm;
  std::printf("tremor amplitudes [um]: 8 Hz %.2f (100), 10 Hz %.2f (%.2f), 12 Hz %.2f (150)\n", a8,
              a10, 60.0 / std::sqrt(2.0), a12);
  EXPECT_NEAR(a8, 100.0, 5.0);
  EXPECT_NEAR(a10, 60.0 / std::sqrt(2.0), 0.05 * 60.0 / std::sqrt(2.0));  // direction (1,1,0)/sqrt2
  EXPECT_NEAR(a12, 150.0, 7.5);
  EXPECT_LT(dft_amplitude(s.t, s.x, 9.0) / kUm, 5.0);  // nothing between the components
  EXPECT_LT(dft_amplitude(s.t, s.z, 8.0) / kUm, 5.0);  // nothing on z at 8 Hz
  // The noise: residual RMS on z (no sinusoid there) is the requested 20 um within 10 %.
  double sum2 = 0.0;
  for (const double v : s.z) {
    sum2 += (v - 0.005) * (v - 0.005);
  }
  EXPECT_NEAR(std::sqrt(sum2 / static_cast<double>(s.z.size())) / kUm, 20.0, 2.0);
  // Same seed, same samples (deterministic).
  const auto again = run_stepped(c, 2.0);
  EXPECT_EQ(again[777].position_m, samples[777].position_m);
}

TEST(MockScenarios, TremorOnTopOfALine) {
  MasterConfig c = scenario(MockScenario::kLineX, 1.0);
  c.mock.tremor.components = {{10.0, 80.0, 0.0, Vector3(1, 0, 0)}};
  auto samples = run_stepped(c, 2.0);
  samples.pop_back();
  Series s = series(samples);
  EXPECT_NEAR(dft_amplitude(s.t, s.x, 10.0) / 1e-6, 80.0, 4.0);
  EXPECT_NEAR(dft_amplitude(s.t, s.x, 1.0), 0.030, 0.030 * 0.01);
}

TEST(MockScenarios, JointAndGimbalAnglesConsistentWithThePosition) {
  MasterConfig c = scenario(MockScenario::kConicalPendulum, 0.5);
  c.mock.orientation_wxyz = {std::cos(0.2), 0.0, std::sin(0.2), 0.0};
  const OmniKinematics model;
  const auto samples = run_stepped(c, 2.0);
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    const MasterSample& s = samples[i];
    const Vector3 q(s.joint_angles_rad[0], s.joint_angles_rad[1], s.joint_angles_rad[2]);
    const Vector3 g(s.gimbal_angles_rad[0], s.gimbal_angles_rad[1], s.gimbal_angles_rad[2]);
    ASSERT_LT((model.position(q) - s.position()).norm(), 1e-12);
    ASSERT_LT((model.orientation(q, g) - s.orientation().toRotationMatrix()).norm(), 1e-12);
    // Velocity: central difference of the positions, and eq. 2 with joint rates.
    const double dt = t_of(samples[i + 1]) - t_of(samples[i - 1]);
    const Vector3 v_fd = (samples[i + 1].position() - samples[i - 1].position()) / dt;
    ASSERT_LT((v_fd - s.velocity()).norm(), 1e-6);
    const Vector3 q_next(samples[i + 1].joint_angles_rad[0], samples[i + 1].joint_angles_rad[1],
                         samples[i + 1].joint_angles_rad[2]);
    const Vector3 q_prev(samples[i - 1].joint_angles_rad[0], samples[i - 1].joint_angles_rad[1],
                         samples[i - 1].joint_angles_rad[2]);
    ASSERT_LT((model.jacobian(q) * (q_next - q_prev) / dt - s.velocity()).norm(), 1e-5);
  }
}

}  // namespace
