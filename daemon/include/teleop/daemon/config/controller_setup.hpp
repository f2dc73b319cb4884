#pragma once
// Maps the configuration onto the control library's TeleopController settings. The components'
// fields are named as the keys they are read from; the only translations are unit conversions
// (rate [Hz] -> period [s], [ms] -> [s], [deg] -> a rotation), each done here once and listed with
// the key it converts, so a component's issue at a converted field is reported at that key.
#include <span>
#include <string_view>

#include "teleop/control/haptic_renderer.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/daemon/config/config.hpp"

namespace teleop::daemon {

/// A field of a component's configuration the daemon fills by a unit conversion from a key.
struct UnitConversion {
  std::string_view field;  ///< path in the component's configuration, e.g. "device.period_s"
  std::string_view key;    ///< the key it is converted from, e.g. "loop.rate_hz"
};

/// Registration rotation from roll-pitch-yaw [deg] (R = Rz(yaw) Ry(pitch) Rx(roll)).
teleop::Matrix3 registration_from_rpy_deg(const std::array<double, 3>& rpy_deg);

/// Every controller tunable from `cfg`: TeleopControllerConfig is laid out as the file, so each
/// field is copied from the key of its path, but for controller_unit_conversions().
control::TeleopControllerConfig make_controller_config(const DaemonConfig& cfg);

/// The controller fields make_controller_config() converts to another unit: the registration
/// rotation from `registration_rpy_deg` [deg], the latency compensation's times from [ms].
[[nodiscard]] std::span<const UnitConversion> controller_unit_conversions() noexcept;

/// The device limits `haptics:` is checked against: the Phantom Omni's ratings (peak force,
/// smallest axis stiffness) at the loop period of `cfg`.
control::HapticDeviceLimits haptic_device_limits(const DaemonConfig& cfg);

/// Where the haptic renderer's device limits come from (haptic_device_limits()): the period from
/// `loop.rate_hz`, the ratings from the device `master.backend` selects.
[[nodiscard]] std::span<const UnitConversion> haptic_device_sources() noexcept;

}  // namespace teleop::daemon
