// The adaptive tremor canceller (control/include/teleop/control/tremor_canceller.hpp) on generated
// hands (tests/control/hand_scenario.hpp: voluntary motion at 0.3-1 Hz, tremor drifting in
// 8.4-11.4 Hz with modulated 0.06-0.38 mm amplitude, Omni-like 0.055 mm quantization). The filter
// never sees the ground truth; the figures are computed against it: tremor band power 8-12 Hz of
// the output vs the input (Hann-windowed DFT), voluntary lag as the least-squares delay of the
// output vs the voluntary truth, rms error vs the voluntary truth. The EKF's Jacobian is checked
// against finite differences of its own transition.
#include "teleop/control/tremor_canceller.hpp"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <alloc_counter.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <numbers>
#include <utility>

#include "hand_scenario.hpp"
#include "teleop/control/parameter_error.hpp"

namespace teleop::control {
namespace {

using test::band_power;
using test::HandRecording;
using test::least_squares_delay;
using test::make_hand_recording;
using test::TremorSpec;

TEST(TremorEstimator, JacobianMatchesFiniteDifferencesOfTheTransition) {
  const double t = 1e-3;
  const double rho = std::exp(-t / 0.1);
  const double jerk_decay = std::exp(-t / 0.3);
  TremorEstimator::State x;
  x << 0.01, 0.05, -0.3, 4.0, 2e-4, -1e-4, 2.0 * std::numbers::pi * 9.3;
  const TremorEstimator::Covariance f = TremorEstimator::transition_jacobian(x, t, rho, jerk_decay);
  for (int j = 0; j < TremorEstimator::kStates; ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x[j]));
    TremorEstimator::State xp = x;
    TremorEstimator::State xm = x;
    xp[j] += h;
    xm[j] -= h;
    const TremorEstimator::State d = (TremorEstimator::transition(xp, t, rho, jerk_decay) -
                                      TremorEstimator::transition(xm, t, rho, jerk_decay)) /
                                     (2.0 * h);
    for (int i = 0; i < TremorEstimator::kStates; ++i) {
      EXPECT_NEAR(f(i, j), d[i], 1e-7 * (1.0 + std::abs(d[i]))) << i << "," << j;
    }
  }
}

TEST(TremorEstimator, LocksOntoASteadyTremorAndRemovesIt) {
  // 0.3 mm at 9.7 Hz on a still hand at 5 mm, starting from the band's centre (10 Hz).
  TremorEstimator e{TremorModelConfig{}};
  double res = 0.0;
  double trem = 0.0;
  for (int k = 0; k < 3000; ++k) {
    const double tr = 3e-4 * std::sin(2.0 * std::numbers::pi * 9.7 * k * 1e-3);
    const double out = e.update(5e-3 + tr);
    if (k >= 1000) {
      res += (out - 5e-3) * (out - 5e-3);
      trem += tr * tr;
    }
  }
  std::printf(
      "steady 9.7 Hz tremor: residual %.1f dB after 1 s, frequency %.3f Hz, amplitude "
      "%.4f mm\n",
      10.0 * std::log10(res / trem), e.frequency_hz(), e.amplitude() * 1e3);
  EXPECT_LE(10.0 * std::log10(res / trem), -30.0);
  EXPECT_NEAR(e.frequency_hz(), 9.7, 0.05);
  EXPECT_NEAR(e.amplitude(), 3e-4, 3e-5);
  // The envelope has opened to the tremor (it follows the estimate's amplitude).
  EXPECT_NEAR(e.envelope(), 3e-4, 3e-5);
}

/// Runs the canceller over a recording; returns the output per sample.
std::vector<Eigen::Vector3d> run(const HandRecording& rec, const TremorModelConfig& cfg) {
  TremorCanceller<3> c(cfg);
  std::vector<Eigen::Vector3d> out;
  out.reserve(rec.measured.size());
  for (const Eigen::Vector3d& y : rec.measured) {
    out.push_back(c.filter(y));
  }
  return out;
}

std::vector<double> axis_of(const std::vector<Eigen::Vector3d>& v, int axis, std::size_t from) {
  std::vector<double> out;
  for (std::size_t k = from; k < v.size(); ++k) {
    out.push_back(v[k][axis]);
  }
  return out;
}

