// The producer -> 1 kHz reader handover (seqlock through MasterSampleChannel): a fast writer and
// two reader threads; every sample a reader sees must be internally consistent (all fields derived
// from the same counter), and sequences never go backwards; a SCHED_FIFO reader never waits for a
// writer it pre-empted. Also run under the tsan preset.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "teleop/hal/core/seqlock.hpp"
#include "teleop/hal/master/master_channel.hpp"

namespace {

using teleop::hal::MasterSample;
using teleop::hal::MasterSampleChannel;
using teleop::hal::MasterStatus;

MasterSample make_sample(std::uint64_t k) {
  MasterSample s;
  const auto x = static_cast<double>(k);
  s.timestamp_ns = static_cast<teleop::hal::TimeNs>(k) * 1000;
  s.sequence = k;
  s.position_m = {x, x + 0.5, x + 0.25};
  s.orientation_wxyz = {x + 1, x + 2, x + 3, x + 4};
  s.velocity_mps = {-x, -x - 1, -x - 2};
  s.joint_angles_rad = {x * 2, x * 3, x * 4};
  s.gimbal_angles_rad = {x * 5, x * 6, x * 7};
  s.buttons = static_cast<std::uint32_t>(k * 2654435761U);
  s.status = MasterStatus::kOk;
  std::snprintf(s.error.text, sizeof s.error.text, "sample %llu",
                static_cast<unsigned long long>(k));
  return s;
}

// Oracle: the sample is exactly what make_sample(k) gives for its own sequence number.
bool consistent(const MasterSample& s) {
  const MasterSample e = make_sample(s.sequence);
  return std::memcmp(&s, &e, sizeof s) == 0;
}

TEST(MasterSeqlock, ReaderNeverSeesATornSample) {
  // A writer publishing as fast as it can, two readers: every read is checked.
  MasterSampleChannel channel(std::numeric_limits<teleop::hal::TimeNs>::max() / 2);
  channel.publish(make_sample(1));
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> written{1};
  std::thread writer([&] {
    std::uint64_t k = 1;
    while (!done.load(std::memory_order_relaxed)) {
      ++k;
      channel.publish(make_sample(k));
    }
    written.store(k);
  });
  struct ReaderStats {
    std::uint64_t reads{0};
    std::uint64_t torn{0};
    std::uint64_t backwards{0};
    std::atomic<std::uint64_t> distinct{0};  // watched by the main thread
  };
  std::array<ReaderStats, 2> stats{};
  std::vector<std::thread> readers;
  for (ReaderStats& st : stats) {
    readers.emplace_back([&channel, &done, &st] {
      std::uint64_t last = 0;
      while (!done.load(std::memory_order_relaxed)) {
        const MasterSample s = channel.read(0);
        ++st.reads;
        if (!consistent(s)) {
          ++st.torn;
        }
        if (s.sequence < last) {
          ++st.backwards;
        }
        if (s.sequence != last) {
          st.distinct.fetch_add(1, std::memory_order_relaxed);
        }
        last = s.sequence;
      }
    });
  }
  // Run at least 1.5 s and until each reader has seen the value change 50 times (at most 20 s:
  // under TSan on a loaded 2-core machine the threads interleave far less often).
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    const auto elapsed = std::chrono::steady_clock::now() - start;
    const bool enough = stats[0].distinct.load() >= 50 && stats[1].distinct.load() >= 50;
    if ((enough && elapsed > std::chrono::milliseconds(1500)) ||
        elapsed > std::chrono::seconds(20)) {
      break;
    }
  }
  done.store(true);
  writer.join();
  for (std::thread& r : readers) {
    r.join();
  }
  for (const ReaderStats& st : stats) {
    EXPECT_EQ(st.torn, 0U);
    EXPECT_EQ(st.backwards, 0U);
    EXPECT_GT(st.reads, 1000U);
    std::printf(
        "reads %llu, distinct %llu, torn %llu (writes %llu)\n",
        static_cast<unsigned long long>(st.reads), static_cast<unsigned long long>(st.distinct),
        static_cast<unsigned long long>(st.torn), static_cast<unsigned long long>(written.load()));
  }
  // Each reader really raced the writer (how often is up to the scheduler; the loop above waits
  // for 50 changes each, the hard bound is that the value did change under the reader).
  EXPECT_GE(stats[0].distinct.load(), 2U);
  EXPECT_GE(stats[1].distinct.load(), 2U);
  EXPECT_EQ(channel.published(), written.load());
}

// A large payload (33 words, so a write spans many cache lines) with a checksum.
struct Big {
  std::array<std::uint64_t, 32> words{};
  std::uint64_t checksum{0};
};

