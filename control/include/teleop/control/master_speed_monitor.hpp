#pragma once
// The master's speed judged over a sliding time window: a motion that stays under the per-sample
// jump threshold but is sustained (a ramp of 9 mm per 1 ms sample is 9 m/s) is still seen. The
// speed is the straight-line displacement from the newest sample back to the newest sample at
// least one window old, over the time between them. Fixed-size ring: no allocation at all.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Sliding-window speed monitor of a position signal (the master tip).
class MasterSpeedMonitor {
 public:
  /// Samples kept. With more samples than this in one window (a producer faster than
  /// kCapacity / window) the speed is judged over the last kCapacity samples.
  static constexpr std::size_t kCapacity = 256;

  /// `window_ns` [ns] > 0 and `limit_m_s` [m/s] > 0, both finite; throws ParameterError
  /// naming the bad argument.
  MasterSpeedMonitor(std::int64_t window_ns, double limit_m_s);

  /// The constructor's rules (fields "window_ns", "limit_m_s"); empty = ok.
  static std::vector<FieldIssue> validate(std::int64_t window_ns, double limit_m_s);

  /// Adds the sample `position` [m] taken at `t_ns` [ns] and returns the windowed speed [m/s].
  /// A sample not newer than the previous one, or not finite, is ignored (a non-finite one also
  /// clears the history). Until the history covers one window the speed is 0 (not judged).
  double update(std::int64_t t_ns, const Vector3& position) noexcept;

  /// Forgets every sample (the next window starts afresh).
  void reset() noexcept;

  /// Speed of the last update [m/s] (0 while the window is not covered).
  [[nodiscard]] double speed_m_s() const noexcept { return speed_m_s_; }
  /// True if the last speed is above the limit.
  [[nodiscard]] bool over_limit() const noexcept { return speed_m_s_ > limit_m_s_; }
  /// Time the last speed was judged over [ns] (0 while not covered).
  [[nodiscard]] std::int64_t span_ns() const noexcept { return span_ns_; }
  /// The configured window [ns].
  [[nodiscard]] std::int64_t window_ns() const noexcept { return window_ns_; }
  /// The configured limit [m/s].
  [[nodiscard]] double limit_m_s() const noexcept { return limit_m_s_; }

 private:
  struct Sample {
    std::int64_t t_ns{0};
    Vector3 position{Vector3::Zero()};
  };
  [[nodiscard]] const Sample& at(std::size_t i) const noexcept {
    return ring_[(head_ + i) % kCapacity];
  }

  std::int64_t window_ns_;
  double limit_m_s_;
  std::array<Sample, kCapacity> ring_{};
  std::size_t head_{0};  // index of the oldest sample
  std::size_t size_{0};
  double speed_m_s_{0.0};
  std::int64_t span_ns_{0};
};

}  // namespace teleop::control
