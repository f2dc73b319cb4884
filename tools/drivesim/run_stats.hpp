#pragma once
// drivesim's own timing, for telling a stalled emulator from a late consumer: the longest gap
// between two iterations of its loop (how long it did not run) and, per bus, the longest gap
// between two operational heartbeats it sent (CLOCK_MONOTONIC, the clock of teleopd's log stamps).
// Header-only, so tests/tools checks it without running the executable.
#include <array>
#include <cstdint>
#include <cstdio>

#include "teleop/hal/can/can_frame.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::tools {

/// The loop's timing: the longest gap between two of its iterations (how long it did not run).
struct TimingStats {
  hal::TimeNs last_loop_ns{-1};       ///< the previous iteration (-1: none yet) [ns]
  hal::TimeNs max_loop_gap_ns{0};     ///< the longest gap [ns]
  hal::TimeNs max_loop_gap_at_ns{0};  ///< when it ended [ns]
};

/// Heartbeat producer statistics of one bus (every node on it).
struct HeartbeatStats {
  std::array<hal::TimeNs, 128> last_ns{};  ///< per node, the last operational one, 0 = none [ns]
  hal::TimeNs max_gap_ns{0};               ///< the longest gap between two of a node [ns]
  hal::TimeNs max_gap_at_ns{0};            ///< when it ended [ns]
  int max_gap_node{0};                     ///< its node
  std::uint64_t sent{0};                   ///< heartbeats and boot-ups sent
};

/// Notes frame `f` in `st` when it is a heartbeat (or boot-up) this emulator sent at `now`.
/// Gaps count between two operational heartbeats of a node only: a reset (boot-up,
/// pre-operational) between two daemon runs is not a late heartbeat.
inline void note_heartbeat(HeartbeatStats& st, const hal::CanFrame& f, bool tx, hal::TimeNs now) {
  if (!tx || f.extended || (f.id & 0x780U) != 0x700U || (f.id & 0x7FU) == 0) {
    return;  // only the heartbeats (and boot-ups) this emulator sent
  }
  const std::uint32_t node = f.id & 0x7FU;
  ++st.sent;
  const hal::TimeNs last = st.last_ns[node];
  const bool operational = f.len == 1 && f.data[0] == 0x05U;
  st.last_ns[node] = operational ? now : 0;
  if (last == 0 || !operational) {
    return;
  }
  const hal::TimeNs gap = now - last;
  if (gap > st.max_gap_ns) {
    st.max_gap_ns = gap;
    st.max_gap_at_ns = now;
    st.max_gap_node = static_cast<int>(node);
  }
}

/// Notes the gap since the previous iteration of the loop at `now`; with `stall_report_ms` > 0 a
/// longer one is reported on stderr.
inline void note_loop_gap(TimingStats& timing, hal::TimeNs now, int stall_report_ms) {
  if (timing.last_loop_ns >= 0) {
    const hal::TimeNs gap = now - timing.last_loop_ns;
    if (gap > timing.max_loop_gap_ns) {
      timing.max_loop_gap_ns = gap;
      timing.max_loop_gap_at_ns = now;
    }
    if (stall_report_ms > 0 && gap > static_cast<hal::TimeNs>(stall_report_ms) * 1'000'000) {
      std::fprintf(stderr, "drivesim: did not run for %.1f ms (until t=%.3f s)\n",
                   static_cast<double>(gap) * 1e-6, static_cast<double>(now) * 1e-9);
    }
  }
  timing.last_loop_ns = now;
}

}  // namespace teleop::tools
