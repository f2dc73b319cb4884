#pragma once
// Per-cycle recording: the loop pushes TelemetryRecords (wait-free, allocation-free) into an SPSC
// ring; a writer thread turns them into CSV rows (telemetry_csv.hpp). Recording is started and
// stopped at run time (control socket `record start FILE` / `record stop`, or the config).
// In lossless mode (simulated time only) the loop waits for the writer instead of dropping.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>

#include "teleop/control/error.hpp"
#include "teleop/daemon/telemetry_record.hpp"
#include "teleop/hal/core/spsc_ring.hpp"

namespace teleop::daemon {

/// A recording could not be started (bad path, permission, already recording, ...).
class RecorderError : public Error {
 public:
  using Error::Error;
};

/// Longest recording name accepted by Recorder::start_named() [bytes].
inline constexpr std::size_t kMaxRecordingNameBytes = 128;

/// Why `name` cannot name a recording started from the control socket, or "" when it can: a
/// plain file name of 1..kMaxRecordingNameBytes characters from A-Z a-z 0-9 . _ - that does not
/// start with '.' or '-' (so no directory, no "..", no hidden file, no option-like name, no
/// control character). The message shows the name with unprintable bytes as \xNN.
[[nodiscard]] std::string recording_name_problem(std::string_view name);

/// Recorder settings (the `recording:` section of the config).
struct RecorderConfig {
  /// The recording directory: where start_named() and relative start() paths create files
  /// ("." = the daemon's working directory, /var/lib/teleopd under systemd).
  std::string directory{"."};
  std::chrono::milliseconds writer_period{10};  ///< writer thread wake-up period [ms]
  /// Write every n-th cycle (1 = every cycle), counted from the first row of the file; a cycle
  /// whose state or clutch differs from the cycle before is written too (docs/recording.md).
  int decimation{1};
  /// Lossless mode, for a loop on simulated time (no deadline): push() waits for the writer when
  /// the ring is full instead of dropping. The wait ends when the writer fails (the drop is
  /// counted, the error reported) or makes no progress for kLosslessStallTimeout. Never on the
  /// real clock: there push() must not block.
  bool lossless{false};
};

/// How long a lossless push() waits for a writer that takes no record at all before it gives up
/// and drops instead (the writer is stuck, e.g. on a hung disk) [s of real time].
inline constexpr std::chrono::seconds kLosslessStallTimeout{2};

/// What `teleopctl status` shows about recording.
struct RecorderStatus {
  bool active{false};             ///< a file is open and rows are being written
  std::string path;               ///< current (or last) file
  std::uint64_t rows_written{0};  ///< rows in the current (or last) file
  std::uint64_t dropped{0};       ///< records lost because the ring was full (this file)
  std::uint64_t waits{0};         ///< lossless mode: pushes that waited for the writer (this file)
  std::string error;              ///< last write/open error, "" when none
};

/// Telemetry ring + CSV writer thread. Decimation is done by the writer: the loop pushes every
/// cycle, so a transition between two kept cycles is never missed and the loop side is unchanged.
class Recorder {
 public:
  /// Ring capacity [records] (8192 ≈ 8 s at 1 kHz of writer stall before a drop).
  static constexpr std::size_t kRingCapacity = 8192;

  /// Starts the writer thread (idle until start()). Throws RecorderError on a decimation < 1.
  explicit Recorder(RecorderConfig config = {});
  /// Stops any recording (flushing it) and joins the writer thread.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;

  /// Loop side (single producer): queues `record` when recording. When the ring is full it counts
  /// a drop (wait-free, no allocation, no lock), or in lossless mode waits for the writer (sleeps
  /// in short slices; no allocation, no lock) until there is room, the writer fails or stalls
  /// (then the drop is counted). Returns true when queued.
  bool push(const TelemetryRecord& record) noexcept;
  /// Loop side: true while recording (cheap; lets the loop skip filling a record).
  [[nodiscard]] bool active() const noexcept { return active_.load(std::memory_order_acquire); }

  /// Opens `file` (relative names under config.directory), writes the header, starts recording.
  /// Returns the absolute path. Throws RecorderError (already recording, cannot open).
  std::string start(const std::string& file);
  /// start() for a name from outside (the control socket): `name` must pass
  /// recording_name_problem(), and the file is created in config.directory. Throws RecorderError
  /// naming the rule otherwise.
  std::string start_named(const std::string& name);
  /// Stops recording: writes every queued row, closes the file. Returns its status. No-op
  /// (returns the last status) when not recording.
  RecorderStatus stop();
  /// Current status.
  [[nodiscard]] RecorderStatus status() const;

 private:
  void run();
  /// Lossless push() on a full ring: waits for room; false (a drop) when the writer fails/stalls.
  bool push_waiting(const TelemetryRecord& record) noexcept;
  /// Writes queued rows; true when it stopped at the per-round bound with rows left (mutex_ held).
  bool drain_locked();
  void close_locked();                                 // mutex_ held
  [[nodiscard]] RecorderStatus status_locked() const;  // mutex_ held
  /// Whether `record` becomes a row under the decimation (mutex_ held; sees every record).
  bool keep_locked(const TelemetryRecord& record) noexcept;

  RecorderConfig config_;
  std::unique_ptr<hal::SpscRing<TelemetryRecord, kRingCapacity>> ring_;
  std::atomic<bool> active_{false};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> waits_{0};
  std::atomic<std::uint64_t> popped_{0};  // records taken by the writer (lossless progress)
  std::atomic<bool> failed_{false};       // the writer failed (error_ says why) or stalled
  std::atomic<bool> stalled_{false};      // a lossless push gave up on a stuck writer
  mutable std::mutex mutex_;              // guards everything below and the consumer side of ring_
  std::FILE* file_{nullptr};
  std::string path_;
  std::string buffer_;
  std::uint64_t rows_{0};
  std::int64_t t0_ns_{0};
  bool have_t0_{false};
  std::uint64_t first_cycle_{0};  // cycle of the file's first row (decimation grid)
  bool have_previous_{false};     // previous_* hold the record before this one
  DaemonState previous_state_{DaemonState::kInit};
  bool previous_clutch_{false};
  std::string error_;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace teleop::daemon
