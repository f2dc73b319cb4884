#pragma once
// Injectable time source. The real daemon uses MonotonicClock (CLOCK_MONOTONIC, absolute
// clock_nanosleep); tests and --sim-time use SimClock, where sleeping advances time at once, so the
// same loop runs deterministically and faster than real time.
#include <atomic>
#include <cstdint>

namespace teleop::hal {

/// Nanoseconds on a monotonic time base.
using TimeNs = std::int64_t;

/// A monotonic clock with absolute sleep.
class Clock {
 public:
  virtual ~Clock() = default;
  /// Current time [ns].
  [[nodiscard]] virtual TimeNs now_ns() const noexcept = 0;
  /// Sleeps until the absolute time `deadline_ns` [ns]; returns at once if it is in the past.
  /// Real-time safe (no allocation, no lock).
  virtual void sleep_until_ns(TimeNs deadline_ns) noexcept = 0;
};

/// CLOCK_MONOTONIC with absolute clock_nanosleep (EINTR is retried).
class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] TimeNs now_ns() const noexcept override;
  void sleep_until_ns(TimeNs deadline_ns) noexcept override;
};

/// Simulated clock: time only moves by sleep_until_ns/advance/set. Thread-safe (atomic).
class SimClock final : public Clock {
 public:
  /// Starts at `start_ns` [ns].
  explicit SimClock(TimeNs start_ns = 0) noexcept : now_(start_ns) {}
  [[nodiscard]] TimeNs now_ns() const noexcept override {
    return now_.load(std::memory_order_acquire);
  }
  /// Jumps to `deadline_ns` when it is later than now.
  void sleep_until_ns(TimeNs deadline_ns) noexcept override;
  /// Moves time forward by `dt_ns` [ns].
  void advance_ns(TimeNs dt_ns) noexcept { now_.fetch_add(dt_ns, std::memory_order_acq_rel); }
  /// Sets the time [ns] (tests only; must not go backwards).
  void set_ns(TimeNs t_ns) noexcept { now_.store(t_ns, std::memory_order_release); }

 private:
  std::atomic<TimeNs> now_;
};

}  // namespace teleop::hal
