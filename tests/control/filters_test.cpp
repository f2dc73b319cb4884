// Filters against closed forms: moving-average gain (docs/reference.md#tremor-and-filter-figures)
// and delay, no drift over an hour of samples; Butterworth -3 dB at its cutoff, tremor-band
// attenuation and DC group delay; One Euro smoothing at rest and following a fast step.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <stdexcept>

#include "teleop/control/butterworth_filter.hpp"
#include "teleop/control/moving_average_filter.hpp"
#include "teleop/control/one_euro_filter.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/control/vector_filter.hpp"

namespace teleop::control {
namespace {

constexpr double kFs = 1000.0;
constexpr double kDt = 1.0 / kFs;
constexpr double kPi = std::numbers::pi;

struct Response {
  double gain;
  double phase_rad;  ///< lag, positive
};

/// Steady-state response of `f` (a callable double -> double) to a unit sine at `hz`, by
/// correlation over an integer number of periods after a settling time.
template <class F>
Response measure(F&& f, double hz, double settle_s = 3.0) {
  const int settle = static_cast<int>(settle_s * kFs);
  // Smallest whole number of periods that is a whole number of samples, repeated to >= 1 s.
  int cycles = 1;
  while (std::abs(cycles * kFs / hz - std::round(cycles * kFs / hz)) > 1e-9) {
    ++cycles;
  }
  int m = static_cast<int>(std::lround(cycles * kFs / hz));
  m *= std::max(1, static_cast<int>(kFs) / m);
  for (int k = 0; k < settle; ++k) {
    f(std::sin(2.0 * kPi * hz * k * kDt));
  }
  double s = 0.0;
  double c = 0.0;
  for (int k = settle; k < settle + m; ++k) {
    const double y = f(std::sin(2.0 * kPi * hz * k * kDt));
    s += y * std::sin(2.0 * kPi * hz * k * kDt);
    c += y * std::cos(2.0 * kPi * hz * k * kDt);
  }
  s *= 2.0 / m;
  c *= 2.0 / m;
  return {std::hypot(s, c), -std::atan2(c, s)};
}

double ma_closed_form(int n, double hz) {
  const double w = kPi * hz / kFs;
  return std::abs(std::sin(n * w) / (n * std::sin(w)));
}

double db(double g) {
  return 20.0 * std::log10(g);
}

TEST(MovingAverage, GainInTremorBandMatchesClosedForm) {
  // n = 15: docs/reference.md#tremor-and-filter-figures.
  const double ref[] = {0.977, 0.964, 0.948};
  const double hz[] = {8.0, 10.0, 12.0};
  for (int i = 0; i < 3; ++i) {
    MovingAverageFilter<1> ma(15);
    const Response r =
        measure([&](double x) { return ma.filter(Eigen::Matrix<double, 1, 1>(x))[0]; }, hz[i]);
    const double closed = ma_closed_form(15, hz[i]);
    std::printf("moving average n=15 at %4.1f Hz: measured gain %.5f, closed form %.5f (%.2f dB)\n",
                hz[i], r.gain, closed, db(r.gain));
    EXPECT_NEAR(r.gain, closed, 1e-3);
    EXPECT_NEAR(r.gain, ref[i], 1e-3);
  }
  // -3 dB point at 29.6 Hz.
  EXPECT_NEAR(ma_closed_form(15, 29.6), std::sqrt(0.5), 2e-3);
}

TEST(MovingAverage, DelayIsHalfTheWindow) {
  MovingAverageFilter<1> ma(15);
  EXPECT_DOUBLE_EQ(ma.delay_s(kDt), 0.007);
  const double hz = 1.0;
  const Response r =
      measure([&](double x) { return ma.filter(Eigen::Matrix<double, 1, 1>(x))[0]; }, hz);
  const double delay = r.phase_rad / (2.0 * kPi * hz);
  std::printf("moving average n=15 delay: measured %.4f ms (expected 7 ms)\n", delay * 1e3);
  EXPECT_NEAR(delay, 0.007, 1e-6);
}

TEST(MovingAverage, OutputIsTheExactWindowMeanAndDoesNotDriftOverAnHour) {
  // One hour at 1 kHz of large-offset noisy data; compare with the directly summed window.
  constexpr int kN = 15;
  constexpr long kSamples = 3600L * 1000L;
  MovingAverageFilter<3> ma(kN);
  std::mt19937_64 rng(1);
  std::normal_distribution<double> noise(0.0, 1e-4);
  Eigen::Matrix<double, 3, kN> window = Eigen::Matrix<double, 3, kN>::Zero();
  Eigen::Vector3d naive_sum = Eigen::Vector3d::Zero();
  const Eigen::Vector3d offset(0.123456789, -0.3, 1e3);
  ma.reset(Eigen::Vector3d::Zero());
  double max_err = 0.0;
  double naive_err = 0.0;
  for (long k = 0; k < kSamples; ++k) {
    const Eigen::Vector3d x = offset * std::sin(1e-4 * static_cast<double>(k)) +
                              Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const int slot = static_cast<int>(k % kN);
    naive_sum += x - window.col(slot);
    window.col(slot) = x;
    const Eigen::Vector3d y = ma.filter(x);
    if (k % 997 == 0 || k > kSamples - 100) {
      const Eigen::Vector3d exact = window.rowwise().sum() / kN;
      max_err = std::max(max_err, (y - exact).cwiseAbs().maxCoeff());
      naive_err = std::max(naive_err, (naive_sum / kN - exact).cwiseAbs().maxCoeff());
    }
  }
  std::printf(
      "moving average after 1 h at 1 kHz (offset 1e3): max |error| = %.3e, plain running "
      "sum = %.3e\n",
      max_err, naive_err);
  EXPECT_LE(max_err, 2e-12);
}

TEST(MovingAverage, ResetAndOrder) {
  MovingAverageFilter<2> ma(4);
  ma.reset(Eigen::Vector2d(1.0, -2.0));
  EXPECT_TRUE(ma.filter(Eigen::Vector2d(1.0, -2.0)).isApprox(Eigen::Vector2d(1.0, -2.0)));
  // A step of 4 moves the mean by 1 per sample.
  EXPECT_NEAR(ma.filter(Eigen::Vector2d(5.0, -2.0))[0], 2.0, 1e-15);
  EXPECT_NEAR(ma.filter(Eigen::Vector2d(5.0, -2.0))[0], 3.0, 1e-15);
  EXPECT_THROW(MovingAverageFilter<1>{0}, ParameterError);
}

TEST(Butterworth, MinusThreeDecibelsAtCutoffAndTremorAttenuation) {
  for (const double fc : {4.0, 10.0, 50.0}) {
    ButterworthFilter<1> bw(fc, kFs);
    const Response r =
        measure([&](double x) { return bw.filter(Eigen::Matrix<double, 1, 1>(x))[0]; }, fc);
    std::printf("butterworth fc=%.1f Hz: gain at fc %.5f (%.3f dB)\n", fc, r.gain, db(r.gain));
    EXPECT_NEAR(r.gain, std::sqrt(0.5), 1e-3);
  }
  // fc = 4 Hz: docs/reference.md#tremor-and-filter-figures.
  const double ref_db[] = {-12.3, -16.0, -19.1};
  const double hz[] = {8.0, 10.0, 12.0};
  for (int i = 0; i < 3; ++i) {
    ButterworthFilter<1> bw(4.0, kFs);
    const Response r =
        measure([&](double x) { return bw.filter(Eigen::Matrix<double, 1, 1>(x))[0]; }, hz[i]);
    // Closed form of the prewarped bilinear design: |H| = 1/sqrt(1 + (tan(pi f/fs)/tan(pi
    // fc/fs))^4).
    const double ratio = std::tan(kPi * hz[i] / kFs) / std::tan(kPi * 4.0 / kFs);
    const double closed = 1.0 / std::sqrt(1.0 + std::pow(ratio, 4.0));
    std::printf("butterworth fc=4 Hz at %4.1f Hz: %.2f dB (closed form %.2f dB)\n", hz[i],
                db(r.gain), db(closed));
    EXPECT_NEAR(r.gain, closed, 1e-3);
    EXPECT_NEAR(db(r.gain), ref_db[i], 0.1);
  }
}

TEST(Butterworth, DcGroupDelayAndUnityDcGain) {
  ButterworthFilter<1> bw(4.0, kFs);
  const double hz = 0.1;
  const Response r =
      measure([&](double x) { return bw.filter(Eigen::Matrix<double, 1, 1>(x))[0]; }, hz, 5.0);
  const double delay = r.phase_rad / (2.0 * kPi * hz);
  const double analog = std::numbers::sqrt2 / (2.0 * kPi * 4.0);  // sqrt2 / wc = 56.3 ms
  std::printf("butterworth fc=4 Hz: gain at 0.1 Hz %.6f, group delay %.2f ms (analog %.2f ms)\n",
              r.gain, delay * 1e3, analog * 1e3);
  EXPECT_NEAR(r.gain, 1.0, 1e-4);
  EXPECT_NEAR(delay, analog, 1e-3);
  // reset() gives a steady output.
  bw.reset(Eigen::Matrix<double, 1, 1>(2.5));
  for (int k = 0; k < 10; ++k) {
    EXPECT_NEAR(bw.filter(Eigen::Matrix<double, 1, 1>(2.5))[0], 2.5, 1e-12);
  }
  EXPECT_THROW((ButterworthFilter<1>{600.0, kFs}), ParameterError);
}

TEST(OneEuro, SmoothsAtRestAndFollowsAFastStep) {
  // Jitter of 0.1 mm RMS at rest.
  OneEuroFilter<1> oe(1.0, 20.0, 1.0);
  oe.reset(Eigen::Matrix<double, 1, 1>(0.0));
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1e-4);
  double in2 = 0.0;
  double out2 = 0.0;
  for (int k = 0; k < 5000; ++k) {
    const double x = noise(rng);
    const double y = oe.filter(Eigen::Matrix<double, 1, 1>(x), kDt)[0];
    if (k > 1000) {
      in2 += x * x;
      out2 += y * y;
    }
  }
  const double ratio = std::sqrt(out2 / in2);
  std::printf("one euro at rest: output RMS / input RMS = %.4f\n", ratio);
  EXPECT_LT(ratio, 0.1);

