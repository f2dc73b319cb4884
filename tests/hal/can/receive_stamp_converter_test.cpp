// ReceiveStampConverter on scripted clocks: kernel stamps (CLOCK_REALTIME) become CLOCK_MONOTONIC
// stamps with the offset error bounded even when the offset measurement is interrupted between
// its clock reads (a preemption; inside user-mode Linux every clock read is a system call).
#include "teleop/hal/can/receive_stamp_converter.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

using teleop::hal::ReceiveStampConverter;
using teleop::hal::StampClocks;
using teleop::hal::TimeNs;

namespace {
constexpr TimeNs kMs = 1'000'000;
constexpr TimeNs kUs = 1'000;
/// CLOCK_REALTIME - CLOCK_MONOTONIC of the scripted system [ns].
constexpr TimeNs kTrueOffsetNs = 1'797'437'752'770'971'000;

/// Monotonic time that advances kReadCostNs per clock read, plus the stalls scripted per read
/// (read k is preceded by stalls[k]: the thread was preempted just before it).
struct ScriptedClocks {
  static constexpr TimeNs kReadCostNs = 50 * kUs;  // a clock read inside UML
  TimeNs mono_ns{1'000 * kMs};
  std::vector<TimeNs> stalls;
  std::size_t reads{0};

  TimeNs read() {
    if (reads < stalls.size()) {
      mono_ns += stalls[reads];
    }
    ++reads;
    mono_ns += kReadCostNs;
    return mono_ns;
  }
  StampClocks clocks() {
    return StampClocks{
        [](void* c) { return static_cast<ScriptedClocks*>(c)->read(); },
        [](void* c) { return static_cast<ScriptedClocks*>(c)->read() + kTrueOffsetNs; }, this};
  }
};
}  // namespace

TEST(ReceiveStampConverter, QueuedFramesShareOneMeasurementAndKeepTheirSendTimes) {
  ScriptedClocks t;
  ReceiveStampConverter conv(t.clocks());
  // Twenty frames queued 1 ms apart, read 30 ms after the first.
  const TimeNs first_mono = t.mono_ns;
  t.mono_ns += 30 * kMs;
  for (int i = 0; i < 20; ++i) {
    const TimeNs sent = first_mono + i * kMs;
    EXPECT_NEAR(static_cast<double>(conv.convert(true, sent + kTrueOffsetNs)),
                static_cast<double>(sent), 30.0 * kUs)
        << i;
  }
  EXPECT_EQ(conv.offset_measurements(), 1U);
  EXPECT_EQ(t.reads, 3U);
}

TEST(ReceiveStampConverter, PreemptionInsideTheOffsetMeasurementDoesNotShiftTheStamps) {
  // Seen inside UML: the first frame a daemon took in (a queued heartbeat) measured the offset
  // with 31.6 ms between the monotonic reads; every stamp of the next 100 ms came out ~15.8 ms
  // early, the drives' boot-ups 4-5 ms before the NMT reset they answered, so configure() took
  // them for stale ones and failed after boot_timeout_ms.
  ScriptedClocks t;
  t.stalls = {0, 31'600 * kUs};  // preempted between the first monotonic and the realtime read
  ReceiveStampConverter conv(t.clocks());
  const TimeNs heartbeat = t.mono_ns - 20 * kMs;
  EXPECT_NEAR(static_cast<double>(conv.convert(true, heartbeat + kTrueOffsetNs)),
              static_cast<double>(heartbeat), 0.25 * kMs);
  // The NMT reset goes out, the boot-up comes back 2 ms later.
  const TimeNs reset_sent = t.read();
  const TimeNs boot_up = reset_sent + 2 * kMs;
  t.mono_ns = boot_up + 1 * kMs;
  const TimeNs stamp = conv.convert(true, boot_up + kTrueOffsetNs);
  EXPECT_GT(stamp, reset_sent) << "the boot-up answers the reset";
  EXPECT_NEAR(static_cast<double>(stamp), static_cast<double>(boot_up), 0.25 * kMs);
}

TEST(ReceiveStampConverter, PreemptionAfterTheRealtimeReadDoesNotPutStampsInTheFuture) {
  ScriptedClocks t;
  t.stalls = {0, 0, 40 * kMs};  // preempted between the realtime and the second monotonic read
  ReceiveStampConverter conv(t.clocks());
  const TimeNs sent = t.mono_ns - 1 * kMs;
  (void)conv.convert(true, sent + kTrueOffsetNs);
  const TimeNs later = t.mono_ns + 5 * kMs;
  t.mono_ns = later + 1 * kMs;
  EXPECT_NEAR(static_cast<double>(conv.convert(true, later + kTrueOffsetNs)),
              static_cast<double>(later), 0.25 * kMs);
}

TEST(ReceiveStampConverter, WhenEveryAttemptIsInterruptedTheNextFrameMeasuresAgain) {
  ScriptedClocks t;
  // Every read of the first measurement preempted by 10 ms: no narrow attempt.
  t.stalls.assign(64, 0);
  for (std::size_t k = 0; k < 12; ++k) {
    t.stalls[k] = 10 * kMs;
  }
  ReceiveStampConverter conv(t.clocks());
  const TimeNs sent = t.mono_ns;
  (void)conv.convert(true, sent + kTrueOffsetNs);
  const std::uint64_t after_first = conv.offset_measurements();
  EXPECT_EQ(after_first, 1U);
  // A frame sent after that rough measurement: measured again (the clocks are quiet now), so its
  // stamp is right, not within 100 ms of a rough offset.
  const TimeNs next = t.mono_ns + 1 * kMs;
  t.mono_ns = next + 1 * kMs;
  EXPECT_NEAR(static_cast<double>(conv.convert(true, next + kTrueOffsetNs)),
              static_cast<double>(next), 0.25 * kMs);
  EXPECT_EQ(conv.offset_measurements(), 2U);
  // And from then on one measurement per 100 ms again.
  const TimeNs third = t.mono_ns + 1 * kMs;
  t.mono_ns = third + 1 * kMs;
  (void)conv.convert(true, third + kTrueOffsetNs);
  EXPECT_EQ(conv.offset_measurements(), 2U);
}

TEST(ReceiveStampConverter, StampsAreMonotonicAndNeverInTheFuture) {
  ScriptedClocks t;
  ReceiveStampConverter conv(t.clocks());
  const TimeNs a = conv.convert(true, t.mono_ns - 1 * kMs + kTrueOffsetNs);
  // The wall clock went back 1 s: the stamp is clamped to the previous one, not 1 s earlier.
  const TimeNs b = conv.convert(true, t.mono_ns - 1'000 * kMs + kTrueOffsetNs);
  EXPECT_GE(b, a);
  // No kernel stamp: measured again and stamped now.
  const TimeNs now_before = t.mono_ns;
  const TimeNs c = conv.convert(false, 0);
  EXPECT_GE(c, now_before);
  EXPECT_LE(c, t.mono_ns);
}