struct Figures {
  double attenuation_db{0.0};  ///< tremor band power 8-12 Hz out vs in (after 1 s) [dB]
  double lag_ms{0.0};          ///< least-squares delay of the output vs the voluntary truth
  double rms_mm{0.0};          ///< rms |out - voluntary| [mm]
};

/// The figures of `out` for `rec`; tremor band power over [band_lo, band_hi] [Hz].
Figures figures(const HandRecording& rec, const std::vector<Eigen::Vector3d>& out,
                double band_lo = 8.0, double band_hi = 12.0) {
  Figures fig;
  const auto from = static_cast<std::size_t>(rec.rate_hz);  // after 1 s of convergence
  double p_in = 0.0;
  double p_out = 0.0;
  double lag = 0.0;
  double sq = 0.0;
  for (int a = 0; a < 3; ++a) {
    const std::vector<double> in = axis_of(rec.measured, a, from);
    const std::vector<double> o = axis_of(out, a, from);
    p_in += band_power(in, rec.rate_hz, band_lo, band_hi);
    p_out += band_power(o, rec.rate_hz, band_lo, band_hi);
    lag += least_squares_delay(axis_of(rec.voluntary, a, from), o, rec.rate_hz, 40) / 3.0;
  }
  for (std::size_t k = from; k < out.size(); ++k) {
    sq += (out[k] - rec.voluntary[k]).squaredNorm();
  }
  fig.attenuation_db = 10.0 * std::log10(p_out / p_in);
  fig.lag_ms = lag * 1e3;
  fig.rms_mm = std::sqrt(sq / static_cast<double>(out.size() - from)) * 1e3;
  return fig;
}

TEST(TremorCanceller, CancelsDriftingTremorWithoutLaggingTheHand) {
  TremorSpec spec;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    spec.seed = seed;
    const HandRecording rec = make_hand_recording(10.0, spec);
    const Figures f = figures(rec, run(rec, TremorModelConfig{}));
    std::printf(
        "seed %u: tremor 8-12 Hz %.1f dB, voluntary lag %.2f ms, rms vs voluntary %.4f mm\n", seed,
        f.attenuation_db, f.lag_ms, f.rms_mm);
    EXPECT_LE(f.attenuation_db, -20.0);
    EXPECT_LE(std::abs(f.lag_ms), 2.0);
    EXPECT_LE(f.rms_mm, 0.06);
  }
}

// Beyond the scenario the defaults were tuned on: tremor lower and higher in the band, much larger
// and smaller than tremor_amplitude_m, and a steady one; five hands each, the defaults unless
// named. The figures go to docs/control.md ("Limits"); the bounds sit just outside what was
// measured.
TEST(TremorCanceller, OtherTremorBandsAndAmplitudes) {
  struct Case {
    const char* what;
    TremorSpec spec;
    double max_db;   ///< worst attenuation allowed [dB]
    double max_rms;  ///< worst rms vs the voluntary truth allowed [m]
    double amplitude_m{TremorModelConfig{}.tremor_amplitude_m};  ///< tremor_amplitude_m [m]
  };
  auto spec = [](double f_lo, double f_hi, double a_lo, double a_hi) {
    TremorSpec t;
    t.f_min_hz = f_lo;
    t.f_max_hz = f_hi;
    t.a_min_m = a_lo;
    t.a_max_m = a_hi;
    return t;
  };
  const Case cases[] = {
      {"6-8 Hz (low in the band)", spec(6.0, 8.0, 0.06e-3, 0.38e-3), -14.0, 0.07e-3},
      {"11-13.5 Hz", spec(11.0, 13.5, 0.06e-3, 0.38e-3), -22.0, 0.04e-3},
      {"0.3-0.9 mm (3x tremor_amplitude_m)", spec(8.0, 12.0, 0.3e-3, 0.9e-3), -21.0, 0.16e-3},
      {"0.3-0.9 mm, tremor_amplitude_m 0.6 mm", spec(8.0, 12.0, 0.3e-3, 0.9e-3), -23.0, 0.08e-3,
       0.6e-3},
      {"0.01-0.05 mm (below the 0.055 mm quantum)", spec(8.0, 12.0, 0.01e-3, 0.05e-3), -7.0,
       0.035e-3},
      {"steady 0.2 mm, 9.5-10.5 Hz", spec(9.5, 10.5, 0.2e-3, 0.2e-3), -30.0, 0.035e-3},
  };
  for (const Case& c : cases) {
    double worst_db = -100.0;
    double worst_rms = 0.0;
    for (unsigned seed = 1; seed <= 5; ++seed) {
      TremorSpec s = c.spec;
      s.seed = seed;
      const HandRecording rec = make_hand_recording(10.0, s);
      TremorModelConfig config;
      config.tremor_amplitude_m = c.amplitude_m;
      const Figures f = figures(rec, run(rec, config), s.f_min_hz - 0.5, s.f_max_hz + 0.5);
      worst_db = std::max(worst_db, f.attenuation_db);
      worst_rms = std::max(worst_rms, f.rms_mm * 1e-3);
    }
    std::printf("%s: tremor worst %.1f dB, rms vs voluntary worst %.4f mm (5 hands)\n", c.what,
                worst_db, worst_rms * 1e3);
    EXPECT_LE(worst_db, c.max_db) << c.what;
    EXPECT_LE(worst_rms, c.max_rms) << c.what;
  }
}

