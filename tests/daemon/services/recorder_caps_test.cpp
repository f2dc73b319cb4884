// Recorder caps and states: a size cap and a duration cap end the file with complete rows and say
// why (state, notice); 0 means no cap; a write error is reported when it happens, not at stop.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "recorder_helpers.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

using namespace std::chrono_literals;
using recorder_test::column;
using recorder_test::FileSizeLimit;
using recorder_test::Notices;
using recorder_test::read_csv;
using recorder_test::sample;
using recorder_test::temp_dir;

/// Waits (bounded) until `rec` no longer records; returns its status.
RecorderStatus wait_until_ended(const Recorder& rec) {
  for (int i = 0; i < 2000 && rec.status().active; ++i) {
    std::this_thread::sleep_for(5ms);
  }
  return rec.status();
}

std::string file_text(const std::filesystem::path& p) {
  std::string text(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  return text;
}

TEST(RecorderCaps, TheSizeCapEndsTheFileWithCompleteRowsAndSaysSo) {
  const auto dir = temp_dir();
  Notices notices;
  RecorderConfig cfg{dir.string(), 5ms};
  cfg.max_bytes = std::uint64_t{1} << 20U;  // 1 MiB ≈ 2800 rows
  cfg.on_notice = notices.callback();
  Recorder rec(cfg);
  const std::string path = rec.start("capped.csv");
  std::uint64_t queued = 0;
  for (std::uint64_t i = 0; i < 6000; ++i) {
    queued += rec.push(sample(i)) ? 1U : 0U;
  }
  const RecorderStatus st = wait_until_ended(rec);
  EXPECT_EQ(st.state, RecordingState::kSizeCap);
  EXPECT_EQ(st.state_text, "stopped: size cap 1 MiB reached");
  EXPECT_TRUE(st.error.empty()) << st.error;
  EXPECT_FALSE(rec.active());
  EXPECT_FALSE(rec.push(sample(6000)));  // nothing more is queued
  const std::string text = file_text(path);
  EXPECT_EQ(st.bytes, text.size());
  EXPECT_LE(text.size(), cfg.max_bytes);
  EXPECT_GT(text.size(), cfg.max_bytes - 1000);  // within one row of the cap
  ASSERT_FALSE(text.empty());
  EXPECT_EQ(text.back(), '\n');  // the last row is complete
  const auto rows = read_csv(path);
  EXPECT_EQ(rows.size(), st.rows_written + 1);
  EXPECT_GT(st.rows_written, 2000U);
  EXPECT_LT(st.rows_written, queued);
  for (const auto& r : rows) {
    ASSERT_EQ(r.size(), rows[0].size());
  }
  const std::string notice = notices.wait_for("size cap");
  EXPECT_EQ(notice, "recording: " + path + " stopped: size cap 1 MiB reached (" +
                        std::to_string(st.rows_written) + " rows, " + std::to_string(st.bytes) +
                        " bytes, 0 dropped)");
  EXPECT_EQ(notices.severity_of("size cap"), Severity::kWarning);
  // stop() after the cap keeps the reason.
  EXPECT_EQ(rec.stop().state_text, "stopped: size cap 1 MiB reached");
  // A new recording starts afresh.
  (void)rec.start("after.csv");
  EXPECT_EQ(rec.status().state_text, "recording");
  EXPECT_EQ(rec.stop().state_text, "stopped");
  std::filesystem::remove_all(dir);
}

TEST(RecorderCaps, TheDurationCapEndsTheFileAtTheCapOnTheLoopClock) {
  const auto dir = temp_dir();
  Notices notices;
  RecorderConfig cfg{dir.string(), 5ms};
  cfg.max_duration_s = 2.0;
  cfg.on_notice = notices.callback();
  Recorder rec(cfg);
  const std::string path = rec.start("two-seconds.csv");
  for (std::uint64_t i = 0; i < 5000; ++i) {  // 5 s of 1 kHz loop time, pushed at once
    (void)rec.push(sample(i));
  }
  const RecorderStatus st = wait_until_ended(rec);
  EXPECT_EQ(st.state, RecordingState::kDurationCap);
  EXPECT_EQ(st.state_text, "stopped: duration cap 2 s reached");
  const auto rows = read_csv(path);
  ASSERT_EQ(rows.size(), 2001U + 1U);  // t_s = 0.000 .. 2.000
  EXPECT_DOUBLE_EQ(std::stod(rows.back()[column(rows[0], "t_s")]), 2.0);
  EXPECT_EQ(st.rows_written, 2001U);
  EXPECT_NE(notices.wait_for("duration cap")
                .find("recording: " + path + " stopped: duration cap 2 s reached (2001 rows"),
            std::string::npos)
      << notices.all();
  std::filesystem::remove_all(dir);
}

TEST(RecorderCaps, ZeroMeansNoCapAndTheDefaultsAreSet) {
  const RecorderConfig defaults;
  EXPECT_EQ(defaults.max_bytes, std::uint64_t{1} << 30U);
  EXPECT_EQ(defaults.max_duration_s, 3600.0);
  const auto dir = temp_dir();
  RecorderConfig cfg{dir.string(), 5ms};
  cfg.max_bytes = 0;
  cfg.max_duration_s = 0.0;
  Recorder rec(cfg);
  const std::string path = rec.start("uncapped.csv");
  for (std::uint64_t i = 0; i < 5000; ++i) {
    ASSERT_TRUE(rec.push(sample(i)));
  }
  const RecorderStatus st = rec.stop();
  EXPECT_EQ(st.state, RecordingState::kStopped);
  EXPECT_EQ(st.state_text, "stopped");
  EXPECT_EQ(st.rows_written, 5000U);
  EXPECT_EQ(read_csv(path).size(), 5001U);
  RecorderConfig bad{dir.string()};
  bad.max_duration_s = -1.0;
  EXPECT_THROW(Recorder{bad}, RecorderError);
  std::filesystem::remove_all(dir);
}

TEST(RecorderCaps, AWriteErrorIsReportedWhenItHappensAndInTheState) {
  const auto dir = temp_dir();
  Notices notices;
  RecorderConfig cfg{dir.string(), 5ms};
  cfg.on_notice = notices.callback();
  Recorder rec(cfg);
  const std::string path = rec.start("full-disk.csv");
  std::string notice;
  RecorderStatus st;
  {
    const FileSizeLimit limit(rlim_t{64} * 1024);  // EFBIG after about 170 rows
    ASSERT_TRUE(limit.ok());
    for (std::uint64_t i = 0; i < 1000; ++i) {
      (void)rec.push(sample(i));
    }
    notice = notices.wait_for("failed: File too large");  // before any stop()
    st = rec.status();
  }
  EXPECT_EQ(notice.rfind("recording: write to " + path +
                             " failed: File too large; recording "
                             "stopped (",
                         0),
            0U)
      << notices.all();
  EXPECT_EQ(notices.severity_of("failed: File too large"), Severity::kError);
  EXPECT_EQ(st.state, RecordingState::kFailed);
  EXPECT_EQ(st.state_text, "failed: write to " + path + " failed: File too large");
  EXPECT_EQ(st.error, "write to " + path + " failed: File too large");
  EXPECT_FALSE(st.active);
  EXPECT_LE(st.bytes, 64U * 1024U);
  EXPECT_EQ(rec.stop().state, RecordingState::kFailed);  // stop() keeps the failure
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
