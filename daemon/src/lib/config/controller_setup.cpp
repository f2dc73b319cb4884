#include "teleop/daemon/config/controller_setup.hpp"

#include <numbers>

namespace teleop::daemon {

control::FilterConfig to_control_filter(const control::FilterConfig& filter, double rate_hz) {
  control::FilterConfig out = filter;
  out.sample_rate_hz = rate_hz;
  return out;
}

teleop::Matrix3 registration_from_rpy_deg(const std::array<double, 3>& rpy_deg) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(rpy_deg[2] * kDeg, teleop::Vector3::UnitZ()) *
          Eigen::AngleAxisd(rpy_deg[1] * kDeg, teleop::Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy_deg[0] * kDeg, teleop::Vector3::UnitX()))
      .toRotationMatrix();
}

control::TeleopControllerConfig make_controller_config(const DaemonConfig& cfg) {
  control::TeleopControllerConfig c;
  c.master_filter = to_control_filter(cfg.filters.master, cfg.loop.rate_hz);
  c.slave_filter = to_control_filter(cfg.filters.slave, cfg.loop.rate_hz);
  c.scale = teleop::Vector3(cfg.mapping.k[0], cfg.mapping.k[1], cfg.mapping.k[2]);
  c.registration = registration_from_rpy_deg(cfg.mapping.registration_rpy_deg);
  c.kp = cfg.mapping.kp;
  c.kd = cfg.mapping.kd;
  c.orientation_gain = cfg.mapping.orientation_gain_per_s;
  c.lock_translation = cfg.mapping.lock_translation;
  c.lock_orientation = cfg.mapping.lock_orientation;
  c.feedback = cfg.slave.feedback;
  c.ik_damping_max = cfg.slave.ik.damping_max_m;
  c.manipulability_threshold = cfg.slave.ik.manipulability_threshold;
  c.ik_priority = cfg.slave.ik.priority;
  c.singular_value_threshold = cfg.slave.ik.singular_value_threshold;
  c.orientation_weight = cfg.slave.ik.orientation_weight;
  c.max_increment = teleop::JointVector::Constant(cfg.slave.ik.max_increment);
  const auto& w = cfg.slave.workspace;
  c.workspace_min = teleop::Vector3(w.min_m[0], w.min_m[1], w.min_m[2]);
  c.workspace_max = teleop::Vector3(w.max_m[0], w.max_m[1], w.max_m[2]);
  c.nominal_period_s = 1.0 / cfg.loop.rate_hz;
  c.max_tip_speed_m_s = cfg.safety.max_tip_speed_m_s;
  const LatencyCompensationSection& l = cfg.mapping.latency_compensation;
  c.latency_compensation.latency_s = l.mode == LatencyMode::kOff ? 0.0 : l.latency_ms * 1e-3;
  c.latency_compensation.max_horizon_s = l.max_horizon_ms * 1e-3;
  c.latency_compensation.min_speed_m_s = l.min_speed_m_s;
  c.latency_compensation.ramp_s = l.ramp_in_ms * 1e-3;
  c.latency_compensation.max_offset_m = l.max_offset_m;
  c.fixtures = cfg.fixtures;
  return c;
}

control::HapticDeviceLimits haptic_device_limits(const DaemonConfig& cfg) {
  control::HapticDeviceLimits d;  // the Phantom Omni's ratings (docs/reference.md)
  d.period_s = cfg.loop.period_s();
  return d;
}

std::span<const UnitConversion> haptic_device_sources() noexcept {
  static constexpr UnitConversion kSources[] = {
      {"device.period_s", "loop.rate_hz"},
      {"device", "master.backend"},
  };
  return kSources;
}

}  // namespace teleop::daemon
