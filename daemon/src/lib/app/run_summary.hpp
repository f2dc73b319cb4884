#pragma once
// teleopd's end-of-run lines (docs/operation.md; the demo reads them): the recording of the run,
// the summary of tracking, latency, loop, buses, scale, counters, limits, fixtures and watchdog.
#include <ostream>

#include "teleop/daemon/app/teleop_app.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/services/recorder.hpp"
#include "teleop/daemon/services/systemd_watchdog.hpp"

namespace teleop::daemon {

/// "recording: PATH (N rows, M dropped[, lossless: ...])[; state][; error: ...]" for the recording
/// of this run (`was_recording`: it was active at the end), and for a failed, capped or stuck one.
/// Prints nothing when there was none. `lossless`: the recorder's lossless mode (simulated time).
void print_recording_summary(const RecorderStatus& rs, bool was_recording, bool lossless,
                             std::ostream& os);

/// The "summary:" lines of the app: tracking vs the hand and vs the filtered master, latency,
/// loop timing, sample age, bus load, the motion scale k (x, y, z), counters, tip and orientation
/// limits, fixtures and force.
void print_run_summary(const TeleopApp& app, const DaemonConfig& cfg, std::ostream& os);

/// "summary: watchdog: ..." (pets, those during the stop and during fault resets, stalls).
void print_watchdog_summary(const WatchdogStats& ws, std::ostream& os);

}  // namespace teleop::daemon
