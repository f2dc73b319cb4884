#pragma once
// The path of the operator's commands from the control server (one producer thread) to the 1 kHz
// loop (one consumer), lock-free and allocation-free:
//
// - a command lane: an SPSC ring plus one claim word for the command in flight. The server
//   submits a command (claim = pending), the loop takes it (pending -> taken) before it applies
//   it, the server withdraws it when it gives up (pending -> withdrawn). Exactly one of take and
//   withdraw succeeds (compare-and-swap), so a command the client was told failed or timed out is
//   never applied later; a command the loop took is always answered. The loop drops (pending ->
//   dropped) whatever is queued when it (re)starts taking commands: nothing crosses start-up, a
//   fault reset or a stop.
// - a stop lane: a counter of disengage requests that no queue, in-flight command or client can
//   block; the loop acts on a new value in the next cycle and publishes the value it acted on.
// - whether the loop takes commands at all (it does not during start-up, a fault reset or the
//   shutdown): the server refuses loop commands then instead of queueing them.
#include <atomic>
#include <cstdint>

#include "teleop/daemon/exchange/control_command.hpp"

namespace teleop::daemon {

/// What became of the command in flight.
enum class ClaimState : std::uint8_t {
  kPending = 0,    ///< submitted, not yet taken
  kTaken = 1,      ///< the loop took it: it is applied and answered (command_ack_id)
  kWithdrawn = 2,  ///< the server gave up on it: never applied
  kDropped = 3,    ///< the loop discarded it unapplied (it stopped or restarted taking commands)
};

/// Lower-case name of a claim state ("pending", "taken", "withdrawn", "dropped").
[[nodiscard]] const char* to_string(ClaimState state) noexcept;

/// Server -> loop commands, the stop lane and the loop's readiness. Shared by both threads.
class CommandChannel {
 public:
  // ---- server side (one thread) ----
  /// Queues `command` (its id > 0, increasing, < 2^62) as the one in flight; false if the ring is
  /// full (then nothing is in flight). The caller submits the next only when this one is
  /// answered (taken and acknowledged, withdrawn or dropped).
  bool submit(const ControlCommand& command) noexcept;
  /// Gives up on command `id`: true if it will never be applied (it was pending, or the loop had
  /// dropped it), false if the loop took it (then it is applied and will be acknowledged).
  bool withdraw(std::uint64_t id) noexcept;
  /// The state of command `id` (kWithdrawn for an id that is not the one in flight).
  [[nodiscard]] ClaimState state_of(std::uint64_t id) const noexcept;
  /// Asks the loop to disengage; returns the request's sequence number (the loop publishes the
  /// last one it acted on as StatusSnapshot::stop_ack).
  std::uint64_t request_stop() noexcept;
  /// Whether the loop takes commands now (false during start-up, a fault reset, the shutdown).
  [[nodiscard]] bool accepting() const noexcept {
    return accepting_.load(std::memory_order_acquire);
  }

  // ---- loop side (one thread) ----
  /// Takes the next command that is still pending into `out`; commands withdrawn meanwhile are
  /// skipped. RT-safe.
  bool take(ControlCommand& out) noexcept;
  /// The loop starts (true) or stops (false) taking commands. Both drop every command queued
  /// (each becomes kDropped), so no command crosses a start-up, a fault reset or a stop; the loop
  /// also catches up with the stop lane when it starts (stop_requests()). RT-safe.
  void set_accepting(bool accepting) noexcept;
  /// The stop requests so far (compare with the last one acted on).
  [[nodiscard]] std::uint64_t stop_requests() const noexcept {
    return stop_requests_.load(std::memory_order_acquire);
  }
  /// Drops every queued command unapplied (each becomes kDropped). RT-safe.
  void drop_queued() noexcept;

  /// The ring itself (tests; production code uses submit/take).
  [[nodiscard]] ControlCommandRing& ring() noexcept { return ring_; }

 private:
  static constexpr std::uint64_t kStateBits = 2;
  static constexpr std::uint64_t kStateMask = (1U << kStateBits) - 1U;
  static std::uint64_t word(std::uint64_t id, ClaimState s) noexcept {
    return (id << kStateBits) | static_cast<std::uint64_t>(s);
  }

  ControlCommandRing ring_;
  std::atomic<std::uint64_t> claim_{0};  ///< (id << 2) | ClaimState of the command in flight
  std::atomic<std::uint64_t> stop_requests_{0};
  std::atomic<bool> accepting_{false};
};

}  // namespace teleop::daemon
