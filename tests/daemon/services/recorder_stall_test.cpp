// Recorder on a stalled disk: the recording is a FIFO whose reader never reads, so write() blocks
// once the pipe is full, as on a hung disk. status() and push() still return, drops are counted
// and reported at the time, the stall is reported, stop() and the destructor give up after their
// bound instead of hanging; when the reader finally reads, every queued row arrives. Each wait is
// bounded by a watchdog (a future that must become ready), not a timing assertion.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <future>
#include <memory>
#include <string>
#include <thread>

#include "recorder_helpers.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

using namespace std::chrono_literals;
using recorder_test::Notices;
using recorder_test::sample;
using recorder_test::temp_dir;

/// Long enough for any of these steps on a loaded 2-core machine; a hang runs into it.
constexpr auto kWatchdog = 20s;

/// A FIFO and a reader that holds it open without reading (until drain()).
class StalledFifo {
 public:
  explicit StalledFifo(const std::filesystem::path& path) : path_(path) {
    EXPECT_EQ(::mkfifo(path.c_str(), 0600), 0);
    fd_ = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    EXPECT_GE(fd_, 0);
  }
  ~StalledFifo() {
    if (fd_ >= 0) {
      (void)::close(fd_);
    }
  }
  StalledFifo(const StalledFifo&) = delete;
  StalledFifo& operator=(const StalledFifo&) = delete;
  StalledFifo(StalledFifo&&) = delete;
  StalledFifo& operator=(StalledFifo&&) = delete;

  /// Reads everything until the writer closes; returns the number of lines read.
  std::uint64_t drain() {
    const int flags = ::fcntl(fd_, F_GETFL);
    EXPECT_EQ(::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK), 0);
    std::array<char, 65536> buf{};
    std::uint64_t lines = 0;
    for (;;) {
      const ssize_t n = ::read(fd_, buf.data(), buf.size());
      if (n < 0 && errno == EINTR) {
        continue;
      }
      if (n <= 0) {
        break;
      }
      for (ssize_t i = 0; i < n; ++i) {
        lines += buf[static_cast<std::size_t>(i)] == '\n' ? 1U : 0U;
      }
    }
    return lines;
  }

 private:
  std::filesystem::path path_;
  int fd_{-1};
};

/// Runs `f` on another thread; fails the test if it does not return within kWatchdog.
template <typename F>
auto within_watchdog(const char* what, F f) {
  auto future = std::async(std::launch::async, std::move(f));
  const bool returned = future.wait_for(kWatchdog) == std::future_status::ready;
  EXPECT_TRUE(returned) << what << " did not return within " << kWatchdog.count() << " s";
  if (!returned) {
    std::abort();  // the test would hang in the future's destructor
  }
  return future.get();
}

/// A write that has not returned for this long is blocked (an unblocked one takes microseconds).
constexpr double kBlockedS = 0.1;

/// Pushes quarter ring-fulls into `rec` until its writer is blocked in write(); returns the
/// pushes queued and counts the pushes in `pushes`.
std::uint64_t fill_until_blocked(Recorder& rec, std::uint64_t& pushes) {
  std::uint64_t queued = 0;
  for (int round = 0; round < 500 && rec.status().writer_blocked_s < kBlockedS; ++round) {
    for (std::uint64_t i = 0; i < Recorder::kRingCapacity / 4; ++i) {
      queued += rec.push(sample(pushes++)) ? 1U : 0U;
    }
    std::this_thread::sleep_for(20ms);
  }
  return queued;
}

