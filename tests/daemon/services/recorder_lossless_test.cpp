// Recorder in lossless mode (simulated time): the loop waits for a slow writer and loses no row,
// allocation-free; a writer that fails (a file size limit) ends the wait instead of hanging it.
// The default mode's drops without waiting are in recorder_test.cpp (CountsDropsWhen...).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>
#include <string>

#include "alloc_counter.hpp"
#include "recorder_helpers.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

using recorder_test::cycles_of;
using recorder_test::FileSizeLimit;
using recorder_test::read_csv;
using recorder_test::sample;
using recorder_test::temp_dir;

TEST(RecorderLossless, WaitsForASlowWriterAndWritesEveryRecordInOrder) {
  const auto dir = temp_dir();
  // The writer wakes every 50 ms; the producer pushes four ring-fulls in a tight loop (far faster
  // than rows are formatted), so it must wait for the writer many times.
  RecorderConfig cfg{dir.string(), std::chrono::milliseconds(50)};
  cfg.lossless = true;
  Recorder rec(cfg);
  const std::string path = rec.start("lossless.csv");
  constexpr std::uint64_t kPushes = 4 * Recorder::kRingCapacity + 123;
  std::uint64_t refused = 0;
  {
    teleop::test::AllocationScope scope;
    for (std::uint64_t i = 0; i < kPushes; ++i) {
      refused += rec.push(sample(i)) ? 0U : 1U;
    }
    EXPECT_EQ(scope.allocations(), 0U);
  }
  const RecorderStatus st = rec.stop();
  EXPECT_EQ(refused, 0U);
  EXPECT_EQ(st.dropped, 0U);
  EXPECT_GT(st.waits, 0U);  // the ring did fill: the producer waited instead of dropping
  EXPECT_EQ(st.rows_written, kPushes);
  EXPECT_TRUE(st.error.empty()) << st.error;
  const auto rows = read_csv(path);
  ASSERT_EQ(rows.size(), kPushes + 1);
  const std::vector<std::uint64_t> cycles = cycles_of(rows);
  for (std::uint64_t i = 0; i < kPushes; ++i) {
    ASSERT_EQ(cycles[i], i) << "row " << i;  // every record, in push order
  }
  std::filesystem::remove_all(dir);
}

TEST(RecorderLossless, AFailedWriterEndsTheWaitAndIsReported) {
  const auto dir = temp_dir();
  RecorderConfig cfg{dir.string(), std::chrono::milliseconds(5)};
  cfg.lossless = true;
  Recorder rec(cfg);
  const std::string path = rec.start("full-disk.csv");
  constexpr std::uint64_t kPushes = 10 * Recorder::kRingCapacity;
  std::uint64_t queued = 0;
  {
    // 256 KiB hold about 690 rows: the writer fails long before the pushes end, while the
    // producer waits on a full ring. Without the failure check this loop would never finish.
    const FileSizeLimit limit(rlim_t{256} * 1024);
    ASSERT_TRUE(limit.ok());
    for (std::uint64_t i = 0; i < kPushes; ++i) {
      queued += rec.push(sample(i)) ? 1U : 0U;
    }
  }
  EXPECT_FALSE(rec.active());  // the failure ended the recording
  const RecorderStatus st = rec.stop();
  EXPECT_NE(st.error.find("write to " + path + " failed: File too large"), std::string::npos)
      << st.error;
  EXPECT_LT(st.rows_written, 1000U);
  EXPECT_LE(st.rows_written, queued);
  EXPECT_LT(queued, 2 * Recorder::kRingCapacity);  // pushes after the failure are refused
  EXPECT_LE(st.dropped, 1U);  // at most the record in hand when the writer failed
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
