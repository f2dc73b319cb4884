#pragma once
// Per-cycle recording: the loop pushes TelemetryRecords (wait-free, allocation-free) into an SPSC
// ring; a writer thread turns them into CSV rows (telemetry_csv.hpp) and writes them. Recording is
// started and stopped at run time (control socket `record start FILE` / `record stop`, or the
// config). The writer never holds a lock that push(), status(), start() or stop() need while it
// does file I/O, so a stalled disk costs rows (dropped and counted), never the loop or the socket;
// a monitor thread reports drops, stalls, failures and caps at the time (RecorderConfig::
// on_notice). In lossless mode (simulated time only) the loop waits for the writer instead of
// dropping. docs/recording.md.
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <thread>

#include "teleop/core/error.hpp"
#include "teleop/daemon/exchange/event_record.hpp"
#include "teleop/daemon/exchange/telemetry_record.hpp"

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

/// Receives what the recorder has to tell at the moment it happens (a write error, drops, a
/// stalled writer, a cap reached): called on the recorder's threads, never on the loop's; must
/// not block (teleopd logs it through the async logger).
using RecorderNotice = std::function<void(Severity severity, const std::string& text)>;

/// Default size cap of one recording [bytes] (1 GiB ≈ 36 min at 1 kHz without decimation).
inline constexpr std::uint64_t kDefaultRecordingMaxBytes = std::uint64_t{1} << 30U;
/// Default duration cap of one recording [s] (loop clock, from the file's first row).
inline constexpr double kDefaultRecordingMaxDurationS = 3600.0;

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
  /// Size cap of a file, header included [bytes]; 0 = none. The row that would pass it is not
  /// written: the recording stops with complete rows and the state says why.
  std::uint64_t max_bytes{kDefaultRecordingMaxBytes};
  /// Duration cap of a file [s of loop time from its first row]; 0 = none. A row later than it
  /// is not written: the recording stops and the state says why.
  double max_duration_s{kDefaultRecordingMaxDurationS};
  /// How long stop() waits for the writer to write the rest and close the file [ms]; a writer
  /// blocked in write() longer is left to finish on its own, and stop() says so.
  std::chrono::milliseconds stop_timeout{2000};
  /// A write that has not returned after this long is reported as a stall [ms].
  std::chrono::milliseconds stall_report_after{1000};
  /// Where notices go (may be empty).
  RecorderNotice on_notice{};
};

/// How long a lossless push() waits for a writer that takes no record at all before it gives up
/// and drops instead (the writer is stuck, e.g. on a hung disk) [s of real time].
inline constexpr std::chrono::seconds kLosslessStallTimeout{2};

/// What a recording is doing (RecorderStatus::state_text spells it out).
enum class RecordingState : std::uint8_t {
  kOff = 0,          ///< nothing recorded since start-up ("off")
  kRecording = 1,    ///< a file is open and rows are being written ("recording")
  kStopping = 2,     ///< stopped, the writer still writing the last rows (or blocked in write())
  kStopped = 3,      ///< stopped by stop() ("stopped")
  kFailed = 4,       ///< a write or close failed ("failed: <error>")
  kSizeCap = 5,      ///< RecorderConfig::max_bytes reached ("stopped: size cap N MiB reached")
  kDurationCap = 6,  ///< RecorderConfig::max_duration_s reached
};

/// What `teleopctl status` shows about recording.
struct RecorderStatus {
  bool active{false};                          ///< a file is open and rows are being written
  RecordingState state{RecordingState::kOff};  ///< what the recording is doing
  /// "recording", "stopped", "failed: write to F failed: No space left on device", "stopped:
  /// size cap 1024 MiB reached", ... (docs/recording.md, "States").
  std::string state_text{"off"};
  std::string path;               ///< current (or last) file
  std::uint64_t rows_written{0};  ///< rows in the current (or last) file
  std::uint64_t bytes{0};         ///< bytes written to it, header included
  std::uint64_t dropped{0};       ///< records lost because the ring was full (this file)
  std::uint64_t waits{0};         ///< lossless mode: pushes that waited for the writer (this file)
  /// How long the write in progress has not returned [s]; 0 when the writer is not in a write.
  double writer_blocked_s{0.0};
  std::string error;  ///< last write/open/close error, "" when none
};

namespace recorder_detail {
struct RecorderCore;
}  // namespace recorder_detail

/// Telemetry ring + CSV writer thread + monitor thread. Decimation is done by the writer: the
/// loop pushes every cycle, so a transition between two kept cycles is never missed and the loop
/// side is unchanged.
class Recorder {
 public:
  /// Ring capacity [records] (8192 ≈ 8 s at 1 kHz of writer stall before a drop).
  static constexpr std::size_t kRingCapacity = 8192;

  /// Starts the writer and monitor threads (idle until start()). Throws RecorderError on a
  /// decimation < 1 or a negative cap.
  explicit Recorder(RecorderConfig config = {});
  /// Stops any recording (bounded by stop_timeout) and ends the threads; a writer still blocked
  /// in write() is left to end on its own (it owns what it uses) instead of hanging the exit.
  ~Recorder();
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  Recorder(Recorder&&) = delete;
  Recorder& operator=(Recorder&&) = delete;

  /// Loop side (single producer): queues `record` when recording. When the ring is full it counts
  /// a drop (wait-free, no allocation, no lock), or in lossless mode waits for the writer (sleeps
  /// in short slices; no allocation, no lock) until there is room, the writer fails or stalls
  /// (then the drop is counted). Returns true when queued.
  bool push(const TelemetryRecord& record) noexcept;
  /// Loop side: true while recording (cheap; lets the loop skip filling a record).
  [[nodiscard]] bool active() const noexcept;

  /// Opens `file` (relative names under config.directory; an existing file is never
  /// overwritten, an existing FIFO with a reader is written to), starts recording; the writer
  /// writes the header. Returns the absolute path. Throws RecorderError (already recording, the
  /// previous file still being closed, cannot open).
  std::string start(const std::string& file);
  /// start() for a name from outside (the control socket): `name` must pass
  /// recording_name_problem(), and the file is created in config.directory. Throws RecorderError
  /// naming the rule otherwise.
  std::string start_named(const std::string& name);
  /// Stops recording: the writer writes every queued row and closes the file; waits for that as
  /// long as the writer makes progress, and gives up when it writes nothing for
  /// config.stop_timeout (then the state is kStopping and the error says why). Returns the
  /// status. No-op (returns the last status) when not recording.
  RecorderStatus stop();
  /// stop() that waits at most `max_wait` (the control socket's thread, which must answer a
  /// disengage at once): when the writer has not closed the file by then the state is kStopping,
  /// "stopping: writing the last rows" (the writer closes it on its own), or, when its write has
  /// not returned for config.stall_report_after, the stalled stop of stop().
  RecorderStatus stop(std::chrono::milliseconds max_wait);
  /// Current status; never waits for the writer's I/O.
  [[nodiscard]] RecorderStatus status() const;

 private:
  RecorderStatus stop_waiting(std::chrono::milliseconds max_wait, bool while_progress);

  std::shared_ptr<recorder_detail::RecorderCore> core_;
  std::thread writer_;
  std::thread monitor_;
};

}  // namespace teleop::daemon
