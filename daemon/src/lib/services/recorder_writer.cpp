// The recorder's writer thread (see recorder_core.hpp): rows are formatted into a buffer and
// written with no lock held; the caps are applied row by row; a write error, a cap or a stop ends
// the file with complete rows and is reported at once.
#include <unistd.h>

#include <cerrno>
#include <cstddef>
#include <string>

#include "recorder_core.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/daemon/services/telemetry_csv.hpp"

namespace teleop::daemon::recorder_detail {
namespace {

/// Rows formatted per round before they are written [bytes] (bounds a round's work).
constexpr std::size_t kRoundBytes = std::size_t{1} << 16U;

class Writer {
 public:
  explicit Writer(RecorderCore& core) : core_(core), header_(core.header), buffer_(core.buffer) {}

  void run();

 private:
  /// How a round of formatting ended.
  enum class Fill : std::uint8_t { kEmpty, kMore, kCap };

  void begin(int fd);
  /// The file's path (copied under the mutex: only for messages, so a recording allocates
  /// nothing when it starts).
  [[nodiscard]] std::string path() const;
  /// One round: format, write, apply a cap or the stop. True when rows are left for the next.
  bool round(bool stop_now);
  Fill fill_buffer();
  /// Whether `record` becomes a row under the decimation (sees every record).
  bool keep(const TelemetryRecord& record) noexcept;
  /// Writes buffer_ (all of it, or fails with errno in write_errno_).
  bool write_buffer();
  /// Closes the file and publishes the final state; `error` is "" unless it failed.
  void finish(RecordingState state, const std::string& state_text, const std::string& error,
              Severity severity, const std::string& notice);
  void discard_queued() noexcept;
  [[nodiscard]] std::string counts() const;