  // A fast 20 mm step: with beta the filter is within 1 % in far fewer samples than without.
  auto settle_samples = [](double beta) {
    OneEuroFilter<1> f(1.0, beta, 1.0);
    f.reset(Eigen::Matrix<double, 1, 1>(0.0));
    for (int k = 1; k < 5000; ++k) {
      if (f.filter(Eigen::Matrix<double, 1, 1>(0.02), kDt)[0] > 0.0198) {
        return k;
      }
    }
    return 5000;
  };
  const int fast = settle_samples(20.0);
  const int slow = settle_samples(0.0);
  std::printf("one euro 20 mm step to 99 %%: %d ms with beta=20, %d ms with beta=0\n", fast, slow);
  EXPECT_LT(fast * 5, slow);
  EXPECT_LT(fast, 150);
}

TEST(VectorFilter, SelectsTheConfiguredKindAndValidates) {
  FilterConfig c;
  c.type = FilterKind::kMovingAverage;
  c.order = 3;
  VectorFilter<2> f(c, 1000.0);
  f.reset(Eigen::Vector2d::Zero());
  EXPECT_NEAR(f.filter(Eigen::Vector2d(3.0, 0.0), kDt)[0], 1.0, 1e-15);
  c.type = FilterKind::kNone;
  VectorFilter<2> none(c, 1000.0);
  EXPECT_EQ(none.filter(Eigen::Vector2d(3.0, 1.0), kDt), Eigen::Vector2d(3.0, 1.0));
  c.type = FilterKind::kButterworth;
  c.cutoff_hz = -1.0;
  EXPECT_THROW((VectorFilter<2>{c, 1000.0}), ParameterError);
  c.type = FilterKind::kOneEuro;
  c.beta = -1.0;
  EXPECT_THROW((VectorFilter<2>{c, 1000.0}), ParameterError);
}

}  // namespace
}  // namespace teleop::control
