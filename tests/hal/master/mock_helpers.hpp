#pragma once
// Helpers of the mock master tests: run a stepped mock on a SimClock and collect its samples.
#include <cmath>
#include <numbers>
#include <vector>

#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/mock_master.hpp"

namespace teleop::test {

/// Samples of a stepped mock, one per millisecond of simulated time, from t = 0 to `duration_s`.
inline std::vector<hal::MasterSample> run_stepped(const hal::MasterConfig& config,
                                                  double duration_s) {
  hal::SimClock clock(1'000'000'000);  // not zero, so relative times are really relative
  hal::MasterConfig c = config;
  c.mock.drive = hal::ProducerDrive::kStepped;
  hal::MockMaster mock(c, clock);
  mock.open();
  mock.start();
  std::vector<hal::MasterSample> out;
  const auto steps = static_cast<long>(std::llround(duration_s * 1000.0));
  out.reserve(static_cast<std::size_t>(steps) + 1);
  out.push_back(mock.latest(clock.now_ns()));
  for (long i = 1; i <= steps; ++i) {
    clock.set_ns(1'000'000'000 + i * 1'000'000);
    mock.step_to(clock.now_ns());
    out.push_back(mock.latest(clock.now_ns()));
  }
  return out;
}

/// Time of a sample since the start of run_stepped [s].
inline double t_of(const hal::MasterSample& s) {
  return static_cast<double>(s.timestamp_ns - 1'000'000'000) * 1e-9;
}

/// Amplitude [same unit] of the sinusoid at `f_hz` in `x` sampled at `t` (single-bin DFT; exact
/// for an integer number of periods).
inline double dft_amplitude(const std::vector<double>& t, const std::vector<double>& x,
                            double f_hz) {
  double re = 0.0;
  double im = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double a = 2.0 * std::numbers::pi * f_hz * t[i];
    re += x[i] * std::cos(a);
    im -= x[i] * std::sin(a);
  }
  return 2.0 * std::hypot(re, im) / static_cast<double>(x.size());
}

/// Frequency [Hz] from the upward zero crossings of x - mean(x) (linear interpolation).
inline double zero_crossing_frequency(const std::vector<double>& t, const std::vector<double>& x) {
  double mean = 0.0;
  for (const double v : x) {
    mean += v;
  }
  mean /= static_cast<double>(x.size());
  std::vector<double> crossings;
  for (std::size_t i = 1; i < x.size(); ++i) {
    const double a = x[i - 1] - mean;
    const double b = x[i] - mean;
    if (a < 0.0 && b >= 0.0) {
      crossings.push_back(t[i - 1] + (t[i] - t[i - 1]) * (-a) / (b - a));
    }
  }
  if (crossings.size() < 2) {
    return 0.0;
  }
  return static_cast<double>(crossings.size() - 1) / (crossings.back() - crossings.front());
}

}  // namespace teleop::test
