// Telemetry ring + CSV writer thread: the loop side, start/stop and the status (see recorder.hpp;
// the writer is recorder_writer.cpp, the monitor recorder_monitor.cpp).
#include "teleop/daemon/services/recorder.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "recorder_core.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/daemon/services/control_protocol.hpp"

namespace teleop::daemon {

using recorder_detail::errno_text;
using recorder_detail::RecorderCore;

namespace recorder_detail {

std::int64_t steady_now_ns() noexcept {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

std::string errno_text(int err) {
  std::array<char, 256> buf{};
  // GNU strerror_r: returns the message (maybe a static string, maybe buf).
  const char* text = ::strerror_r(err, buf.data(), buf.size());
  return text != nullptr ? std::string(text) : "errno " + std::to_string(err);
}

std::string size_text(std::uint64_t bytes) {
  constexpr std::uint64_t kMiB = std::uint64_t{1} << 20U;
  if (bytes >= kMiB && bytes % kMiB == 0) {
    return std::to_string(bytes / kMiB) + " MiB";
  }
  return std::to_string(bytes) + " bytes";
}

void RecorderCore::notify(Severity severity, const std::string& text) noexcept {
  try {
    const std::lock_guard<std::mutex> lock(notice_mutex);
    if (config.on_notice) {
      config.on_notice(severity, text);
    }
  } catch (...) {  // NOLINT(bugprone-empty-catch) a notice that cannot be delivered is dropped
  }
}

RecorderStatus RecorderCore::status() {
  RecorderStatus s;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    s.state = state;
    s.state_text = state_text;
    s.path = path;
    s.error = error;
  }
  s.active = s.state == RecordingState::kRecording;
  s.rows_written = rows.load(std::memory_order_acquire);
  s.bytes = bytes.load(std::memory_order_acquire);
  s.dropped = dropped.load(std::memory_order_relaxed);
  s.waits = waits.load(std::memory_order_relaxed);
  const std::int64_t began = write_began_ns.load(std::memory_order_acquire);
  if (began != 0) {
    s.writer_blocked_s =
        static_cast<double>(std::max<std::int64_t>(0, steady_now_ns() - began)) * 1e-9;
  }
  if (s.error.empty() && stalled.load(std::memory_order_relaxed)) {
    s.error = "lossless recording to " + s.path + ": the writer took no row for " +
              std::to_string(kLosslessStallTimeout.count()) +
              " s (disk stuck?); later rows were dropped and counted instead of waiting";
  }
  return s;
}

}  // namespace recorder_detail

namespace {

/// Opens `path` for a new recording: a new file (never an existing one), or an existing FIFO
/// that has a reader (a live consumer of the rows). Throws RecorderError.
int open_recording(const std::string& path) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  int err = fd < 0 ? errno : 0;
  struct stat st {};
  if (fd < 0 && err == EEXIST && ::stat(path.c_str(), &st) == 0 && S_ISFIFO(st.st_mode)) {
    // O_NONBLOCK: fail at once (ENXIO) instead of waiting for a reader; then blocking writes.
    fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
      err = errno;
      throw RecorderError("record start: cannot open the FIFO " + path + ": " + errno_text(err) +
                          (err == ENXIO ? " (nobody is reading it)" : ""));
    }
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK) != 0) {
      err = errno;
      (void)::close(fd);
      throw RecorderError("record start: cannot set up the FIFO " + path + ": " + errno_text(err));
    }
    return fd;
  }
  if (fd < 0) {
    throw RecorderError("record start: cannot create " + path + ": " + errno_text(err) +
                        (err == EEXIST ? " (choose a new name)" : ""));
  }
  return fd;
}

}  // namespace

