#pragma once
// Rate limiting of repeated log messages: per key (event code + text + subject: the node and
// drive of a drive event, the joint or axis of a limit), at most `burst` messages pass in each
// window; the rest are counted and summarised as "repeated N times" when the window ends.
// Fixed-size table, no allocation; deterministic (time is passed in).
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

#include "teleop/daemon/exchange/event_record.hpp"

namespace teleop::daemon {

/// The rate-limit key of an event: a hash of its code, its text and its subject
/// (rate_limit_subject()), so the same message about two drives (or joints) is two keys and
/// neither hides the other; the same message about one drive repeated is one key.
[[nodiscard]] std::uint64_t rate_limit_key(const EventRecord& event) noexcept;

/// What an event is about, as summaries name it: "node 5, drive 2" (drive fault, EMCY),
/// "node 5" (heartbeat), "joint 3" (joint limit, tip/orientation limited), "axis 1" (workspace
/// clamp); "" for codes without a subject (the text, if any, says it).
[[nodiscard]] std::string rate_limit_subject(const EventRecord& event);

/// Rate-limit settings.
struct RateLimitConfig {
  std::int64_t window_ns{1'000'000'000};  ///< length of a window [ns]; <= 0 disables limiting
  std::uint32_t burst{3};                 ///< messages per key that pass in one window (>= 1)
};

/// A summary due for a key: `suppressed` messages were held back in the window that ended.
struct RateLimitSummary {
  std::uint64_t key{0};         ///< the key passed to admit()
  std::uint32_t suppressed{0};  ///< messages held back
  std::int64_t window_ns{0};    ///< length of the window they were held back in [ns]
};

/// Per-key windowed limiter with a fixed table (kSlots keys; the oldest window is evicted when
/// the table is full, and its pending summary is returned by the eviction).
class RateLimiter {
 public:
  /// Number of keys tracked at once.
  static constexpr std::size_t kSlots = 64;

  /// Result of admit().
  struct Verdict {
    bool pass{true};             ///< log this message now
    RateLimitSummary summary{};  ///< a summary due before it (suppressed > 0), else empty
  };

  /// Uses `config`.
  explicit RateLimiter(RateLimitConfig config = {}) noexcept : config_(config) {}

  /// Decides about one message with `key` at time `now_ns` [ns].
  [[nodiscard]] Verdict admit(std::uint64_t key, std::int64_t now_ns) noexcept;

  /// Returns (one per call) a summary for a window that has ended by `now_ns` with suppressed
  /// messages, and resets that key; false when none is due. Call in a loop.
  bool next_expired(std::int64_t now_ns, RateLimitSummary& out) noexcept;

  /// Returns (one per call) any pending summary regardless of time (for shutdown).
  bool next_pending(RateLimitSummary& out) noexcept;

  /// Total messages suppressed since construction.
  [[nodiscard]] std::uint64_t suppressed_total() const noexcept { return suppressed_total_; }

 private:
  struct Slot {
    bool used{false};
    std::uint64_t key{0};
    std::int64_t window_start_ns{0};
    std::uint32_t passed{0};
    std::uint32_t suppressed{0};
  };
  RateLimitConfig config_;
  std::array<Slot, kSlots> slots_{};
  std::uint64_t suppressed_total_{0};
};

}  // namespace teleop::daemon