// A known limit: with a tremor present the envelope is open, and a fast reach puts part of its
// 6-8 Hz content into the oscillator. A still hand with the generated tremor (three hands), a 20 mm
// minimum-jerk reach along x at 5 s, quantised: the largest |output - voluntary| from the reach's
// start on. Guarded at what was measured (docs/control.md, "Limits").
TEST(TremorCanceller, AFastReachThroughATremorKnownLimit) {
  for (const double duration_s : {0.25, 0.4}) {
    double worst = 0.0;
    for (unsigned seed = 1; seed <= 3; ++seed) {
      TremorSpec spec;
      spec.seed = seed;
      spec.quantum_m = 0.0;
      const HandRecording rec = make_hand_recording(7.0, spec, false);
      TremorCanceller<3> c{TremorModelConfig{}};
      for (std::size_t k = 0; k < rec.measured.size(); ++k) {
        const double t = std::clamp((static_cast<double>(k) / 1000.0 - 5.0) / duration_s, 0.0, 1.0);
        const double x = 0.02 * t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
        Eigen::Vector3d y = rec.measured[k] + Eigen::Vector3d(x, 0.0, 0.0);
        y = (y / 0.055e-3).array().round() * 0.055e-3;
        const Eigen::Vector3d out = c.filter(y);
        if (k >= 5000) {
          worst = std::max(worst, (out - rec.voluntary[k] - Eigen::Vector3d(x, 0.0, 0.0)).norm());
        }
      }
    }
    std::printf(
        "20 mm reach in %.2f s through the generated tremor: max |out - voluntary| %.3f mm\n",
        duration_s, worst * 1e3);
    EXPECT_LE(worst, duration_s < 0.3 ? 1.1e-3 : 0.45e-3) << duration_s;
  }
}

/// Overshoot past the stop and the largest |output - hand| of a 20 mm minimum-jerk reach along x
/// in `duration_s`, then a hold; no tremor, quantised like the Omni [m].
std::pair<double, double> reach(const TremorModelConfig& config, double duration_s) {
  const double rate = 1000.0;
  const double d = 0.02;
  TremorCanceller<3> c{config};
  double overshoot = 0.0;
  double max_err = 0.0;
  for (int k = 0; k < 2500; ++k) {
    const double t = std::min(1.0, std::max(0.0, (k / rate - 0.2) / duration_s));
    const double x = d * (10 * std::pow(t, 3) - 15 * std::pow(t, 4) + 6 * std::pow(t, 5));
    const double q = 0.055e-3 * std::round(x / 0.055e-3);
    const Eigen::Vector3d y = c.filter(Eigen::Vector3d(q, 0.0, 0.0));
    overshoot = std::max(overshoot, y.x() - d);
    max_err = std::max(max_err, std::abs(y.x() - x));
  }
  return {overshoot, max_err};
}

