// The command channel: the claim word of the command in flight, the stop lane, readiness.
#include "teleop/daemon/exchange/command_channel.hpp"

namespace teleop::daemon {

const char* to_string(ClaimState state) noexcept {
  switch (state) {
    case ClaimState::kPending:
      return "pending";
    case ClaimState::kTaken:
      return "taken";
    case ClaimState::kWithdrawn:
      return "withdrawn";
    case ClaimState::kDropped:
      return "dropped";
  }
  return "?";
}

bool CommandChannel::submit(const ControlCommand& command) noexcept {
  // The claim is set before the push: the loop never sees a command whose claim is not its own.
  claim_.store(word(command.id, ClaimState::kPending), std::memory_order_release);
  if (!ring_.try_push(command)) {
    claim_.store(word(command.id, ClaimState::kWithdrawn), std::memory_order_release);
    return false;
  }
  return true;
}

bool CommandChannel::withdraw(std::uint64_t id) noexcept {
  std::uint64_t expected = word(id, ClaimState::kPending);
  if (claim_.compare_exchange_strong(expected, word(id, ClaimState::kWithdrawn),
                                     std::memory_order_acq_rel)) {
    return true;
  }
  return expected != word(id, ClaimState::kTaken);
}

ClaimState CommandChannel::state_of(std::uint64_t id) const noexcept {
  const std::uint64_t w = claim_.load(std::memory_order_acquire);
  if ((w >> kStateBits) != id) {
    return ClaimState::kWithdrawn;
  }
  return static_cast<ClaimState>(w & kStateMask);
}

std::uint64_t CommandChannel::request_stop() noexcept {
  return stop_requests_.fetch_add(1, std::memory_order_acq_rel) + 1;
}

bool CommandChannel::take(ControlCommand& out) noexcept {
  ControlCommand c;
  while (ring_.try_pop(c)) {
    std::uint64_t expected = word(c.id, ClaimState::kPending);
    if (claim_.compare_exchange_strong(expected, word(c.id, ClaimState::kTaken),
                                       std::memory_order_acq_rel)) {
      out = c;
      return true;
    }
    // Withdrawn by the server (or superseded): never applied.
  }
  return false;
}

void CommandChannel::drop_queued() noexcept {
  ControlCommand c;
  while (ring_.try_pop(c)) {
    std::uint64_t expected = word(c.id, ClaimState::kPending);
    (void)claim_.compare_exchange_strong(expected, word(c.id, ClaimState::kDropped),
                                         std::memory_order_acq_rel);
  }
}

void CommandChannel::set_accepting(bool accepting) noexcept {
  if (accepting) {
    drop_queued();
  }
  accepting_.store(accepting, std::memory_order_release);
  if (!accepting) {
    drop_queued();  // what arrived while it was still accepting
  }
}

}  // namespace teleop::daemon
