#pragma once
// Scripting side of the test-only HD API stand-in: device data per servo tick, injectable failures,
// and a log of the API calls so tests can check the vendor scheme (order, frames, priority).
#include <HD/hd.h>

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace teleop::test::hd_standin {

/// What the device reports in one servo tick (HD units: mm, mm/s, rad).
struct DeviceState {
  std::array<double, 3> position_mm{};
  std::array<double, 3> velocity_mmps{};
  std::array<double, 16> transform{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};  ///< col-major
  std::array<double, 3> joints_rad{};  ///< third joint relative to the base (as the HD API)
  std::array<double, 3> gimbal_rad{};
  int buttons{0};
};

/// Script: device state for servo tick `tick` (0-based).
using Script = std::function<DeviceState(std::uint64_t tick)>;

/// Resets everything (no device, no callbacks, empty log, known device "Default Device" as a
/// Touch names it, calibrated, style inkwell).
void reset();
/// Device names hdInitDevice accepts (HD_DEFAULT_DEVICE always maps to the first).
void set_known_devices(std::vector<std::string> names);
/// Makes hdInitDevice fail with `code` even for a known name.
void fail_init(HDerror code, int internal_code);
/// Makes hdStartScheduler fail with `code`.
void fail_start_scheduler(HDerror code);
/// Raises HD_COMM_ERROR (internal code `internal_code`) inside the frame of servo tick `tick`.
void fail_comm_at_tick(std::uint64_t tick, int internal_code);
/// Pushes `code` onto the error stack at the end of the frame of servo tick `tick` (any class:
/// force errors such as HD_WARM_MOTORS, device, scheduler errors).
void raise_at_tick(std::uint64_t tick, HDerror code, int internal_code);
/// Pushes `code` onto the error stack now (e.g. a leftover from an earlier program step).
void push_error(HDerror code, int internal_code);
/// Entries on the error stack.
std::size_t pending_errors();
/// Calibration styles the device supports (HD_CALIBRATION_STYLE; default inkwell).
void set_calibration_styles(int mask);
/// The state hdCheckCalibration() reports: HD_CALIBRATION_OK, _NEEDS_UPDATE or
/// _NEEDS_MANUAL_INPUT. While not OK the device reports what an uncalibrated Omni does: joint
/// angles 0 and the position of the zero pose, (0, -110, -35) mm, whatever the script says.
void set_calibration(HDenum state);
/// The stylus goes into the inkwell: a device waiting for manual input then needs an update.
void put_in_inkwell();
/// Styles passed to hdUpdateCalibration, in order.
const std::vector<HDenum>& calibration_updates();
/// The rate passed to hdSetSchedulerRate (0: never called).
unsigned long scheduler_rate();
/// hdUnschedule calls on a callback that had already returned HD_CALLBACK_DONE (must stay 0: the
/// SDK has no callback to remove then).
std::size_t unschedules_of_finished();
/// Sets the device data script.
void set_script(Script script);
/// Runs `n` servo ticks: each calls every scheduled callback once (only while the scheduler runs
/// and is not paused); a callback returning HD_CALLBACK_DONE is removed. Returns callbacks invoked.
std::size_t tick(std::size_t n);
/// Pauses the servo loop (the scheduler "stops" calling back while still nominally running).
void pause_scheduler(bool paused);

/// Log of API calls by name, in order ("hdInitDevice", "hdBeginFrame", ...).
const std::vector<std::string>& calls();
/// Priority passed to the last hdScheduleAsynchronous.
unsigned last_priority();
/// Last force sent with hdSetDoublev(HD_CURRENT_FORCE) [N], and how many were sent.
std::array<double, 3> last_force();
/// Number of hdSetDoublev(HD_CURRENT_FORCE) calls.
std::size_t force_writes();
/// Whether HD_FORCE_OUTPUT is enabled.
bool force_output_enabled();
/// Reads/writes of HD_CURRENT_* outside hdBeginFrame/hdEndFrame (must stay 0).
std::size_t out_of_frame_accesses();
/// Number of callbacks currently scheduled.
std::size_t scheduled_callbacks();
/// Whether the device is initialised (not yet disabled).
bool device_open();

}  // namespace teleop::test::hd_standin