TEST(TremorCanceller, MinimumJerkReachStopsWithoutOvershoot) {
  for (const double duration_s : {0.25, 0.4, 0.6}) {
    const auto [overshoot, max_err] = reach(TremorModelConfig{}, duration_s);
    std::printf("20 mm min-jerk reach in %.2f s: overshoot %.4f mm, max |out - hand| %.4f mm\n",
                duration_s, overshoot * 1e3, max_err * 1e3);
    EXPECT_LE(overshoot, 0.1e-3) << duration_s;
    EXPECT_LE(max_err, 0.5e-3) << duration_s;
  }
  // Without the envelope (a fixed cap at 3 x tremor_amplitude_m) the oscillator takes the fast
  // reach's 6-8 Hz content for tremor and rings after the stop: what the envelope is for.
  TremorModelConfig fixed_cap;
  fixed_cap.envelope_attack_s = 0.0;
  const auto [overshoot, max_err] = reach(fixed_cap, 0.25);
  std::printf("the same in 0.25 s with a fixed cap: overshoot %.4f mm\n", overshoot * 1e3);
  EXPECT_GE(overshoot, 0.2e-3);
  // Without the jerk gate the envelope grows during the reach's start and stop as fast as under a
  // tremor: the oscillator keeps more of the reach and rings past the target.
  for (const double duration_s : {0.25, 0.4}) {
    TremorModelConfig ungated;
    ungated.envelope_jerk_m_s3 = 1000.0;
    const double with_gate = reach(TremorModelConfig{}, duration_s).first;
    const double without = reach(ungated, duration_s).first;
    std::printf("in %.2f s without the jerk gate: overshoot %.4f mm (with it %.4f mm)\n",
                duration_s, without * 1e3, with_gate * 1e3);
    EXPECT_GE(without, 1.3 * with_gate) << duration_s;
  }
}

TEST(TremorCanceller, ConvergesWithinASecondOfTremorOnsetAndAddsNothingAtRest) {
  TremorSpec spec;
  spec.onset_s = 3.0;
  spec.quantum_m = 0.0;
  spec.noise_m = 5e-6;
  const HandRecording rec = make_hand_recording(6.0, spec, false);
  const std::vector<Eigen::Vector3d> out = run(rec, TremorModelConfig{});
  // At rest, no tremor (1-3 s): what the filter adds to the measured signal.
  double added = 0.0;
  for (std::size_t k = 1000; k < 3000; ++k) {
    added += (out[k] - rec.voluntary[k]).squaredNorm();
  }
  added = std::sqrt(added / 2000.0);
  // After onset: the residual tremor relative to the tremor's own power over [t, end). Converged
  // at the earliest t (0.1 s steps) from which the residual stays <= -20 dB to the end (3 s).
  auto residual_db = [&](std::size_t from, std::size_t to) {
    double res = 0.0;
    double trem = 0.0;
    for (std::size_t k = from; k < to; ++k) {
      res += (out[k] - rec.voluntary[k]).squaredNorm();
      trem += rec.tremor[k].squaredNorm();
    }
    return 10.0 * std::log10(res / trem);
  };
  double converged_s = -1.0;
  for (std::size_t w = 3000; w + 500 <= out.size(); w += 100) {
    if (residual_db(w, out.size()) <= -20.0) {
      converged_s = static_cast<double>(w - 3000) / 1000.0;
      break;
    }
  }
  const double after_1s_db = residual_db(4000, out.size());
  std::printf(
      "at rest: %.4f mm rms added; after onset: residual <= -20 dB from %.1f s on, %.1f dB from "
      "1 s on\n",
      added * 1e3, converged_s, after_1s_db);
  EXPECT_LE(added, 0.01e-3);
  EXPECT_GE(converged_s, 0.0);
  EXPECT_LE(converged_s, 1.0);
  EXPECT_LE(after_1s_db, -20.0);
}

