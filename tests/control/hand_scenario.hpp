#pragma once
// Generated hand motion for the tremor tests: voluntary motion (per axis three sinusoids of 3-10 mm
// at 0.3-1 Hz, so the hand moves at up to about 0.1 m/s) plus physiological tremor whose frequency
// drifts inside 8.4-11.4 Hz and whose amplitude is modulated (0.06-0.38 mm), independent per axis,
// then quantised like an Omni's encoders. The filter under test only ever sees `measured`; the
// figures compare with `voluntary`.
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdio>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "teleop/control/vector_filter.hpp"

namespace teleop::control::test {

/// One generated recording at a fixed rate.
struct HandRecording {
  double rate_hz{1000.0};
  std::vector<Eigen::Vector3d> voluntary;  ///< ground truth voluntary motion [m]
  std::vector<Eigen::Vector3d> tremor;     ///< ground truth tremor [m]
  std::vector<Eigen::Vector3d> measured;   ///< voluntary + tremor (+ noise), quantised [m]
};

/// Tremor settings of a recording.
struct TremorSpec {
  double f_min_hz{8.4};        ///< lowest instantaneous frequency [Hz]
  double f_max_hz{11.4};       ///< highest instantaneous frequency [Hz]
  double a_min_m{0.06e-3};     ///< smallest amplitude [m]
  double a_max_m{0.38e-3};     ///< largest amplitude [m]
  double onset_s{0.0};         ///< tremor starts here [s]
  double quantum_m{0.055e-3};  ///< encoder quantization step [m] (0: none)
  double noise_m{0.0};         ///< white sensor noise rms [m]
  unsigned seed{1};            ///< random phases and drift rates
};

/// Voluntary motion at 0.3-1 Hz (`seconds` long, without it: a still hand) plus tremor.
inline HandRecording make_hand_recording(double seconds, const TremorSpec& spec,
                                         bool with_voluntary = true, double rate_hz = 1000.0) {
  HandRecording r;
  r.rate_hz = rate_hz;
  const auto n = static_cast<std::size_t>(seconds * rate_hz);
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  // Per axis: voluntary = sum of 3 sinusoids (0.3-1 Hz, 3-10 mm); tremor phase integrates a
  // frequency that wanders between f_min and f_max (two slow sinusoids at 0.05-0.5 Hz), amplitude
  // modulated at 0.2-0.8 Hz.
  struct Axis {
    std::array<double, 3> vf{}, va{}, vp{};
    double fd1{}, fd2{}, fp1{}, fp2{}, am{}, ap{}, phase{};
  };
  std::array<Axis, 3> ax{};
  for (Axis& a : ax) {
    for (int i = 0; i < 3; ++i) {
      a.vf[i] = 0.3 + 0.7 * u(rng);
      a.va[i] = 0.003 + 0.007 * u(rng);
      a.vp[i] = 2.0 * std::numbers::pi * u(rng);
    }
    a.fd1 = 0.05 + 0.15 * u(rng);
    a.fd2 = 0.2 + 0.3 * u(rng);
    a.fp1 = 2.0 * std::numbers::pi * u(rng);
    a.fp2 = 2.0 * std::numbers::pi * u(rng);
    a.am = 0.2 + 0.6 * u(rng);
    a.ap = 2.0 * std::numbers::pi * u(rng);
    a.phase = 2.0 * std::numbers::pi * u(rng);
  }
  const double dt = 1.0 / rate_hz;
  const double fc = 0.5 * (spec.f_min_hz + spec.f_max_hz);
  const double fs = 0.5 * (spec.f_max_hz - spec.f_min_hz);
  const double ac = 0.5 * (spec.a_min_m + spec.a_max_m);
  const double as = 0.5 * (spec.a_max_m - spec.a_min_m);
  r.voluntary.resize(n);
  r.tremor.resize(n);
  r.measured.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    for (int i = 0; i < 3; ++i) {
      Axis& a = ax[static_cast<std::size_t>(i)];
      double v = 0.0;
      if (with_voluntary) {
        for (int j = 0; j < 3; ++j) {
          v += a.va[j] * std::sin(2.0 * std::numbers::pi * a.vf[j] * t + a.vp[j]);
        }
      }
      const double f = fc + fs * (0.6 * std::sin(2.0 * std::numbers::pi * a.fd1 * t + a.fp1) +
                                  0.4 * std::sin(2.0 * std::numbers::pi * a.fd2 * t + a.fp2));
      a.phase += 2.0 * std::numbers::pi * f * dt;
      const double amp = ac + as * std::sin(2.0 * std::numbers::pi * a.am * t + a.ap);
      const double tr = t >= spec.onset_s ? amp * std::sin(a.phase) : 0.0;
      double m = v + tr + spec.noise_m * gauss(rng);
      if (spec.quantum_m > 0.0) {
        m = spec.quantum_m * std::round(m / spec.quantum_m);
      }
      r.voluntary[k][i] = v;
      r.tremor[k][i] = tr;
      r.measured[k][i] = m;
    }
  }
  return r;
}

