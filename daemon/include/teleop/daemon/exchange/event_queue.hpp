#pragma once
// The real-time side of logging: a lock-free SPSC ring of EventRecords plus a drop counter.
// Exactly one producer thread (the loop) may call push(); the logger thread is the consumer.
#include <atomic>
#include <cstddef>
#include <cstdint>

#include "teleop/daemon/exchange/event_record.hpp"
#include "teleop/hal/core/spsc_ring.hpp"

namespace teleop::daemon {

/// Events queued between the loop and LogService. 1024 slots ≈ 1 s of one event per cycle.
class EventQueue {
 public:
  /// Ring capacity [events].
  static constexpr std::size_t kCapacity = 1024;

  /// Producer: queues `event`; when the ring is full the event is dropped and counted.
  /// Wait-free, allocation-free, never blocks. Returns false when dropped.
  bool push(const EventRecord& event) noexcept {
    if (ring_.try_push(event)) {
      return true;
    }
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }

  /// Producer convenience: make_event() + push().
  bool emit(EventCode code, Severity severity, std::int64_t t_ns, std::string_view text = {},
            double a0 = 0.0, double a1 = 0.0, double a2 = 0.0, double a3 = 0.0) noexcept {
    return push(make_event(code, severity, t_ns, text, a0, a1, a2, a3));
  }

  /// Consumer: takes the oldest event; false when empty.
  bool pop(EventRecord& out) noexcept { return ring_.try_pop(out); }

  /// Events dropped because the ring was full (since construction).
  [[nodiscard]] std::uint64_t dropped() const noexcept {
    return dropped_.load(std::memory_order_relaxed);
  }

  /// Approximate number of queued events.
  [[nodiscard]] std::size_t size_approx() const noexcept { return ring_.size_approx(); }

 private:
  hal::SpscRing<EventRecord, kCapacity> ring_;
  std::atomic<std::uint64_t> dropped_{0};
};

}  // namespace teleop::daemon