TEST(MasterSeqlock, LargePayloadChecksumsHold) {
  teleop::hal::Seqlock<Big> lock;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t k = 1; !done.load(std::memory_order_relaxed); ++k) {
      Big b;
      std::uint64_t sum = 0;
      for (std::size_t i = 0; i < b.words.size(); ++i) {
        b.words[i] = k * 1000003U + i;
        sum += b.words[i] * (i + 1);
      }
      b.checksum = sum;
      lock.store(b);
      // A writer that never pauses can starve seqlock readers (they retry while a write is under
      // way); the real producer writes at 1 kHz. Yield so readers get windows, still racing.
      std::this_thread::yield();
    }
  });
  std::uint64_t bad = 0;
  std::uint64_t reads = 0;
  // Run at least 0.7 s and until the writer has stored 100 values and the reader read 100 times
  // (at most 20 s: on a loaded 2-core machine the yielding writer gets few time slices).
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    const auto elapsed = std::chrono::steady_clock::now() - start;
    const bool enough = reads > 100U && lock.version() > 100U;
    if ((enough && elapsed > std::chrono::milliseconds(700)) ||
        elapsed > std::chrono::seconds(20)) {
      break;
    }
    const Big b = lock.load();
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < b.words.size(); ++i) {
      sum += b.words[i] * (i + 1);
    }
    bad += sum == b.checksum ? 0 : 1;
    ++reads;
  }
  done.store(true);
  writer.join();
  EXPECT_EQ(bad, 0U);
  EXPECT_GT(reads, 100U);
  EXPECT_GT(lock.version(), 100U);
}

// The first CPU this process may run on, or -1.
int first_allowed_cpu() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof(set), &set) != 0) {
    return -1;
  }
  for (int c = 0; c < CPU_SETSIZE; ++c) {
    if (CPU_ISSET(c, &set)) {
      return c;
    }
  }
  return -1;
}

int pin_to(int cpu) {
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(static_cast<unsigned>(cpu), &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

TEST(MasterSeqlock, AReaderNeverWaitsForTheWriterItPreempted) {
  // The daemon's case: the SCHED_FIFO loop reads what a normal-priority producer writes. Here both
  // share one CPU and the writer does nothing but store, so the reader's wake-up nearly always
  // pre-empts it in the middle of a write. A reader that waited for that write to end would spin
  // until the kernel's real-time throttling let the writer run again (950 ms by default).
  const int cpu = first_allowed_cpu();
  ASSERT_GE(cpu, 0);
  Big value;
  for (std::size_t i = 0; i < value.words.size(); ++i) {
    value.words[i] = i;
  }
  teleop::hal::Seqlock<Big> lock;
  lock.store(value);
  std::atomic<bool> done{false};
  std::atomic<bool> writer_running{false};
  std::thread writer([&] {
    (void)pin_to(cpu);
    writer_running.store(true);
    while (!done.load(std::memory_order_relaxed)) {
      lock.store(value);
    }
  });
  while (!writer_running.load()) {
    std::this_thread::yield();
  }
  ASSERT_EQ(pin_to(cpu), 0);
  sched_param fifo{};
  fifo.sched_priority = 10;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
    done.store(true);
    writer.join();
    GTEST_SKIP() << "needs SCHED_FIFO (root or CAP_SYS_NICE): the case cannot be set up";
  }
  double max_read_ms = 0.0;
  int reads = 0;
  for (; reads < 300 && max_read_ms < 50.0; ++reads) {
    const timespec nap{0, 1'000'000};  // 1 ms: the writer runs meanwhile
    (void)clock_nanosleep(CLOCK_MONOTONIC, 0, &nap, nullptr);
    const auto t0 = std::chrono::steady_clock::now();
    const Big b = lock.load();
    const auto t1 = std::chrono::steady_clock::now();
    max_read_ms = std::max(max_read_ms, std::chrono::duration<double, std::milli>(t1 - t0).count());
    ASSERT_EQ(b.words[31], 31U);
  }
  sched_param normal{};
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
  done.store(true);
  writer.join();
  std::printf("reads %d, longest read %.3f ms\n", reads, max_read_ms);
  // A read copies 33 words; 50 ms is 4-5 orders of magnitude above that and far below the
  // throttling stall.
  EXPECT_LT(max_read_ms, 50.0);
  EXPECT_EQ(reads, 300);
}

TEST(MasterSeqlock, StaleAndNotStartedStatus) {
  MasterSampleChannel channel(5'000'000);  // 5 ms
  EXPECT_EQ(channel.read(0).status, MasterStatus::kNotStarted);
  MasterSample s = make_sample(3);
  s.timestamp_ns = 1'000'000'000;
  channel.publish(s);
  EXPECT_EQ(channel.read(1'005'000'000).status, MasterStatus::kOk);     // exactly the age: fresh
  EXPECT_EQ(channel.read(1'005'000'001).status, MasterStatus::kStale);  // 1 ns older: stale
  s.status = MasterStatus::kError;
  channel.publish(s);
  EXPECT_EQ(channel.read(2'000'000'000).status, MasterStatus::kError);  // errors are not masked
}

}  // namespace