  RecorderCore& core_;
  const std::string& header_;
  std::string& buffer_;
  int fd_{-1};
  bool header_done_{false};
  std::uint64_t rows_{0};
  std::uint64_t bytes_{0};
  std::uint64_t pending_rows_{0};
  int write_errno_{0};
  std::int64_t t0_ns_{0};
  bool have_t0_{false};
  std::uint64_t first_cycle_{0};  // cycle of the file's first row (decimation grid)
  bool have_previous_{false};     // previous_* hold the record before this one
  DaemonState previous_state_{DaemonState::kInit};
  bool previous_clutch_{false};
  RecordingState cap_{RecordingState::kRecording};  // the cap the last fill reached
};

void Writer::run() {
  bool behind = false;
  for (;;) {
    bool stop_now = false;
    {
      std::unique_lock<std::mutex> lock(core_.mutex);
      const bool hurry = behind && (core_.config.lossless || core_.stop_requested);
      if (!hurry) {
        core_.wake.wait_for(lock, core_.config.writer_period, [this] {
          return core_.quit || core_.stop_requested || core_.pending_fd >= 0;
        });
      }
      if (core_.pending_fd >= 0) {
        begin(core_.pending_fd);
        core_.pending_fd = -1;
      }
      if (fd_ < 0) {
        discard_queued();  // a push that raced with the last stop
        core_.stop_requested = false;
        if (core_.quit) {
          core_.writer_done = true;
          core_.wake.notify_all();
          return;
        }
        behind = false;
        continue;
      }
      stop_now = core_.stop_requested || core_.quit;
    }
    behind = round(stop_now);
  }
}

void Writer::begin(int fd) {
  fd_ = fd;
  header_done_ = false;
  rows_ = 0;
  bytes_ = 0;
  have_t0_ = false;
  have_previous_ = false;
}

bool Writer::round(bool stop_now) {
  const Fill fill = fill_buffer();
  if (!buffer_.empty() && !write_buffer()) {
    // At once, before any message is built: later pushes are refused, not counted as drops.
    core_.active.store(false, std::memory_order_release);
    core_.failed.store(true, std::memory_order_release);  // a waiting lossless push gives up
    const std::string what = "write to " + path() + " failed: " + errno_text(write_errno_);
    finish(RecordingState::kFailed, "failed: " + what, what, Severity::kError,
           "recording: " + what + "; recording stopped (" + counts() + ")");
    return false;
  }
  if (fill == Fill::kCap) {
    core_.active.store(false, std::memory_order_release);  // at once: later rows are refused
    const std::string cap =
        cap_ == RecordingState::kSizeCap
            ? "size cap " + size_text(core_.config.max_bytes)
            : "duration cap " + format_number(core_.config.max_duration_s) + " s";
    finish(cap_, "stopped: " + cap + " reached", "", Severity::kWarning,
           "recording: " + path() + " stopped: " + cap + " reached (" + counts() + ")");
    return false;
  }
  if (stop_now && fill == Fill::kEmpty) {
    finish(RecordingState::kStopped, "stopped", "", Severity::kInfo,
           "recording: " + path() + " stopped (" + counts() + ")");
    return false;
  }
  return fill == Fill::kMore;
}

Writer::Fill Writer::fill_buffer() {
  buffer_.clear();
  pending_rows_ = 0;
  if (!header_done_) {
    buffer_.append(header_);
  }
  const std::uint64_t max_bytes = core_.config.max_bytes;
  const auto max_duration_ns =
      static_cast<std::int64_t>(core_.config.max_duration_s * 1e9);  // 0: no cap
  TelemetryRecord record;
  std::uint64_t popped = 0;
  Fill result = Fill::kEmpty;
  while (core_.ring.try_pop(record)) {
    ++popped;
    if (!keep(record)) {
      continue;
    }
    if (!have_t0_) {
      t0_ns_ = record.t_ns;
      have_t0_ = true;
    }
    if (max_duration_ns > 0 && record.t_ns - t0_ns_ > max_duration_ns) {
      cap_ = RecordingState::kDurationCap;
      core_.active.store(false, std::memory_order_release);  // refuse rows past the cap
      result = Fill::kCap;
      break;
    }
    const std::size_t before = buffer_.size();
    append_telemetry_csv_row(record, t0_ns_, buffer_);
    if (max_bytes > 0 && bytes_ + buffer_.size() > max_bytes) {
      buffer_.resize(before);  // the file ends with the last row that fits
      cap_ = RecordingState::kSizeCap;
      core_.active.store(false, std::memory_order_release);  // refuse rows past the cap
      result = Fill::kCap;
      break;
    }
    ++pending_rows_;
    if (buffer_.size() > kRoundBytes) {
      result = Fill::kMore;  // bounded work per round; the rest comes next round
      break;
    }
  }
  core_.popped.fetch_add(popped, std::memory_order_release);
  return result;
}

bool Writer::keep(const TelemetryRecord& record) noexcept {
  const bool first = !have_previous_;
  const bool changed =
      !first && (record.state != previous_state_ || record.clutch != previous_clutch_);
  if (first) {
    first_cycle_ = record.cycle;
  }
  have_previous_ = true;
  previous_state_ = record.state;
  previous_clutch_ = record.clutch;
  const auto n = static_cast<std::uint64_t>(core_.config.decimation);
  return first || changed || n == 1 || (record.cycle - first_cycle_) % n == 0;
}

bool Writer::write_buffer() {
  const char* data = buffer_.data();
  std::size_t left = buffer_.size();
  core_.write_began_ns.store(steady_now_ns(), std::memory_order_release);
  while (left > 0) {
    const ssize_t n = ::write(fd_, data, left);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      write_errno_ = errno;
      core_.write_began_ns.store(0, std::memory_order_release);
      return false;
    }
    data += n;
    left -= static_cast<std::size_t>(n);
    bytes_ += static_cast<std::uint64_t>(n);
    core_.bytes.store(bytes_, std::memory_order_release);
  }
  core_.write_began_ns.store(0, std::memory_order_release);
  header_done_ = true;
  rows_ += pending_rows_;
  core_.rows.store(rows_, std::memory_order_release);
  return true;
}

void Writer::finish(RecordingState state, const std::string& state_text, const std::string& error,
                    Severity severity, const std::string& notice) {
  core_.active.store(false, std::memory_order_release);
  RecordingState final_state = state;
  std::string final_text = state_text;
  std::string final_error = error;
  std::string final_notice = notice;
  const int close_errno = ::close(fd_) == 0 ? 0 : errno;
  if (close_errno != 0 && final_error.empty()) {
    final_error = "closing " + path() + " failed: " + errno_text(close_errno);
    final_state = RecordingState::kFailed;
    final_text = "failed: " + final_error;
    final_notice = "recording: " + final_error + " (" + counts() + ")";
    severity = Severity::kError;
  }
  fd_ = -1;
  discard_queued();  // rows after a cap or a failure belong to no file
  {
    const std::lock_guard<std::mutex> lock(core_.mutex);
    core_.state = final_state;
    core_.state_text = final_text;
    core_.error = final_error;
    core_.session_open = false;
    core_.stop_requested = false;
  }
  core_.wake.notify_all();
  core_.notify(severity, final_notice);
}

void Writer::discard_queued() noexcept {
  TelemetryRecord stale;
  while (core_.ring.try_pop(stale)) {
  }
}

std::string Writer::path() const {
  const std::lock_guard<std::mutex> lock(core_.mutex);
  return core_.path;
}

std::string Writer::counts() const {
  return std::to_string(rows_) + " rows, " + std::to_string(bytes_) + " bytes, " +
         std::to_string(core_.dropped.load(std::memory_order_relaxed)) + " dropped";
}

}  // namespace

RecorderCore::RecorderCore(RecorderConfig c)
    : config(std::move(c)), header(telemetry_csv_header()) {
  buffer.reserve(2 * kRoundBytes);
}

void run_writer(RecorderCore& core) {
  Writer(core).run();
}

}  // namespace teleop::daemon::recorder_detail