std::string recording_name_problem(std::string_view name) {
  const auto allowed = [](char ch) {
    return (ch >= 'A' && ch <= 'Z') || (ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') ||
           ch == '.' || ch == '_' || ch == '-';
  };
  const char* why = nullptr;
  if (name.empty()) {
    why = "it is empty";
  } else if (name.size() > kMaxRecordingNameBytes) {
    why = "it is too long";
  } else if (name.find('/') != std::string_view::npos) {
    why = "it contains '/'";
  } else if (name.front() == '.' || name.front() == '-') {
    why = "it starts with '.' or '-'";
  } else if (!std::all_of(name.begin(), name.end(), allowed)) {
    why = "it contains a character outside A-Z a-z 0-9 . _ -";
  }
  if (why == nullptr) {
    return {};
  }
  return "recording name \"" + printable_text(name, 64) + "\" refused (" + why +
         "); allowed: a plain file name in the recording directory, 1.." +
         std::to_string(kMaxRecordingNameBytes) +
         " characters of A-Z a-z 0-9 . _ -, not starting with '.' or '-', e.g. run-01.csv";
}

Recorder::Recorder(RecorderConfig config) {
  if (config.decimation < 1) {
    throw RecorderError("recording decimation must be at least 1 (every cycle), not " +
                        std::to_string(config.decimation));
  }
  if (!(config.max_duration_s >= 0.0)) {
    throw RecorderError("recording max_duration_s must be >= 0 (0 = no cap), not " +
                        format_number(config.max_duration_s));
  }
  core_ = std::make_shared<RecorderCore>(std::move(config));
  writer_ = std::thread([core = core_] { recorder_detail::run_writer(*core); });
  monitor_ = std::thread([core = core_] { recorder_detail::run_monitor(*core); });
}

Recorder::~Recorder() {
  RecorderCore& c = *core_;
  try {
    (void)stop();
  } catch (...) {  // NOLINT(bugprone-empty-catch) a destructor must not throw
  }
  {
    const std::lock_guard<std::mutex> lock(c.mutex);
    c.quit = true;
    c.monitor_quit = true;
  }
  c.wake.notify_all();
  c.monitor_wake.notify_all();
  monitor_.join();
  bool done = false;
  {
    std::unique_lock<std::mutex> lock(c.mutex);
    done = c.wake.wait_for(lock, c.config.stop_timeout, [&c] { return c.writer_done; });
  }
  if (done) {
    writer_.join();
    return;
  }
  // Blocked in write(): the writer keeps the core alive and ends when the write returns; it
  // must not call back into whoever owned this recorder.
  {
    const std::lock_guard<std::mutex> lock(c.notice_mutex);
    c.config.on_notice = nullptr;
  }
  writer_.detach();
}

bool Recorder::active() const noexcept {
  return core_->active.load(std::memory_order_acquire);
}

bool Recorder::push(const TelemetryRecord& record) noexcept {
  RecorderCore& c = *core_;
  if (!c.active.load(std::memory_order_acquire)) {
    return false;
  }
  if (c.ring.try_push(record)) {
    return true;
  }
  if (c.config.lossless && !c.stalled.load(std::memory_order_relaxed)) {
    // Simulated time only (RecorderConfig::lossless): the loop has no deadline, so it may sleep.
    constexpr std::chrono::microseconds kSlice{200};
    c.waits.fetch_add(1, std::memory_order_relaxed);
    std::uint64_t seen = c.popped.load(std::memory_order_acquire);
    auto progress_at = std::chrono::steady_clock::now();
    while (c.active.load(std::memory_order_acquire) && !c.failed.load(std::memory_order_acquire)) {
      std::this_thread::sleep_for(kSlice);
      if (c.ring.try_push(record)) {
        return true;
      }
      const std::uint64_t popped = c.popped.load(std::memory_order_acquire);
      const auto now = std::chrono::steady_clock::now();
      if (popped != seen) {
        seen = popped;
        progress_at = now;
      } else if (now - progress_at >= kLosslessStallTimeout) {
        c.stalled.store(true, std::memory_order_relaxed);  // drop from now on, never hang
        break;
      }
    }
  }
  c.dropped.fetch_add(1, std::memory_order_relaxed);
  c.dropped_all.fetch_add(1, std::memory_order_relaxed);
  return false;
}

std::string Recorder::start(const std::string& file) {
  if (file.empty()) {
    throw RecorderError("record start: no file name given");
  }
  RecorderCore& c = *core_;
  {
    const std::lock_guard<std::mutex> lock(c.mutex);
    if (c.session_open) {
      if (c.state == RecordingState::kStopping) {
        throw RecorderError("record start: the previous recording " + c.path +
                            " is still being closed (its writer is blocked in write(): disk "
                            "stalled?); try again when 'teleopctl status' no longer says "
                            "stopping");
      }
      throw RecorderError("record start: already recording to " + c.path +
                          " (run 'record stop' first)");
    }
    c.session_open = true;  // claimed: a concurrent start() is refused
  }
  int fd = -1;
  std::string path;
  try {
    std::filesystem::path p(file);
    if (p.is_relative()) {
      p = std::filesystem::path(c.config.directory) / p;
    }
    std::error_code ec;
    const std::filesystem::path abs = std::filesystem::absolute(p, ec);
    path = ec ? p.string() : abs.lexically_normal().string();
    fd = open_recording(path);
  } catch (...) {
    const std::lock_guard<std::mutex> lock(c.mutex);
    c.session_open = false;
    throw;
  }
  {
    const std::lock_guard<std::mutex> lock(c.mutex);
    c.pending_fd = fd;
    c.path = path;
    c.error.clear();
    c.state = RecordingState::kRecording;
    c.state_text = "recording";
    c.rows.store(0, std::memory_order_relaxed);
    c.bytes.store(0, std::memory_order_relaxed);
    c.dropped.store(0, std::memory_order_relaxed);
    c.waits.store(0, std::memory_order_relaxed);
    c.failed.store(false, std::memory_order_relaxed);
    c.stalled.store(false, std::memory_order_relaxed);
    c.active.store(true, std::memory_order_release);
  }
  c.wake.notify_all();
  return path;
}

std::string Recorder::start_named(const std::string& name) {
  if (const std::string problem = recording_name_problem(name); !problem.empty()) {
    throw RecorderError("record start: " + problem);
  }
  return start((std::filesystem::path(core_->config.directory) / name).string());
}

RecorderStatus Recorder::stop() {
  return stop_waiting(core_->config.stop_timeout, true);
}

RecorderStatus Recorder::stop(std::chrono::milliseconds max_wait) {
  return stop_waiting(max_wait, false);
}

RecorderStatus Recorder::stop_waiting(std::chrono::milliseconds max_wait, bool while_progress) {
  RecorderCore& c = *core_;
  c.active.store(false, std::memory_order_release);
  std::string notice;
  {
    std::unique_lock<std::mutex> lock(c.mutex);
    if (c.session_open) {
      c.stop_requested = true;
      c.wake.notify_all();
      // A writer that makes progress (a slow disk, a long queue under a sanitizer) is waited
      // for; one that writes nothing for max_wait is given up on.
      bool closed = false;
      std::uint64_t seen = c.bytes.load(std::memory_order_acquire);
      for (;;) {
        closed = c.wake.wait_for(lock, max_wait, [&c] { return !c.session_open; });
        const std::uint64_t now_bytes = c.bytes.load(std::memory_order_acquire);
        if (closed || !while_progress || now_bytes == seen) {
          break;
        }
        seen = now_bytes;
      }
      const std::int64_t began = c.write_began_ns.load(std::memory_order_acquire);
      const double blocked_s =
          began == 0 ? 0.0 : static_cast<double>(recorder_detail::steady_now_ns() - began) * 1e-9;
      const double stall_s = static_cast<double>(c.config.stall_report_after.count()) * 1e-3;
      if (closed) {
        // done: the writer published the final state
      } else if (blocked_s < stall_s) {
        c.state = RecordingState::kStopping;  // a healthy writer finishing: not an error
        c.state_text = "stopping: writing the last rows";
      } else if (c.error.empty()) {  // stalled, said once
        const std::string why = "the writer has been blocked in write() to " + c.path + " for " +
                                format_fixed(blocked_s, 1) + " s (disk stalled?)";
        c.state = RecordingState::kStopping;
        c.state_text = "stopping: " + why +
                       "; the file is closed when the write returns, later rows are dropped";
        c.error = "record stop: gave up waiting " +
                  format_number(static_cast<double>(max_wait.count()) * 1e-3) +
                  " s for the writer: " + why;
        notice = "recording: " + c.error;
      }
    }
  }
  if (!notice.empty()) {
    c.notify(Severity::kError, notice);
  }
  return c.status();
}

RecorderStatus Recorder::status() const {
  return core_->status();
}

}  // namespace teleop::daemon
