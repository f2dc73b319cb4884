#pragma once
// Fixed-bin histogram of durations for the loop's timing statistics (wake-up latency, compute
// time): 1 µs bins up to 1 ms, 10 µs bins up to 10 ms, one overflow bin; the exact maximum is kept.
// add() is O(1), allocation-free and lock-free (single writer: the loop); percentiles walk the
// bins (~2000), so the loop computes them every few hundred cycles, not every cycle.
#include <array>
#include <cstdint>

namespace teleop::daemon {

/// Histogram of durations [ns] with percentile read-out [µs].
class TimingHistogram {
 public:
  /// Number of bins (fine + coarse + overflow).
  static constexpr int kBins = 1000 + 900 + 1;

  /// Records one duration [ns] (negative values count as 0).
  void add(std::int64_t duration_ns) noexcept;
  /// Value below which `fraction` (0..1) of the samples lie [µs] (upper edge of the bin; the
  /// overflow bin reports the maximum). 0 when empty.
  [[nodiscard]] double percentile_us(double fraction) const noexcept;
  /// Largest recorded duration [µs].
  [[nodiscard]] double max_us() const noexcept { return static_cast<double>(max_ns_) / 1000.0; }
  /// Number of samples.
  [[nodiscard]] std::uint64_t count() const noexcept { return count_; }
  /// Forgets every sample.
  void clear() noexcept;

 private:
  static int bin_of(std::int64_t ns) noexcept;
  static double upper_edge_us(int bin) noexcept;
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t count_{0};
  std::int64_t max_ns_{0};
};

}  // namespace teleop::daemon
