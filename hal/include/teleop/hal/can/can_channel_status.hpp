#pragma once
// The error state and counters every CanChannel keeps: one implementation for SocketCanChannel and
// InMemoryEndpoint. All members are atomics, so the loop thread updates them while any thread reads
// bus_state()/counters(); take_errors() is for one consumer.
#include <atomic>
#include <cstdint>

#include "teleop/hal/can/can_channel.hpp"

namespace teleop::hal {

/// Controller state, accumulated error flags and counters of one channel (lock-free).
class CanChannelStatus {
 public:
  /// Current controller state.
  [[nodiscard]] BusState state() const noexcept { return state_.load(std::memory_order_acquire); }
  /// True while the controller is bus-off (nothing may be sent).
  [[nodiscard]] bool bus_off() const noexcept { return state() == BusState::kBusOff; }
  /// Sets the controller state and returns the previous one.
  BusState exchange_state(BusState state) noexcept {
    return state_.exchange(state, std::memory_order_acq_rel);
  }
  /// Adds error flags (CanErrorFlags).
  void raise(std::uint32_t flags) noexcept { errors_.fetch_or(flags, std::memory_order_acq_rel); }
  /// Returns the flags raised since the last call and clears them.
  std::uint32_t take_errors() noexcept { return errors_.exchange(0, std::memory_order_acq_rel); }

  /// Counts `n` frames handed to the bus.
  void count_sent(std::uint64_t n = 1) noexcept { sent_.fetch_add(n, std::memory_order_relaxed); }
  /// Counts `n` data frames delivered to the user.
  void count_received(std::uint64_t n = 1) noexcept {
    received_.fetch_add(n, std::memory_order_relaxed);
  }
  /// Counts `n` frames lost on receive.
  void count_dropped(std::uint64_t n = 1) noexcept {
    dropped_.fetch_add(n, std::memory_order_relaxed);
  }
  /// Counts one send refused because the transmit queue was full.
  void count_tx_queue_full() noexcept { tx_queue_full_.fetch_add(1, std::memory_order_relaxed); }
  /// Counts one error frame.
  void count_error_frame() noexcept { error_frames_.fetch_add(1, std::memory_order_relaxed); }

  /// Snapshot of the counters (each read atomically, not all at one instant).
  [[nodiscard]] CanCounters counters() const noexcept {
    CanCounters c;
    c.sent = sent_.load(std::memory_order_relaxed);
    c.received = received_.load(std::memory_order_relaxed);
    c.dropped = dropped_.load(std::memory_order_relaxed);
    c.tx_queue_full = tx_queue_full_.load(std::memory_order_relaxed);
    c.error_frames = error_frames_.load(std::memory_order_relaxed);
    return c;
  }

 private:
  std::atomic<BusState> state_{BusState::kErrorActive};
  std::atomic<std::uint32_t> errors_{0};
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> tx_queue_full_{0};
  std::atomic<std::uint64_t> error_frames_{0};
};

}  // namespace teleop::hal
