// drivesim's own timing (tools/drivesim/run_stats.hpp): the longest gap between two operational
// heartbeats of a node (boot-ups, pre-operational heartbeats, received frames and other frames
// left out), and the longest gap between two iterations of its loop.
#include <gtest/gtest.h>

#include "run_stats.hpp"

namespace teleop::tools {
namespace {

constexpr hal::TimeNs kMs = 1'000'000;

hal::CanFrame heartbeat(std::uint32_t node, std::uint8_t state) {
  hal::CanFrame f{};
  f.id = 0x700U + node;
  f.len = 1;
  f.data[0] = state;
  return f;
}

TEST(DrivesimStats, TheLongestGapIsBetweenTwoOperationalHeartbeatsOfANode) {
  HeartbeatStats st;
  note_heartbeat(st, heartbeat(2, 0x05), true, 100 * kMs);
  note_heartbeat(st, heartbeat(3, 0x05), true, 105 * kMs);  // another node: its own gaps
  note_heartbeat(st, heartbeat(2, 0x05), true, 110 * kMs);
  note_heartbeat(st, heartbeat(2, 0x05), true, 135 * kMs);
  note_heartbeat(st, heartbeat(2, 0x05), true, 145 * kMs);
  EXPECT_EQ(st.sent, 5U);
  EXPECT_EQ(st.max_gap_ns, 25 * kMs);
  EXPECT_EQ(st.max_gap_at_ns, 135 * kMs);
  EXPECT_EQ(st.max_gap_node, 2);
}

TEST(DrivesimStats, AResetBetweenTwoRunsIsNoLateHeartbeat) {
  HeartbeatStats st;
  note_heartbeat(st, heartbeat(4, 0x05), true, 10 * kMs);
  note_heartbeat(st, heartbeat(4, 0x00), true, 20 * kMs);   // boot-up
  note_heartbeat(st, heartbeat(4, 0x7F), true, 500 * kMs);  // pre-operational
  note_heartbeat(st, heartbeat(4, 0x05), true, 900 * kMs);
  note_heartbeat(st, heartbeat(4, 0x05), true, 910 * kMs);
  EXPECT_EQ(st.sent, 5U);
  EXPECT_EQ(st.max_gap_ns, 10 * kMs);
  EXPECT_EQ(st.max_gap_at_ns, 910 * kMs);
}

TEST(DrivesimStats, OnlyTheHeartbeatsItSentCount) {
  HeartbeatStats st;
  note_heartbeat(st, heartbeat(5, 0x05), false, 10 * kMs);  // received
  hal::CanFrame nmt = heartbeat(0, 0x05);                   // 0x700: no node
  note_heartbeat(st, nmt, true, 20 * kMs);
  hal::CanFrame tpdo = heartbeat(5, 0x05);
  tpdo.id = 0x185;
  note_heartbeat(st, tpdo, true, 30 * kMs);
  hal::CanFrame extended = heartbeat(5, 0x05);
  extended.extended = true;
  note_heartbeat(st, extended, true, 40 * kMs);
  EXPECT_EQ(st.sent, 0U);
  EXPECT_EQ(st.max_gap_ns, 0);
}

TEST(DrivesimStats, TheLongestLoopGap) {
  TimingStats t;
  note_loop_gap(t, 5 * kMs, 0);  // the first iteration: no gap yet
  EXPECT_EQ(t.max_loop_gap_ns, 0);
  note_loop_gap(t, 6 * kMs, 0);
  note_loop_gap(t, 16 * kMs, 0);
  note_loop_gap(t, 17 * kMs, 0);
  EXPECT_EQ(t.last_loop_ns, 17 * kMs);
  EXPECT_EQ(t.max_loop_gap_ns, 10 * kMs);
  EXPECT_EQ(t.max_loop_gap_at_ns, 16 * kMs);
  testing::internal::CaptureStderr();
  note_loop_gap(t, 20 * kMs, 2);  // 3 ms > 2 ms: reported
  note_loop_gap(t, 21 * kMs, 2);  // 1 ms: not
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "drivesim: did not run for 3.0 ms (until t=0.020 s)\n");
}

}  // namespace
}  // namespace teleop::tools
