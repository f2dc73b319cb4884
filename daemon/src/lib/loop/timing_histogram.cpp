#include "teleop/daemon/loop/timing_histogram.hpp"

#include <cmath>

namespace teleop::daemon {
namespace {
constexpr int kFineBins = 1000;   // 1 µs each: 0..1 ms
constexpr int kCoarseBins = 900;  // 10 µs each: 1..10 ms
constexpr std::int64_t kFineNs = 1000;
constexpr std::int64_t kCoarseNs = 10000;
}  // namespace

int TimingHistogram::bin_of(std::int64_t ns) noexcept {
  if (ns < 0) {
    ns = 0;
  }
  if (ns < kFineBins * kFineNs) {
    return static_cast<int>(ns / kFineNs);
  }
  const std::int64_t coarse = (ns - kFineBins * kFineNs) / kCoarseNs;
  if (coarse < kCoarseBins) {
    return kFineBins + static_cast<int>(coarse);
  }
  return kBins - 1;
}

double TimingHistogram::upper_edge_us(int bin) noexcept {
  if (bin < kFineBins) {
    return static_cast<double>(bin + 1);
  }
  return static_cast<double>(kFineBins) + static_cast<double>(bin - kFineBins + 1) * 10.0;
}

void TimingHistogram::add(std::int64_t duration_ns) noexcept {
  const int b = bin_of(duration_ns);
  ++bins_[static_cast<std::size_t>(b)];
  ++count_;
  if (duration_ns > max_ns_) {
    max_ns_ = duration_ns;
  }
}

double TimingHistogram::percentile_us(double fraction) const noexcept {
  if (count_ == 0) {
    return 0.0;
  }
  if (fraction < 0.0) {
    fraction = 0.0;
  }
  if (fraction > 1.0) {
    fraction = 1.0;
  }
  // Smallest bin whose cumulative count reaches ceil(fraction * count).
  auto rank = static_cast<std::uint64_t>(std::ceil(fraction * static_cast<double>(count_)));
  if (rank == 0) {
    rank = 1;
  }
  std::uint64_t cum = 0;
  for (int b = 0; b < kBins; ++b) {
    cum += bins_[static_cast<std::size_t>(b)];
    if (cum >= rank) {
      const double edge = b == kBins - 1 ? max_us() : upper_edge_us(b);
      return edge < max_us() ? edge : max_us();
    }
  }
  return max_us();
}

void TimingHistogram::clear() noexcept {
  bins_.fill(0);
  count_ = 0;
  max_ns_ = 0;
}

}  // namespace teleop::daemon
