#include "hil_track_judge.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace teleop::hil {

std::vector<bool> disturbed_cycles(const std::vector<TrackCycle>& run, const TrackLimits& limits) {
  std::vector<bool> out(run.size(), false);
  int left = 0;  // cycles still disturbed by the last late wake-up
  for (std::size_t k = 0; k < run.size(); ++k) {
    if (run[k].late_ns > limits.late_ns) {
      left = limits.quiet_window;
    }
    out[k] = left > 0;
    left = std::max(0, left - 1);
  }
  return out;
}

TrackVerdict judge_track(const std::vector<TrackCycle>& run, const TrackLimits& limits) {
  TrackVerdict v;
  const std::vector<bool> disturbed = disturbed_cycles(run, limits);
  const auto joints = static_cast<std::size_t>(limits.joints);
  const auto from = static_cast<std::size_t>(std::max(limits.judge_from_cycle, 1));
  for (std::size_t k = 0; k < run.size(); ++k) {
    v.disturbed_cycles += disturbed[k] ? 1 : 0;
    for (std::size_t j = 0; j < joints; ++j) {
      v.fresh.at(j) += run[k].fresh.at(j) ? 1 : 0;
      if (k < from) {
        continue;
      }
      // The position read in cycle k was sampled at the SYNC of cycle k - 1, after that cycle's
      // target went out.
      const double error = std::abs(run[k].measured.at(j) - run[k - 1].target.at(j));
      if (!run[k].fresh.at(j)) {
        v.worst_stale_error = std::max(v.worst_stale_error, error);
      } else if (disturbed[k]) {
        v.worst_disturbed_error = std::max(v.worst_disturbed_error, error);
      } else {
        v.worst_error = std::max(v.worst_error, error);
        ++v.judged.at(j);
      }
    }
  }
  v.residual = 1e9;
  for (int lag = 0; lag <= limits.max_lag; ++lag) {
    const auto l = static_cast<std::size_t>(lag);
    double worst = 0.0;
    for (std::size_t k = from; k + l < run.size(); ++k) {
      const TrackCycle& m = run[k + l];
      if (disturbed[k + l]) {
        continue;  // the window reaches back max_lag cycles, so the pair spans no stall
      }
      for (std::size_t j = 0; j < joints; ++j) {
        if (m.fresh.at(j)) {
          worst = std::max(worst, std::abs(m.measured.at(j) - run[k].target.at(j)));
        }
      }
    }
    if (worst < v.residual) {
      v.residual = worst;
      v.best_lag = lag;
    }
  }
  return v;
}

}  // namespace teleop::hil
