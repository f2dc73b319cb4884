#pragma once
// The loop's timing statistics as RtLoop summarises them and the status snapshot carries them.
#include <cstdint>

namespace teleop::daemon {

/// Percentiles of one timing quantity [µs].
struct TimingStats {
  double p50_us{0.0};  ///< median [µs]
  double p99_us{0.0};  ///< 99th percentile [µs]
  double max_us{0.0};  ///< maximum [µs]
};

/// Loop timing statistics since start.
struct LoopStats {
  std::uint64_t cycles{0};     ///< completed cycles
  std::uint64_t overruns{0};   ///< cycles that missed their deadline
  double period_us{1000.0};    ///< configured period [µs]
  TimingStats wake_latency{};  ///< wake-up latency after the absolute deadline [µs]
  TimingStats compute{};       ///< compute time of one cycle [µs]
  /// Master sample age when the cycle's targets were sent (sample timestamp -> send) [µs].
  TimingStats sample_age{};
  std::uint64_t sample_age_count{0};  ///< cycles that sent targets from a valid sample
  /// Wake-to-wake gaps longer than the master's stale age (the loop was blind; TeleopApp).
  std::uint64_t stalls{0};
  double longest_stall_ms{0.0};  ///< the longest such gap [ms]
};

}  // namespace teleop::daemon
