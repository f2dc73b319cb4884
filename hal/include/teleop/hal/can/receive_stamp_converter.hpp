#pragma once
// Converts kernel receive stamps (CLOCK_REALTIME, SO_TIMESTAMPNS) to CLOCK_MONOTONIC, for
// SocketCanChannel.
//
// The realtime-monotonic offset is measured with a realtime read between two monotonic reads (three
// clock reads) and re-measured every kOffsetRefreshNs of stamp time, when a frame has no kernel
// stamp, or when the wall clock went back; not per frame (inside user-mode Linux every clock read
// is a ~42 us system call). Converted stamps are clamped to [previous stamp, now at a measurement]:
// monotonic even when the wall clock is stepped, and never in the future.
//
// A measurement's error is up to half its width (the time between its two monotonic reads). A
// thread preempted between the reads makes it wide: inside user-mode Linux one of 31.6 ms put every
// stamp of the next 100 ms 15.8 ms early, and the drives' boot-ups before the NMT reset they
// answered (DriveSystem::configure() took them for stale ones and timed out). So a measurement
// wider than kMaxOffsetWidthNs is taken again, up to kOffsetAttempts times, and the narrowest kept;
// when even that is wide, the next frame received after it measures again.
//
// Real-time safe: no allocation, no locks; one thread at a time.
#include <cstdint>

#include "teleop/hal/core/clock.hpp"

namespace teleop::hal {

/// The two clocks a ReceiveStampConverter reads; `context` is passed to both (tests use it).
struct StampClocks {
  TimeNs (*monotonic_ns)(void* context){nullptr};  ///< CLOCK_MONOTONIC [ns]
  TimeNs (*realtime_ns)(void* context){nullptr};   ///< CLOCK_REALTIME [ns]
  void* context{nullptr};
};

/// CLOCK_MONOTONIC and CLOCK_REALTIME of this system.
[[nodiscard]] StampClocks system_stamp_clocks() noexcept;

/// Realtime-to-monotonic conversion of receive stamps (see the file comment).
class ReceiveStampConverter {
 public:
  /// Stamp time between two offset measurements [ns].
  static constexpr TimeNs kOffsetRefreshNs = 100'000'000;
  /// Widest offset measurement kept without trying again [ns]: stamps within 250 us. (A clock read
  /// costs ~50 ns with the vDSO, ~42-60 us inside user-mode Linux.)
  static constexpr TimeNs kMaxOffsetWidthNs = 500'000;
  /// Measurements tried at most per refresh (three clock reads each).
  static constexpr int kOffsetAttempts = 4;

  explicit ReceiveStampConverter(StampClocks clocks = system_stamp_clocks()) noexcept
      : clocks_(clocks) {}

  /// Receive time [ns, CLOCK_MONOTONIC] of a frame with kernel stamp `real_stamp_ns`
  /// (CLOCK_REALTIME; ignored when !have_stamp: the frame is stamped now).
  TimeNs convert(bool have_stamp, TimeNs real_stamp_ns) noexcept;

  /// How often the offset was measured (diagnostics; the attempts of one refresh count once).
  [[nodiscard]] std::uint64_t offset_measurements() const noexcept { return measurements_; }

 private:
  /// Measures the offset (narrowest of up to kOffsetAttempts); returns the monotonic time of the
  /// last read [ns].
  TimeNs measure_offset() noexcept;

  StampClocks clocks_;
  TimeNs last_stamp_ns_{0};         ///< previous converted stamp [ns, CLOCK_MONOTONIC]
  TimeNs offset_ns_{0};             ///< realtime - monotonic [ns]
  TimeNs offset_taken_real_ns_{0};  ///< realtime of the last measurement [ns]
  TimeNs offset_width_ns_{0};       ///< width of the measurement in use [ns]
  TimeNs last_real_stamp_ns_{0};    ///< kernel stamp of the previous frame [ns, CLOCK_REALTIME]
  std::uint64_t measurements_{0};
};

}  // namespace teleop::hal
