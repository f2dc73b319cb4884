#pragma once
// Maps the configuration onto the control library's TeleopController settings.
#include "teleop/control/haptic_renderer.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/daemon/config/config.hpp"

namespace teleop::daemon {

/// `filter` with its sample rate set to the loop rate `rate_hz` [Hz].
control::FilterConfig to_control_filter(const control::FilterConfig& filter, double rate_hz);

/// Registration rotation from roll-pitch-yaw [deg] (R = Rz(yaw) Ry(pitch) Rx(roll)).
teleop::Matrix3 registration_from_rpy_deg(const std::array<double, 3>& rpy_deg);

/// Every controller tunable from `cfg` (filters, mapping, IK, limits, workspace, period).
control::TeleopControllerConfig make_controller_config(const DaemonConfig& cfg);

/// The device limits `haptics:` is checked against: the Phantom Omni's ratings (peak force,
/// smallest axis stiffness) at the loop period of `cfg`.
control::HapticDeviceLimits haptic_device_limits(const DaemonConfig& cfg);

}  // namespace teleop::daemon
