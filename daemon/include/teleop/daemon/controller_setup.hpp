#pragma once
// Maps the configuration onto the control library's TeleopController settings.
#include "teleop/control/teleop_controller.hpp"
#include "teleop/daemon/config.hpp"

namespace teleop::daemon {

/// A filter section as the control library's FilterConfig at `rate_hz` [Hz].
control::FilterConfig to_control_filter(const FilterSection& filter, double rate_hz);

/// Registration rotation from roll-pitch-yaw [deg] (R = Rz(yaw) Ry(pitch) Rx(roll)).
control::Matrix3 registration_from_rpy_deg(const std::array<double, 3>& rpy_deg);

/// Every controller tunable from `cfg` (filters, mapping, IK, limits, workspace, period).
control::TeleopControllerConfig make_controller_config(const DaemonConfig& cfg);

}  // namespace teleop::daemon
