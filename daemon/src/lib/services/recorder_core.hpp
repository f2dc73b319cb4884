#pragma once
// What the Recorder, its writer thread and its monitor thread share (see recorder.hpp). The
// writer owns the file descriptor and the consumer side of the ring; `mutex` guards the fields
// marked so and is held only to copy or set them, never across file I/O, so status(), start()
// and stop() never wait for a write. The core lives as long as its last user: a writer blocked in
// write() when the Recorder goes away keeps it alive and ends on its own.
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>

#include "teleop/daemon/services/recorder.hpp"
#include "teleop/hal/core/spsc_ring.hpp"

namespace teleop::daemon::recorder_detail {

/// CLOCK_MONOTONIC now [ns] (steady_clock).
[[nodiscard]] std::int64_t steady_now_ns() noexcept;

/// `err` as text (strerror_r: thread-safe).
[[nodiscard]] std::string errno_text(int err);

/// "1024 MiB" for a whole number of MiB, else "1500 bytes".
[[nodiscard]] std::string size_text(std::uint64_t bytes);

/// The shared state.
struct RecorderCore {
  /// Uses `c` (validated by the Recorder); allocates the writer's buffers here, on the
  /// constructing thread, so the writer allocates nothing while it records.
  explicit RecorderCore(RecorderConfig c);

  RecorderConfig config;  ///< settings (on_notice is read under notice_mutex)
  hal::SpscRing<TelemetryRecord, Recorder::kRingCapacity> ring;  ///< loop -> writer

  // Loop side and counters (lock-free).
  std::atomic<bool> active{false};              ///< push() queues records
  std::atomic<std::uint64_t> dropped{0};        ///< records lost this file
  std::atomic<std::uint64_t> dropped_all{0};    ///< records lost since construction (monitor)
  std::atomic<std::uint64_t> waits{0};          ///< lossless waits this file
  std::atomic<std::uint64_t> popped{0};         ///< records taken by the writer (lossless progress)
  std::atomic<bool> failed{false};              ///< the writer failed: a lossless wait gives up
  std::atomic<bool> stalled{false};             ///< a lossless push gave up on a stuck writer
  std::atomic<std::uint64_t> rows{0};           ///< rows written this file
  std::atomic<std::uint64_t> bytes{0};          ///< bytes written this file
  std::atomic<std::int64_t> write_began_ns{0};  ///< steady time the write in progress began; 0

  std::mutex mutex;              ///< guards the fields below; never held across I/O
  std::condition_variable wake;  ///< writer: work to do; stop(): the file was closed
  int pending_fd{-1};            ///< a file start() opened, not yet taken by the writer
  bool session_open{false};      ///< a file is pending or open in the writer
  bool stop_requested{false};    ///< stop(): write the rest and close
  bool quit{false};              ///< the destructor: end the writer when no file is open
  bool writer_done{false};       ///< the writer thread has returned
  RecordingState state{RecordingState::kOff};  ///< what the recording does
  std::string state_text{"off"};               ///< state spelled out
  std::string path;                            ///< current (or last) file
  std::string error;                           ///< last error, "" when none

  std::condition_variable monitor_wake;  ///< wakes the monitor early (with `mutex`)
  bool monitor_quit{false};              ///< guarded by `mutex`: end the monitor

  // The writer's alone (allocated by the constructor).
  std::string header;  ///< the CSV header line
  std::string buffer;  ///< rows formatted in a round

  std::mutex notice_mutex;  ///< serialises notices; the destructor clears config.on_notice

  /// Calls config.on_notice (if set) with `text`; never throws.
  void notify(Severity severity, const std::string& text) noexcept;
  /// Fills a status from the atomics and, under `mutex`, the texts.
  [[nodiscard]] RecorderStatus status();
};

/// The writer thread's body: takes files from start(), formats rows, writes them with no lock
/// held, applies the caps, closes on stop. Returns when `quit` is set and no file is open.
void run_writer(RecorderCore& core);

/// The monitor thread's body: once a second reports the rows dropped in that second; reports a
/// write that has not returned after stall_report_after, and its end. Returns when
/// `monitor_quit` is set.
void run_monitor(RecorderCore& core);

}  // namespace teleop::daemon::recorder_detail