TEST(RecorderStall, AStalledWriterBlocksNeitherStatusNorPushNorStop) {
  const auto dir = temp_dir();
  const auto fifo_path = dir / "stalled.fifo";
  StalledFifo fifo(fifo_path);
  Notices notices;
  RecorderConfig cfg{dir.string(), 5ms};
  cfg.stop_timeout = 500ms;
  cfg.stall_report_after = 200ms;
  cfg.on_notice = notices.callback();
  Recorder rec(cfg);
  const std::string path = rec.start(fifo_path.string());

  std::uint64_t pushes = 0;
  std::uint64_t queued = fill_until_blocked(rec, pushes);
  ASSERT_GE(rec.status().writer_blocked_s, kBlockedS) << "the writer never blocked on the FIFO";
  // The loop side goes on: a further ring-full and more returns, the overflow dropped, counted.
  queued += within_watchdog("push() on a stalled writer", [&] {
    std::uint64_t q = 0;
    for (std::uint64_t i = 0; i < 2 * Recorder::kRingCapacity; ++i) {
      q += rec.push(sample(pushes++)) ? 1U : 0U;
    }
    return q;
  });
  const RecorderStatus st =
      within_watchdog("status() on a stalled writer", [&] { return rec.status(); });
  EXPECT_TRUE(st.active);
  EXPECT_EQ(st.state_text, "recording");
  EXPECT_GE(st.writer_blocked_s, kBlockedS);
  EXPECT_GE(st.dropped, Recorder::kRingCapacity);  // at least the extra ring-full
  EXPECT_EQ(st.dropped + queued, pushes);
  EXPECT_EQ(st.path, path);

  // Reported at the time, not at the stop: the stall, and the drops of the second they happened.
  const std::string stall = notices.wait_for("has not returned for");
  EXPECT_NE(stall.find("recording: a write to " + path), std::string::npos) << notices.all();
  EXPECT_EQ(notices.severity_of("has not returned for"), Severity::kError);
  const std::string drops =
      notices.wait_for("(" + std::to_string(st.dropped) + " in all) writing " + path);
  EXPECT_NE(drops.find("rows dropped in the last second"), std::string::npos) << notices.all();
  EXPECT_EQ(notices.severity_of("rows dropped in the last second"), Severity::kWarning);

  // stop() gives up after stop_timeout, says why; a new recording is refused meanwhile.
  const RecorderStatus stopped =
      within_watchdog("stop() on a stalled writer", [&] { return rec.stop(); });
  EXPECT_EQ(stopped.state, RecordingState::kStopping);
  EXPECT_FALSE(stopped.active);
  EXPECT_EQ(
      stopped.state_text.rfind("stopping: the writer has been blocked in write() to " + path, 0),
      0U)
      << stopped.state_text;
  EXPECT_NE(stopped.error.find("record stop: gave up waiting 0.5 s for the writer"),
            std::string::npos)
      << stopped.error;
  EXPECT_FALSE(notices.wait_for("record stop: gave up waiting", 1ms).empty()) << notices.all();
  EXPECT_FALSE(rec.push(sample(pushes)));  // stopped: nothing more is queued
  try {
    (void)rec.start("next.csv");
    ADD_FAILURE() << "a new recording started while the old file was still being closed";
  } catch (const RecorderError& e) {
    EXPECT_NE(std::string(e.what()).find("is still being closed"), std::string::npos) << e.what();
  }

  // The disk comes back: every queued row arrives, then the file is closed.
  const std::uint64_t lines = within_watchdog("reading the FIFO", [&] { return fifo.drain(); });
  EXPECT_EQ(lines, queued + 1);  // the header and every queued row, none lost after the stop
  for (int i = 0; i < 1000 && rec.status().state == RecordingState::kStopping; ++i) {
    std::this_thread::sleep_for(10ms);
  }
  const RecorderStatus end = rec.status();
  EXPECT_EQ(end.state, RecordingState::kStopped) << end.state_text;
  EXPECT_EQ(end.rows_written, queued);
  EXPECT_FALSE(notices.wait_for("returned after about").empty()) << notices.all();
  // And a new recording may start.
  EXPECT_NO_THROW((void)rec.start("next.csv"));
  (void)rec.stop();
  std::filesystem::remove_all(dir);
}

TEST(RecorderStall, TheDestructorDoesNotHangOnAStalledWriter) {
  const auto dir = temp_dir();
  const auto fifo_path = dir / "stalled.fifo";
  StalledFifo fifo(fifo_path);
  RecorderConfig cfg{dir.string(), 5ms};
  cfg.stop_timeout = 300ms;
  auto rec = std::make_unique<Recorder>(cfg);
  (void)rec->start(fifo_path.string());
  std::uint64_t pushes = 0;
  const std::uint64_t queued = fill_until_blocked(*rec, pushes);
  ASSERT_GE(rec->status().writer_blocked_s, kBlockedS);
  within_watchdog("~Recorder() on a stalled writer", [&] {
    rec.reset();
    return true;
  });
  // The writer, left on its own, finishes when the write returns and closes the file.
  EXPECT_EQ(within_watchdog("reading the FIFO", [&] { return fifo.drain(); }), queued + 1);
  std::filesystem::remove_all(dir);
}

TEST(RecorderStall, AFifoWithoutAReaderIsRefusedAtOnce) {
  const auto dir = temp_dir();
  const auto fifo_path = dir / "nobody.fifo";
  ASSERT_EQ(::mkfifo(fifo_path.c_str(), 0600), 0);
  Recorder rec({dir.string()});
  try {
    (void)within_watchdog("start() on a FIFO without a reader",
                          [&] { return rec.start(fifo_path.string()); });
    ADD_FAILURE() << "started";
  } catch (const RecorderError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open the FIFO " + fifo_path.string() +
                                         ": No such device or address (nobody is reading it)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_EQ(rec.status().state, RecordingState::kOff);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
