// Windowed per-key rate limiting (see log_rate_limiter.hpp).
#include "teleop/daemon/log_rate_limiter.hpp"

namespace teleop::daemon {

RateLimiter::Verdict RateLimiter::admit(std::uint64_t key, std::int64_t now_ns) noexcept {
  Verdict verdict;
  if (config_.window_ns <= 0) {
    return verdict;
  }
  const std::uint32_t burst = config_.burst == 0 ? 1U : config_.burst;
  Slot* slot = nullptr;
  Slot* free_slot = nullptr;
  Slot* oldest = &slots_[0];
  for (auto& s : slots_) {
    if (s.used && s.key == key) {
      slot = &s;
      break;
    }
    if (!s.used && free_slot == nullptr) {
      free_slot = &s;
    }
    if (s.used && s.window_start_ns < oldest->window_start_ns) {
      oldest = &s;
    }
  }
  if (slot != nullptr && now_ns - slot->window_start_ns >= config_.window_ns) {
    // The window of this key is over: report what it held back and start a new one.
    if (slot->suppressed > 0) {
      verdict.summary = {slot->key, slot->suppressed, config_.window_ns};
    }
    *slot = Slot{true, key, now_ns, 0, 0};
  }
  if (slot == nullptr) {
    if (free_slot == nullptr) {
      // Table full: evict the oldest window, reporting its pending count.
      if (oldest->suppressed > 0) {
        verdict.summary = {oldest->key, oldest->suppressed, config_.window_ns};
      }
      free_slot = oldest;
    }
    slot = free_slot;
    *slot = Slot{true, key, now_ns, 0, 0};
  }
  if (slot->passed < burst) {
    ++slot->passed;
    verdict.pass = true;
  } else {
    ++slot->suppressed;
    ++suppressed_total_;
    verdict.pass = false;
  }
  return verdict;
}

bool RateLimiter::next_expired(std::int64_t now_ns, RateLimitSummary& out) noexcept {
  for (auto& s : slots_) {
    if (s.used && now_ns - s.window_start_ns >= config_.window_ns) {
      const bool due = s.suppressed > 0;
      if (due) {
        out = {s.key, s.suppressed, config_.window_ns};
      }
      s = Slot{};
      if (due) {
        return true;
      }
    }
  }
  return false;
}

bool RateLimiter::next_pending(RateLimitSummary& out) noexcept {
  for (auto& s : slots_) {
    if (s.used && s.suppressed > 0) {
      out = {s.key, s.suppressed, config_.window_ns};
      s.suppressed = 0;
      return true;
    }
  }
  return false;
}

}  // namespace teleop::daemon
