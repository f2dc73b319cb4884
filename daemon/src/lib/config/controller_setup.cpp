#include "teleop/daemon/config/controller_setup.hpp"

#include <numbers>

namespace teleop::daemon {

teleop::Matrix3 registration_from_rpy_deg(const std::array<double, 3>& rpy_deg) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(rpy_deg[2] * kDeg, teleop::Vector3::UnitZ()) *
          Eigen::AngleAxisd(rpy_deg[1] * kDeg, teleop::Vector3::UnitY()) *
          Eigen::AngleAxisd(rpy_deg[0] * kDeg, teleop::Vector3::UnitX()))
      .toRotationMatrix();
}

namespace {

teleop::Vector3 vector3(const std::array<double, 3>& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

control::TeleopControllerConfig make_controller_config(const DaemonConfig& cfg) {
  control::TeleopControllerConfig c;
  c.loop.rate_hz = cfg.loop.rate_hz;  // the controller's period is 1 / rate_hz
  c.filters.master = cfg.filters.master;
  c.filters.slave = cfg.filters.slave;
  control::ControllerMapping& m = c.mapping;
  m.k = vector3(cfg.mapping.k);
  m.registration = registration_from_rpy_deg(cfg.mapping.registration_rpy_deg);  // converted
  m.kp = cfg.mapping.kp;
  m.kd = cfg.mapping.kd;
  m.orientation_gain_per_s = cfg.mapping.orientation_gain_per_s;
  m.lock_translation = cfg.mapping.lock_translation;
  m.lock_orientation = cfg.mapping.lock_orientation;
  const LatencyCompensationSection& l = cfg.mapping.latency_compensation;
  // Converted [ms] -> [s] (controller_unit_conversions()); off is no latency.
  m.latency_compensation.latency_s = l.mode == LatencyMode::kOff ? 0.0 : l.latency_ms * 1e-3;
  m.latency_compensation.max_horizon_s = l.max_horizon_ms * 1e-3;
  m.latency_compensation.min_speed_m_s = l.min_speed_m_s;
  m.latency_compensation.ramp_in_s = l.ramp_in_ms * 1e-3;
  m.latency_compensation.max_offset_m = l.max_offset_m;
  control::ControllerSlave& s = c.slave;
  s.feedback = cfg.slave.feedback;
  s.workspace.min_m = vector3(cfg.slave.workspace.min_m);
  s.workspace.max_m = vector3(cfg.slave.workspace.max_m);
  const IkConfig& ik = cfg.slave.ik;
  s.ik.damping_max_m = ik.damping_max_m;
  s.ik.manipulability_threshold = ik.manipulability_threshold;
  s.ik.max_increment = teleop::JointVector::Constant(ik.max_increment);  // one for every joint
  s.ik.priority = ik.priority;
  s.ik.singular_value_threshold = ik.singular_value_threshold;
  s.ik.orientation_weight = ik.orientation_weight;
  c.safety.max_tip_speed_m_s = cfg.safety.max_tip_speed_m_s;
  c.fixtures = cfg.fixtures;
  return c;
}

std::span<const UnitConversion> controller_unit_conversions() noexcept {
  static constexpr UnitConversion kConversions[] = {
      {"mapping.registration", "mapping.registration_rpy_deg"},
      {"mapping.latency_compensation.latency_s", "mapping.latency_compensation.latency_ms"},
      {"mapping.latency_compensation.max_horizon_s", "mapping.latency_compensation.max_horizon_ms"},
      {"mapping.latency_compensation.ramp_in_s", "mapping.latency_compensation.ramp_in_ms"},
  };
  return kConversions;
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