TEST(TremorCanceller, FixedPointSmootherRefinesAPastVoluntaryPosition) {
  // At 20 instants of each of five generated hands, a copy of the running canceller starts its
  // smoother and takes 0.5 s more samples: its estimate of the voluntary position at that instant
  // against the truth, beside the filtered output the instant itself gave.
  double filtered2 = 0.0;
  double smoothed2 = 0.0;
  int n = 0;
  for (unsigned seed = 1; seed <= 5; ++seed) {
    TremorSpec spec;
    spec.seed = seed;
    const HandRecording rec = make_hand_recording(5.0, spec);
    TremorCanceller<3> c{TremorModelConfig{}};
    for (std::size_t k = 0; k < 4500; ++k) {
      const Eigen::Vector3d out = c.filter(rec.measured[k]);
      if (k < 1500 || k % 150 != 0) {
        continue;
      }
      TremorCanceller<3> s = c;
      s.begin_smoothing();
      EXPECT_EQ(s.smoothed(), out);  // before any later sample: the filtered value itself
      for (std::size_t j = k + 1; j <= k + 500; ++j) {
        s.filter(rec.measured[j]);
      }
      filtered2 += (out - rec.voluntary[k]).squaredNorm();
      smoothed2 += (s.smoothed() - rec.voluntary[k]).squaredNorm();
      const Eigen::Vector3d held = s.smoothed();
      s.end_smoothing();
      s.filter(rec.measured[k + 501]);
      EXPECT_EQ(s.smoothed(), held);  // ended: no longer refined
      ++n;
    }
  }
  const double filtered = std::sqrt(filtered2 / n);
  const double smoothed = std::sqrt(smoothed2 / n);
  std::printf("voluntary position at %d instants, rms error: filtered %.4f mm, smoothed %.4f mm\n",
              n, filtered * 1e3, smoothed * 1e3);
  EXPECT_LE(smoothed, 0.5 * filtered);
}

TEST(TremorCanceller, FiltersWithoutAllocatingAndIgnoresNonFiniteSamples) {
  TremorCanceller<3> c{TremorModelConfig{}};
  c.reset(Eigen::Vector3d(0.01, 0.02, 0.03));
  const std::uint64_t before = teleop::test::allocation_count();
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int k = 0; k < 2000; ++k) {
    const double tr = 2e-4 * std::sin(2.0 * std::numbers::pi * 10.0 * k * 1e-3);
    out = c.filter(Eigen::Vector3d(0.01 + tr, 0.02, 0.03));
  }
  const Eigen::Vector3d held = c.filter(Eigen::Vector3d(std::nan(""), 0.02, 0.03));
  EXPECT_EQ(teleop::test::allocation_count(), before);
  EXPECT_NEAR(out.x(), 0.01, 2e-5);
  EXPECT_TRUE(held.allFinite());
  EXPECT_NEAR(held.x(), out.x(), 1e-6);  // the NaN sample was not taken
  EXPECT_NEAR(c.axis(0).frequency_hz(), 10.0, 0.05);
}

TEST(TremorCanceller, RefusesParametersItCannotWorkWith) {
  TremorModelConfig c;
  c.band_min_hz = 14.0;
  EXPECT_FALSE(tremor_model_issues(c).empty());
  c = TremorModelConfig{};
  c.adapt_s = 0.0;
  EXPECT_THROW(TremorCanceller<3>{c}, ParameterError);
  c = TremorModelConfig{};
  c.band_max_hz = 300.0;
  EXPECT_EQ(tremor_model_issues(c).size(), 1U);
  EXPECT_EQ(tremor_model_issues(c)[0].field, "band_max_hz");
  c = TremorModelConfig{};
  c.noise_m = std::nan("");
  EXPECT_EQ(tremor_model_issues(c)[0].field, "noise_m");
  c = TremorModelConfig{};
  c.envelope_attack_s = -1.0;
  EXPECT_EQ(tremor_model_issues(c).at(0).field, "envelope_attack_s");
  c.envelope_attack_s = 1e-4;  // shorter than two samples
  EXPECT_EQ(tremor_model_issues(c).at(0).field, "envelope_attack_s");
  c = TremorModelConfig{};
  c.jerk_time_s = 0.0;
  EXPECT_EQ(tremor_model_issues(c).at(0).field, "jerk_time_s");
  c.jerk_time_s = 1e-4;  // shorter than two samples
  EXPECT_EQ(tremor_model_issues(c).at(0).field, "jerk_time_s");
  c.jerk_time_s = 0.3;
  c.envelope_jerk_m_s3 = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(tremor_model_issues(c).at(0).field, "envelope_jerk_m_s3");
  c = TremorModelConfig{};
  c.envelope_attack_s = 0.0;  // fixed cap
  EXPECT_TRUE(tremor_model_issues(c).empty());
  EXPECT_TRUE(tremor_model_issues(TremorModelConfig{}).empty());
}

}  // namespace
}  // namespace teleop::control
