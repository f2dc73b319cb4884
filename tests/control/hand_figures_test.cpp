// The tremor and latency figures of every shipped master filter, with and without servo latency
// compensation, through the whole control path (hand_loop.hpp: controller at 1 kHz, k = 1,
// commanded feedback, PUMA-like arm on the paper's servo plants), judged against the generated
// hand's ground truth the controller never sees. One command prints the table of
// docs/performance.md ("Tremor and latency against the hand"):
//   ./build/tests/control/control_hand_figures_test
// and the test holds the shipped default (tremor_canceller, compensation on) to the targets.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "hand_loop.hpp"

namespace teleop::control {
namespace {

/// One row of the table.
struct Row {
  double attenuation_db{0.0};   ///< tremor 8-12 Hz, commanded slave vs master, after 1 s [dB]
  double lag_ms{0.0};           ///< commanded slave vs voluntary, least-squares delay [ms]
  double measured_lag_ms{0.0};  ///< measured slave vs voluntary [ms]
  double command_rms_mm{0.0};   ///< commanded slave vs voluntary, rms [mm]
  double measured_rms_mm{0.0};  ///< measured slave vs voluntary, rms [mm]
  double overshoot_mm{0.0};     ///< commanded slave past the stop of a 20 mm min-jerk reach [mm]
  double measured_overshoot_mm{0.0};  ///< measured slave past it [mm]
  double fast_overshoot_mm{0.0};      ///< commanded slave past a 20 mm reach in 0.25 s [mm]
  double converge_s{-1.0};        ///< from this long after onset on, tremor residual <= -20 dB [s]
  double worst_window_db{0.0};    ///< worst 0.5 s window of the residual from 1 s after onset [dB]
  double rest_added_mm{0.0};      ///< commanded slave vs a still hand without tremor, rms [mm]
  double paper_max_mm{0.0};       ///< measured vs hand, paper scenarios at <= 100 mm/s, max [mm]
  double paper_cold_max_mm{0.0};  ///< the same with the filter started at engagement [mm]
};

TeleopControllerConfig config_of(const FilterConfig& filter, double latency_s) {
  TeleopControllerConfig c = test::paper_config(1.0, latency_s, FeedbackSource::kCommanded);
  c.filters.master = filter;
  return c;
}

/// Tremor, lag and rms: three generated 10 s hands (seeds first_seed..first_seed + 2), engaged
/// after 1 s (the filter runs from the start), figures from 0.2 s after engagement.
void hand_figures(const TeleopControllerConfig& c, Row& row, unsigned first_seed = 1) {
  constexpr int kSeeds = 3;
  for (unsigned seed = first_seed; seed < first_seed + kSeeds; ++seed) {
    test::TremorSpec spec;
    spec.seed = seed;
    const test::HandRecording rec = test::make_hand_recording(10.0, spec);
    const test::HandLoopTrace tr = test::run_hand_loop(c, rec, 1000);
    const test::HandLoopFigures f = test::hand_loop_figures(tr, rec.rate_hz, 1200);
    row.attenuation_db += f.attenuation_db / kSeeds;
    row.lag_ms += f.lag_ms / kSeeds;
    row.measured_lag_ms += f.measured_lag_ms / kSeeds;
    row.command_rms_mm += f.command_rms_mm / kSeeds;
    row.measured_rms_mm += f.measured_rms_mm / kSeeds;
  }
}

/// The largest excursions past the stop of a 20 mm reach along x in `duration_s` (minimum jerk),
/// then still; quantised like the Omni, no tremor: {commanded, measured} [mm].
std::pair<double, double> reach_overshoot(const TeleopControllerConfig& c, double duration_s) {
  test::HandRecording rec;
  constexpr double kReach = 0.02;
  for (int k = 0; k < 2000; ++k) {
    const double t = std::clamp((k / rec.rate_hz - 0.6) / duration_s, 0.0, 1.0);
    const double x = kReach * t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
    rec.voluntary.emplace_back(x, 0.0, 0.0);
    rec.tremor.emplace_back(Vector3::Zero());
    rec.measured.emplace_back(0.055e-3 * std::round(x / 0.055e-3), 0.0, 0.0);
  }
  const test::HandLoopTrace tr = test::run_hand_loop(c, rec, 200);
  const double stop = tr.voluntary.back().x();
  std::pair<double, double> out{0.0, 0.0};
  for (std::size_t k = 0; k < tr.commanded.size(); ++k) {
    out.first = std::max(out.first, (tr.commanded[k].x() - stop) * 1e3);
    out.second = std::max(out.second, (tr.measured[k].x() - stop) * 1e3);
  }
  return out;
}

/// The reach (20 mm in 0.4 s) and a fast one (0.25 s, up to 150 mm/s).
void reach_figures(const TeleopControllerConfig& c, Row& row) {
  std::tie(row.overshoot_mm, row.measured_overshoot_mm) = reach_overshoot(c, 0.4);
  row.fast_overshoot_mm = reach_overshoot(c, 0.25).first;
}

/// A still hand (5 um sensor noise, no quantization), tremor from 3 s on; engaged at 0.5 s.
void onset_figures(const TeleopControllerConfig& c, Row& row) {
  test::TremorSpec spec;
  spec.onset_s = 3.0;
  spec.quantum_m = 0.0;
  spec.noise_m = 5e-6;
  const test::HandRecording rec = test::make_hand_recording(6.0, spec, false);
  const test::HandLoopTrace tr = test::run_hand_loop(c, rec, 500);
  double added = 0.0;
  for (std::size_t k = 1000; k < 3000; ++k) {
    added += (tr.commanded[k] - tr.voluntary[k]).squaredNorm();
  }
  row.rest_added_mm = std::sqrt(added / 2000.0) * 1e3;
  // Tremor residual (commanded slave vs voluntary) relative to the tremor, over [from, to).
  auto residual_db = [&](std::size_t from, std::size_t to) {
    double res = 0.0;
    double trem = 0.0;
    for (std::size_t k = from; k < to; ++k) {
      res += (tr.commanded[k] - tr.voluntary[k]).squaredNorm();
      trem += rec.tremor[k].squaredNorm();
    }
    return 10.0 * std::log10(res / trem);
  };
  // Converged: the earliest time after the onset (0.1 s steps) from which to the end of the run
  // (at least 0.5 s) the residual is <= -20 dB; the tremor then stays attenuated by the target.
  const std::size_t end = tr.commanded.size();
  constexpr std::size_t kOnset = 3000;
  for (std::size_t w = kOnset; w + 500 <= end; w += 100) {
    if (residual_db(w, end) <= -20.0) {
      row.converge_s = static_cast<double>(w - kOnset) / rec.rate_hz;
      break;
    }
  }
  row.worst_window_db = -100.0;
  for (std::size_t w = kOnset + 1000; w + 500 <= end; w += 100) {
    row.worst_window_db = std::max(row.worst_window_db, residual_db(w, w + 500));
  }
}

/// The paper's scenarios at k = 0.5 / 1 / 5 (no tremor): the largest measured error vs the hand
/// where the slave moves at <= 100 mm/s, from 0.1 s after engagement. As in the daemon (the
/// master filter runs while the clutch is out) the filter has seen the hand for 0.5 s before the
/// engagement; `cold`: it starts at the engagement instead, on a hand already at full speed (a
/// velocity step no hand makes).
double paper_max(const FilterConfig& filter, double latency_s, bool cold) {
  const double lead_in_s = cold ? 0.0 : 0.5;
  const auto engage_at = static_cast<std::size_t>(lead_in_s * 1000.0);
  double worst = 0.0;
  for (const auto& traj : test::paper_trajectories()) {
    const test::HandRecording rec = test::as_recording(traj, lead_in_s);
    for (const double k : {0.5, 1.0, 5.0}) {
      TeleopControllerConfig c = test::paper_config(k, latency_s, FeedbackSource::kCommanded);
      c.filters.master = filter;
      const test::HandLoopTrace tr = test::run_hand_loop(c, rec, engage_at);
      if (test::max_speed_mm_s(tr) <= 100.0) {
        worst = std::max(worst,
                         test::hand_loop_figures(tr, rec.rate_hz, engage_at + 100).measured_max_mm);
      }
    }
  }
  return worst;
}

Row measure(const FilterConfig& filter, double latency_s) {
  Row row;
  const TeleopControllerConfig c = config_of(filter, latency_s);
  hand_figures(c, row);
  reach_figures(c, row);
  onset_figures(c, row);
  row.paper_max_mm = paper_max(filter, latency_s, false);
  row.paper_cold_max_mm = paper_max(filter, latency_s, true);
  return row;
}

/// The servo path's latency [s], identified from an uncompensated run (no filter, cone, k = 1).
double servo_latency_s() {
  const test::HandLoopTrace probe = test::run_hand_loop(
      config_of(FilterConfig{}, 0.0), test::as_recording(test::paper_trajectories()[2]));
  return test::identified_plant_latency(probe, 1000.0);
}

TEST(HandFigures, EveryShippedFilterWithAndWithoutCompensation) {
  const double latency_s = servo_latency_s();
  std::printf("servo latency identified from an uncompensated run: %.3f ms\n\n", latency_s * 1e3);
  std::printf(
      "| filter | compensation | tremor 8-12 Hz [dB] | lag cmd / meas [ms] | rms vs voluntary "
      "cmd / meas [mm] | reach 20 mm in 0.4 s, overshoot cmd / meas [mm] | in 0.25 s, cmd [mm] | "
      "converged after onset [s] | worst 0.5 s after 1 s [dB] | added at rest [mm] | paper max "
      "meas vs hand [mm] | the same, filter started at engagement [mm] |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::printf(
      "| **target** | | <= -20 | <= 2 (canceller) | <= 0.06 | <= 0.1 | | <= 1 | | <= 0.01 | "
      "<= 0.1 (on) | |\n");
  std::vector<FilterConfig> filters(5);
  filters[1].type = FilterKind::kMovingAverage;
  filters[1].order = 15;
  filters[2].type = FilterKind::kButterworth;
  filters[2].cutoff_hz = 4.0;
  filters[3].type = FilterKind::kOneEuro;
  filters[4].type = FilterKind::kTremorCanceller;
  Row canceller_off;
  Row canceller_on;
  for (const FilterConfig& f : filters) {
    for (const bool on : {false, true}) {
      const Row r = measure(f, on ? latency_s : 0.0);
      std::printf(
          "| %s | %s | %.1f | %.2f / %.2f | %.4f / %.4f | %.4f / %.4f | %.3f | %s | %.1f | %.4f | "
          "%.4f | %.4f |\n",
          test::filter_label(f).c_str(), on ? "on" : "off", r.attenuation_db, r.lag_ms,
          r.measured_lag_ms, r.command_rms_mm, r.measured_rms_mm, r.overshoot_mm,
          r.measured_overshoot_mm, r.fast_overshoot_mm,
          r.converge_s < 0.0 ? "never" : (std::to_string(r.converge_s).substr(0, 3)).c_str(),
          r.worst_window_db, r.rest_added_mm, r.paper_max_mm, r.paper_cold_max_mm);
      if (f.type == FilterKind::kTremorCanceller) {
        (on ? canceller_on : canceller_off) = r;
      }
    }
  }
  std::printf("\ntremor passed with compensation on vs off (canceller): %+.2f dB\n",
              canceller_on.attenuation_db - canceller_off.attenuation_db);
  // The shipped default against the targets. The canceller's own lag and the commanded
  // slave's error are judged without compensation (with it the command leads the hand by the
  // latency on purpose); the measured slave with it.
  EXPECT_LE(canceller_on.attenuation_db, -20.0);
  EXPECT_LE(std::abs(canceller_off.lag_ms), 2.0);
  EXPECT_LE(canceller_off.command_rms_mm, 0.06);
  EXPECT_LE(canceller_on.measured_rms_mm, 0.06);
  EXPECT_LE(std::abs(canceller_on.measured_lag_ms), 1.0);
  EXPECT_LE(canceller_on.attenuation_db, canceller_off.attenuation_db + 1.0);
  EXPECT_LE(canceller_on.rest_added_mm, 0.01);
  EXPECT_LE(canceller_on.paper_max_mm, 0.1);
  EXPECT_GE(canceller_on.converge_s, 0.0);
  EXPECT_LE(canceller_on.converge_s, 1.0);
  EXPECT_LE(canceller_off.overshoot_mm, 0.1);
  EXPECT_LE(canceller_on.overshoot_mm, 0.1);
  EXPECT_LE(canceller_on.fast_overshoot_mm, 0.1);
  EXPECT_LE(canceller_on.measured_overshoot_mm, 0.1);
  // Not targets of the issue, guarded at today's figures: the worst half second after convergence
  // (the drifting tremor) and the engagement on a hand already at full speed.
  EXPECT_LE(canceller_on.worst_window_db, -18.0);
  EXPECT_LE(canceller_on.paper_cold_max_mm, 0.1);
}

// The same tremor figures on twelve other generated hands (seeds 4-15, in fours of three): the
// targets above hold on every group. Reported in docs/performance.md.
TEST(HandFigures, TheCancellerOnOtherGeneratedHands) {
  std::printf(
      "| hands (seeds) | tremor 8-12 Hz off / on [dB] | rms cmd vs voluntary, off [mm] | rms meas "
      "vs voluntary, on [mm] |\n|---|---|---|---|\n");
  FilterConfig f;
  f.type = FilterKind::kTremorCanceller;
  const double latency_s = servo_latency_s();
  double worst_db = -100.0;
  double worst_rms = 0.0;
  for (const unsigned first : {4U, 7U, 10U, 13U}) {
    Row off;
    Row on;
    hand_figures(config_of(f, 0.0), off, first);
    hand_figures(config_of(f, latency_s), on, first);
    std::printf("| %u-%u | %.1f / %.1f | %.4f | %.4f |\n", first, first + 2, off.attenuation_db,
                on.attenuation_db, off.command_rms_mm, on.measured_rms_mm);
    worst_db = std::max(worst_db, on.attenuation_db);
    worst_rms = std::max({worst_rms, off.command_rms_mm, on.measured_rms_mm});
  }
  EXPECT_LE(worst_db, -20.0);
  EXPECT_LE(worst_rms, 0.06);
}

}  // namespace
}  // namespace teleop::control
