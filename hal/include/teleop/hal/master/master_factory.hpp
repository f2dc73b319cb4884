#pragma once
// Creates the configured master backend.
#include <memory>
#include <string>

#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_config.hpp"
#include "teleop/hal/master/master_device.hpp"

namespace teleop::hal {

/// The backend named by `config.backend` (mock, replay, openhaptics), not yet opened. `clock` must
/// outlive the device; with a SimClock the mock and replay default to being stepped by it. Throws
/// MasterError on invalid settings, or for openhaptics when this build has no OpenHaptics SDK.
[[nodiscard]] std::unique_ptr<MasterDevice> make_master_device(const MasterConfig& config,
                                                               Clock& clock);

/// True when this build includes the OpenHaptics backend (SDK found at configure time).
[[nodiscard]] bool openhaptics_backend_available() noexcept;

/// What to do when it does not: the message make_master_device() and the configuration loader give.
[[nodiscard]] std::string openhaptics_unavailable_message();

}  // namespace teleop::hal
