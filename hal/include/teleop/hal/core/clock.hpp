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
  /// Signature of an advance hook: `hook(context, now_ns)`.
  using AdvanceHook = void (*)(void* context, TimeNs now_ns);

  virtual ~Clock() = default;
  /// Current time [ns].
  [[nodiscard]] virtual TimeNs now_ns() const noexcept = 0;
  /// Sleeps until the absolute time `deadline_ns` [ns]; returns at once if it is in the past.
  /// Real-time safe (no allocation, no lock).
  virtual void sleep_until_ns(TimeNs deadline_ns) noexcept = 0;
  /// Registers `hook` to run after every time step, so a simulation hosted by the clock sees time
  /// move (not real-time: call before the loop starts). False when the clock steps nothing: a
  /// real clock's time moves by itself (MonotonicClock), or every slot is used (SimClock).
  virtual bool add_advance_hook(AdvanceHook /*hook*/, void* /*context*/) noexcept { return false; }
  /// Removes every hook registered with `context` (nothing on a clock that takes none).
  virtual void remove_advance_hooks(void* /*context*/) noexcept {}
};

/// CLOCK_MONOTONIC with absolute clock_nanosleep (EINTR is retried).
class MonotonicClock final : public Clock {
 public:
  [[nodiscard]] TimeNs now_ns() const noexcept override;
  void sleep_until_ns(TimeNs deadline_ns) noexcept override;
};

/// Simulated clock: time only moves by sleep_until_ns/advance_ns/set_ns. Reading is thread-safe.
///
/// Advance hooks make single-threaded deterministic simulation possible: after every time step the
/// clock calls each registered hook with the new time, so an in-process drive emulator or mock
/// master can process what happened up to that instant. Anything that waits (SDO client, enabling)
/// therefore waits by sleeping on the Clock in small steps, never on a condition or a socket.
class SimClock final : public Clock {
 public:
  /// Maximum number of advance hooks.
  static constexpr int kMaxHooks = 8;

  /// Starts at `start_ns` [ns].
  explicit SimClock(TimeNs start_ns = 0) noexcept : now_(start_ns) {}
  [[nodiscard]] TimeNs now_ns() const noexcept override {
    return now_.load(std::memory_order_acquire);
  }
  /// Jumps to `deadline_ns` when it is later than now, then runs the hooks.
  void sleep_until_ns(TimeNs deadline_ns) noexcept override;
  /// Moves time forward by `dt_ns` [ns], then runs the hooks.
  void advance_ns(TimeNs dt_ns) noexcept { sleep_until_ns(now_ns() + dt_ns); }
  /// Sets the time [ns] without running hooks (tests only; must not go backwards).
  void set_ns(TimeNs t_ns) noexcept { now_.store(t_ns, std::memory_order_release); }
  /// Registers a hook (not real-time: call before the loop starts). False when all slots are used.
  bool add_advance_hook(AdvanceHook hook, void* context) noexcept override;
  /// Removes every hook registered with `context`.
  void remove_advance_hooks(void* context) noexcept override;

 private:
  struct HookSlot {
    AdvanceHook hook{nullptr};
    void* context{nullptr};
  };
  std::atomic<TimeNs> now_;
  HookSlot hooks_[kMaxHooks]{};
  bool in_hook_{false};
};

}  // namespace teleop::hal
