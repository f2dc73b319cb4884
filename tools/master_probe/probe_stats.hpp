#pragma once
// Rate statistics of the master probe: from the (sequence, timestamp) pairs a poller observes.
#include <cmath>
#include <cstdint>

#include "teleop/hal/master/master_sample.hpp"

namespace teleop::tools {

/// Accumulates the samples seen by a poller: mean rate, interval jitter, stale/error counts.
class ProbeStats {
 public:
  /// Feeds one poll result.
  void add(const hal::MasterSample& s) noexcept {
    ++polls_;
    if (s.status == hal::MasterStatus::kStale) {
      ++stale_polls_;
    } else if (s.status == hal::MasterStatus::kError) {
      ++error_polls_;
    }
    if (s.status == hal::MasterStatus::kNotStarted || s.sequence == last_seq_) {
      return;
    }
    if (have_first_) {
      // Mean interval per sample over the span since the last new sequence seen.
      const double dt_s = static_cast<double>(s.timestamp_ns - last_ts_) * 1e-9 /
                          static_cast<double>(s.sequence - last_seq_);
      ++n_;
      const double d = dt_s - mean_dt_s_;
      mean_dt_s_ += d / static_cast<double>(n_);
      m2_ += d * (dt_s - mean_dt_s_);
      missed_ += s.sequence - last_seq_ - 1;
    } else {
      have_first_ = true;
      first_seq_ = s.sequence;
      first_ts_ = s.timestamp_ns;
    }
    last_seq_ = s.sequence;
    last_ts_ = s.timestamp_ns;
  }
  /// Mean sample rate [Hz] over everything seen (0 before two samples).
  [[nodiscard]] double mean_rate_hz() const noexcept {
    if (last_ts_ <= first_ts_) {
      return 0.0;
    }
    return static_cast<double>(last_seq_ - first_seq_) /
           (static_cast<double>(last_ts_ - first_ts_) * 1e-9);
  }
  /// Standard deviation of the observed sample interval [s].
  [[nodiscard]] double jitter_s() const noexcept {
    return n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0;
  }
  /// Polls that returned a stale sample.
  [[nodiscard]] std::uint64_t stale_polls() const noexcept { return stale_polls_; }
  /// Polls that returned an error sample.
  [[nodiscard]] std::uint64_t error_polls() const noexcept { return error_polls_; }
  /// Polls in total.
  [[nodiscard]] std::uint64_t polls() const noexcept { return polls_; }
  /// Samples produced but never seen by the poller (sequence gaps).
  [[nodiscard]] std::uint64_t missed() const noexcept { return missed_; }
  /// Samples produced in the observed span.
  [[nodiscard]] std::uint64_t samples() const noexcept {
    return have_first_ ? last_seq_ - first_seq_ + 1 : 0;
  }

 private:
  std::uint64_t polls_{0};
  std::uint64_t stale_polls_{0};
  std::uint64_t error_polls_{0};
  std::uint64_t missed_{0};
  std::uint64_t n_{0};
  double mean_dt_s_{0.0};
  double m2_{0.0};
  bool have_first_{false};
  std::uint64_t first_seq_{0};
  std::uint64_t last_seq_{0};
  hal::TimeNs first_ts_{0};
  hal::TimeNs last_ts_{0};
};

}  // namespace teleop::tools
