#pragma once
// The OpenHaptics backend (Phantom Omni / Geomagic Touch through the vendor's HD API). Its source
// (hal/src/openhaptics/) is compiled only when the SDK is found (TELEOP_WITH_OPENHAPTICS), and in
// the tests against the project's stand-in of the HD API. The vendor header is not included here.
#include <memory>

#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_config.hpp"
#include "teleop/hal/master/master_device.hpp"

namespace teleop::hal {

/// Creates the OpenHaptics master for `config.openhaptics` (nothing touches the device before
/// open()). Scheme (OpenHaptics HD API, docs/reference.md#openhaptics-hd-api): open() =
/// hdInitDevice(name) + hdEnable/hdDisable (HD_FORCE_OUTPUT) + device info; start() =
/// hdScheduleAsynchronous(servo callback, HD_MAX_SCHEDULER_PRIORITY) + hdStartScheduler(); stop() =
/// hdStopScheduler() + hdUnschedule(); close() = hdDisableDevice(). The servo callback brackets
/// every read/write in hdBeginFrame/hdEndFrame, converts mm -> m and the third joint to relative,
/// and publishes the sample through a seqlock; an HD error in the callback publishes status kError
/// (message names the device and hdGetErrorString) and ends the callback. Timestamps come from
/// `clock`.
[[nodiscard]] std::unique_ptr<MasterDevice> make_openhaptics_master(const MasterConfig& config,
                                                                    Clock& clock);

}  // namespace teleop::hal
