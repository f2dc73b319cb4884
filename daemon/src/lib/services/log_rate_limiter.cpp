// Windowed per-key rate limiting (see log_rate_limiter.hpp).
#include "teleop/daemon/services/log_rate_limiter.hpp"

#include <cmath>

namespace teleop::daemon {
namespace {

/// Which arguments of an event name its subject, and how (-1: none).
struct Subject {
  const char* first_name{nullptr};   // "node", "joint", "axis"; nullptr: no subject
  int first{-1};                     // argument index
  const char* second_name{nullptr};  // "drive"
  int second{-1};
};

Subject subject_of(EventCode code) noexcept {
  switch (code) {
    case EventCode::kDriveFault:
    case EventCode::kDriveEmcy:
      return {"node", 0, "drive", 3};  // {3} is the drive's index in the config
    case EventCode::kHeartbeatLost:
      return {"node", 0, nullptr, -1};  // {3} is the NMT state, {1} the time: not the subject
    case EventCode::kLimitClamped:
    case EventCode::kTipLimited:
    case EventCode::kOrientationLimited:
      return {"joint", 0, nullptr, -1};
    case EventCode::kWorkspaceClamp:
      return {"axis", 0, nullptr, -1};
    default:
      return {};
  }
}

/// An argument as an integer for the key (a non-finite one as a fixed value).
std::int64_t integral(double v) noexcept {
  return std::isfinite(v) && std::abs(v) < 9e18 ? static_cast<std::int64_t>(v) : std::int64_t{-1};
}

std::string integral_text(double v) {
  return std::isfinite(v) ? std::to_string(integral(v)) : std::string("nan");
}

}  // namespace

std::uint64_t rate_limit_key(const EventRecord& event) noexcept {
  // FNV-1a over the code, the text and the subject.
  std::uint64_t h = 1469598103934665603ULL;
  auto mix = [&h](std::uint8_t b) {
    h ^= b;
    h *= 1099511628211ULL;
  };
  const auto code = static_cast<std::uint16_t>(event.code);
  mix(static_cast<std::uint8_t>(code & 0xFFU));
  mix(static_cast<std::uint8_t>(code >> 8U));
  for (const char c : event.text) {
    if (c == '\0') {
      break;
    }
    mix(static_cast<std::uint8_t>(c));
  }
  const Subject s = subject_of(event.code);
  for (const int index : {s.first, s.second}) {
    if (index < 0) {
      continue;
    }
    const auto v =
        static_cast<std::uint64_t>(integral(event.args[static_cast<std::size_t>(index)]));
    mix(0xFFU);  // separates the subject from the text
    for (unsigned shift = 0; shift < 64; shift += 8) {
      mix(static_cast<std::uint8_t>((v >> shift) & 0xFFU));
    }
  }
  return h;
}

std::string rate_limit_subject(const EventRecord& event) {
  const Subject s = subject_of(event.code);
  if (s.first_name == nullptr) {
    return {};
  }
  std::string text = std::string(s.first_name) + " " +
                     integral_text(event.args[static_cast<std::size_t>(s.first)]);
  if (s.second_name != nullptr) {
    text += std::string(", ") + s.second_name + " " +
            integral_text(event.args[static_cast<std::size_t>(s.second)]);
  }
  return text;
}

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