/// Power of `x` (one axis, from sample `from`) in [f_lo, f_hi] Hz: Hann-windowed DFT bins.
inline double band_power(const std::vector<double>& x, double rate_hz, double f_lo, double f_hi) {
  const std::size_t n = x.size();
  double sum = 0.0;
  const double df = rate_hz / static_cast<double>(n);
  for (auto b = static_cast<std::size_t>(std::ceil(f_lo / df)); static_cast<double>(b) * df <= f_hi;
       ++b) {
    std::complex<double> acc{0.0, 0.0};
    for (std::size_t k = 0; k < n; ++k) {
      const double w = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(k) /
                                            static_cast<double>(n - 1));
      acc +=
          w * x[k] *
          std::exp(std::complex<double>(0.0, -2.0 * std::numbers::pi * static_cast<double>(b) *
                                                 static_cast<double>(k) / static_cast<double>(n)));
    }
    sum += std::norm(acc);
  }
  return sum;
}

/// The delay [s] that best aligns `y` to `x` (least squares over integer sample shifts 0..max,
/// refined by a parabola through the three best): y(t) ~ x(t - delay).
inline double least_squares_delay(const std::vector<double>& x, const std::vector<double>& y,
                                  double rate_hz, int max_shift) {
  std::vector<double> cost(static_cast<std::size_t>(2 * max_shift + 1));
  const auto n = static_cast<long>(x.size());
  for (int s = -max_shift; s <= max_shift; ++s) {
    double c = 0.0;
    for (long k = max_shift; k < n - max_shift; ++k) {
      const double e = y[static_cast<std::size_t>(k)] - x[static_cast<std::size_t>(k - s)];
      c += e * e;
    }
    const int index = s + max_shift;
    cost[static_cast<std::size_t>(index)] = c;
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i < cost.size(); ++i) {
    if (cost[i] < cost[best]) {
      best = i;
    }
  }
  double frac = 0.0;
  if (best > 0 && best + 1 < cost.size()) {
    const double a = cost[best - 1];
    const double b = cost[best];
    const double c = cost[best + 1];
    const double den = a - 2.0 * b + c;
    frac = den > 0.0 ? 0.5 * (a - c) / den : 0.0;
  }
  return (static_cast<double>(best) - max_shift + frac) / rate_hz;
}

/// A filter's name and parameters for the printed tables.
inline std::string filter_label(const FilterConfig& c) {
  char text[96];
  switch (c.type) {
    case FilterKind::kMovingAverage:
      std::snprintf(text, sizeof(text), "moving_average order %d", c.order);
      break;
    case FilterKind::kButterworth:
      std::snprintf(text, sizeof(text), "butterworth %g Hz", c.cutoff_hz);
      break;
    case FilterKind::kOneEuro:
      std::snprintf(text, sizeof(text), "one_euro %g Hz, beta %g", c.min_cutoff_hz, c.beta);
      break;
    case FilterKind::kTremorCanceller:
      std::snprintf(text, sizeof(text), "tremor_canceller (defaults)");
      break;
    case FilterKind::kNone:
      std::snprintf(text, sizeof(text), "none");
      break;
  }
  return text;
}

}  // namespace teleop::control::test
