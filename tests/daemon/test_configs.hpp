#pragma once
// A complete, valid configuration as text (inline robot, two memory buses, emulated drives), for
// tests that mutate one key at a time.
#include <string>

namespace teleop::daemon::test {

/// The base configuration. Every line is unique so tests can replace it by text.
inline std::string base_config() {
  return R"(loop:
  rate_hz: 1000
  cpu: -1
  priority: 80
  require_realtime: false
  overrun_fault_after: 10
master:
  backend: mock
  rate_hz: 1000
  stale_age_ms: 5
  stale_fault_ms: 20
  jump_threshold_m: 0.01
  mock:
    scenario: conical_pendulum
    radius_m: 0.03
    frequency_hz: 0.5
    buttons:
      - {t_s: 0.5, buttons: 1}
filters:
  master: {type: moving_average, order: 15}
  slave: {type: none}
mapping:
  k: 1.0
  kp: 0.3
  kd: 0.001
  clutch: {button: 1, mode: hold}
slave:
  robot:
    name: test_arm
    joints:
      - {type: revolute, a_m: 0.0, alpha_rad: 1.5708, d_m: 0.0, min: -2.8, max: 2.8, max_velocity: 2.0}
      - {type: revolute, a_m: 0.4318, alpha_rad: 0.0, d_m: 0.0, min: -2.0, max: 2.0, max_velocity: 2.0}
      - {type: revolute, a_m: 0.0203, alpha_rad: -1.5708, d_m: 0.15005, min: -2.5, max: 2.5, max_velocity: 2.0}
      - {type: revolute, a_m: 0.0, alpha_rad: 1.5708, d_m: 0.4318, min: -4.6, max: 4.6, max_velocity: 3.0}
      - {type: revolute, a_m: 0.0, alpha_rad: -1.5708, d_m: 0.0, min: -1.7, max: 1.7, max_velocity: 3.0}
      - {type: revolute, a_m: 0.0, alpha_rad: 0.0, d_m: 0.1, min: -4.6, max: 4.6, max_velocity: 3.0}
  home: [0.0, -0.6, 0.6, 0.0, 0.8, 0.0]
  feedback: commanded
can:
  budget_ceiling_percent: 80
  buses:
    - {name: bus0, interface: mem0, backend: memory, bitrate_bps: 1000000}
    - {name: bus1, interface: mem1, backend: memory, bitrate_bps: 1000000}
  drives:
    - {bus: bus0, node_id: 1, counts_per_unit: 20860.76}
    - {bus: bus0, node_id: 2, counts_per_unit: 20860.76}
    - {bus: bus0, node_id: 3, counts_per_unit: 20860.76}
    - {bus: bus1, node_id: 4, counts_per_unit: 20860.76}
    - {bus: bus1, node_id: 5, counts_per_unit: 20860.76}
    - {bus: bus1, node_id: 6, counts_per_unit: 20860.76}
  drive_heartbeat_ms: 20
  heartbeat_timeout_ms: 50
  emulation:
    enabled: true
safety:
  max_joint_error_rad: 0.2
logging:
  level: info
)";
}

/// 1-based line of the first occurrence of `needle` in `text`, -1 when absent.
inline int line_of(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  if (pos == std::string::npos) {
    return -1;
  }
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i) {
    line += text[i] == '\n' ? 1 : 0;
  }
  return line;
}

/// `text` with the first occurrence of `from` replaced by `to` (the test fails loudly if `from`
/// is missing, through an empty result).
inline std::string replaced(const std::string& text, const std::string& from,
                            const std::string& to) {
  const std::size_t pos = text.find(from);
  if (pos == std::string::npos) {
    return {};
  }
  std::string out = text;
  out.replace(pos, from.size(), to);
  return out;
}

}  // namespace teleop::daemon::test
