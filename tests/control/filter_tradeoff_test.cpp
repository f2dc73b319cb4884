// The trade-off of every shipped master filter (tremor attenuation vs voluntary lag) measured on
// generated hands (hand_scenario.hpp: voluntary motion at 0.3-1 Hz up to about 0.1 m/s, tremor
// drifting in 8.4-11.4 Hz with 0.06-0.38 mm modulated amplitude, 0.055 mm quantization), the way a
// reviewer would: tremor band power 8-12 Hz of the output vs the input (Hann-windowed DFT, after
// 1 s), voluntary lag as the least-squares delay of the output vs the voluntary truth, rms error vs
// the voluntary truth. Prints the table of docs/control.md ("Master filters: measured trade-off")
// and checks each filter against its closed form where it has one.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "hand_scenario.hpp"
#include "teleop/control/config_names.hpp"
#include "teleop/control/vector_filter.hpp"

namespace teleop::control {
namespace {

struct Figures {
  double attenuation_db{0.0};  ///< 8-12 Hz band power out vs in [dB]
  double lag_ms{0.0};          ///< least-squares delay vs the voluntary truth [ms]
  double rms_mm{0.0};          ///< rms |out - voluntary| [mm]
};

/// Mean figures of `config` over three generated 10 s hands.
Figures measure(const FilterConfig& config) {
  Figures mean;
  constexpr int kSeeds = 3;
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    test::TremorSpec spec;
    spec.seed = seed;
    const test::HandRecording rec = test::make_hand_recording(10.0, spec);
    VectorFilter<3> filter(config, 1000.0);
    std::vector<Eigen::Vector3d> out;
    out.reserve(rec.measured.size());
    filter.reset(rec.measured.front());
    for (const Eigen::Vector3d& y : rec.measured) {
      out.push_back(filter.filter(y, 1.0 / rec.rate_hz));
    }
    const auto from = static_cast<std::size_t>(rec.rate_hz);
    double p_in = 0.0;
    double p_out = 0.0;
    double lag = 0.0;
    double sq = 0.0;
    for (int a = 0; a < 3; ++a) {
      std::vector<double> in;
      std::vector<double> o;
      std::vector<double> v;
      for (std::size_t k = from; k < out.size(); ++k) {
        in.push_back(rec.measured[k][a]);
        o.push_back(out[k][a]);
        v.push_back(rec.voluntary[k][a]);
      }
      p_in += test::band_power(in, rec.rate_hz, 8.0, 12.0);
      p_out += test::band_power(o, rec.rate_hz, 8.0, 12.0);
      lag += test::least_squares_delay(v, o, rec.rate_hz, 150) / 3.0;
    }
    for (std::size_t k = from; k < out.size(); ++k) {
      sq += (out[k] - rec.voluntary[k]).squaredNorm();
    }
    mean.attenuation_db += 10.0 * std::log10(p_out / p_in) / kSeeds;
    mean.lag_ms += lag * 1e3 / kSeeds;
    mean.rms_mm += std::sqrt(sq / static_cast<double>(out.size() - from)) * 1e3 / kSeeds;
  }
  return mean;
}

Figures measure_and_print(const FilterConfig& c) {
  const Figures f = measure(c);
  std::printf("| %-34s | %6.1f dB | %6.1f ms | %6.3f mm |\n", test::filter_label(c).c_str(),
              f.attenuation_db, f.lag_ms, f.rms_mm);
  return f;
}

TEST(FilterTradeoff, NoneMovingAverageAndButterworthMatchTheirClosedForms) {
  std::printf(
      "| filter | tremor 8-12 Hz | voluntary lag | rms vs voluntary |\n|---|---|---|---|\n");
  FilterConfig c;
  const Figures none = measure_and_print(c);
  EXPECT_NEAR(none.attenuation_db, 0.0, 1e-9);
  EXPECT_NEAR(none.lag_ms, 0.0, 0.3);
  c.type = FilterKind::kMovingAverage;
  c.order = 15;
  const Figures ma = measure_and_print(c);
  // Linear phase: (n - 1) / 2 samples; |H(10 Hz)| = sin(pi f n T) / (n sin(pi f T)) = -0.33 dB.
  EXPECT_NEAR(ma.lag_ms, 7.0, 0.3);
  const double f = 10.0;
  const double h10 =
      std::sin(std::numbers::pi * f * 15e-3) / (15.0 * std::sin(std::numbers::pi * f * 1e-3));
  EXPECT_NEAR(ma.attenuation_db, 20.0 * std::log10(h10), 0.5);
  c.type = FilterKind::kButterworth;
  c.cutoff_hz = 4.0;
  const Figures bw = measure_and_print(c);
  // Group delay at low frequency sqrt(2) / (2 pi fc); |H(f)|^2 = 1 / (1 + (f/fc)^4) (-16 dB at
  // 10 Hz, -12.3 at 8, -19.1 at 12).
  EXPECT_NEAR(bw.lag_ms, 1e3 * std::numbers::sqrt2 / (2.0 * std::numbers::pi * 4.0), 6.0);
  EXPECT_LT(bw.attenuation_db, -12.0);
  EXPECT_GT(bw.attenuation_db, -19.5);
  // The adaptive canceller through the same VectorFilter (tremor_canceller_test has its targets).
  c = FilterConfig{};
  c.type = FilterKind::kTremorCanceller;
  const Figures tc = measure_and_print(c);
  EXPECT_LE(tc.attenuation_db, -20.0);
  EXPECT_LE(std::abs(tc.lag_ms), 2.0);
  EXPECT_LE(tc.rms_mm, 0.06);
}

// One Euro: the speed coefficient trades attenuation for lag. Speeds are in m/s, so beta is in
// Hz per (m/s): at 0.1 m/s a beta of 100 raises the cutoff by 10 Hz.
TEST(FilterTradeoff, OneEuroBetaTradesAttenuationForLag) {
  FilterConfig c;
  c.type = FilterKind::kOneEuro;
  c.min_cutoff_hz = 1.0;
  c.derivative_cutoff_hz = 1.0;
  Figures previous{};
  bool first = true;
  for (const double beta : {0.007, 10.0, 20.0, 50.0, 200.0}) {
    c.beta = beta;
    const Figures f = measure_and_print(c);
    if (!first) {
      EXPECT_LT(f.lag_ms, previous.lag_ms) << "beta " << beta;
      EXPECT_GT(f.attenuation_db, previous.attenuation_db) << "beta " << beta;
    }
    previous = f;
    first = false;
  }
}

}  // namespace
}  // namespace teleop::control
