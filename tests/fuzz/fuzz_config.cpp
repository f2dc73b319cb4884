// Fuzz target: the daemon's YAML configuration from text (parse_config), the path --check-config
// and start-up take after reading the file. Robot files resolve against the source tree's config/
// (as for config/teleopd.yaml), so the shipped robots/*.yaml load.
// Invariants: nothing but ConfigError escapes; every issue has a message; a configuration that
// loads has every value within its key's range in the key table (config_keys.cpp, against which
// docs/configuration.md is checked), exactly 6 drives on configured buses with unique node ids
// and joints, joint limits from the robot, and loads again to the same values (deterministic).
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <string_view>
#include <utility>

#include "fuzz_check.hpp"
#include "teleop/daemon/config/config_keys.hpp"
#include "teleop/daemon/config/config_loader.hpp"

namespace {

namespace td = teleop::daemon;

/// `value` lies within the range the key table gives `path` (the one the loader enforces and
/// docs/configuration.md documents): ranges are never written twice, not even in the fuzzer.
void check_key(double value, std::string_view path, const char* expr) {
  const td::ConfigKey* key = td::find_config_key(path);
  FUZZ_CHECK(key != nullptr && key->range.has_value(),
             std::string(path) + " is a key with a range in the key table");
  const td::KeyRange& r = *key->range;
  const bool ok = std::isfinite(value) && r.contains(value);
  FUZZ_CHECK(ok, std::string(expr) + " = " + std::to_string(value) + " outside " +
                     std::string(path) + "'s range " + r.describe());
}

#define FUZZ_KEY(value, path) check_key(static_cast<double>(value), path, #value)

void check_loaded(const td::DaemonConfig& c) {
  FUZZ_KEY(c.loop.rate_hz, "loop.rate_hz");
  FUZZ_KEY(c.loop.priority, "loop.priority");
  FUZZ_KEY(c.loop.cpu, "loop.cpu");
  FUZZ_KEY(c.loop.stack_prefault_kib, "loop.stack_prefault_kib");
  FUZZ_KEY(c.loop.overrun_fault_after, "loop.overrun_fault_after");
  FUZZ_CHECK(c.loop.period_ns() >= 250'000 && c.loop.period_ns() <= 10'000'000,
             "the loop period follows from rate_hz");
  FUZZ_KEY(c.master.hal.rate_hz, "master.rate_hz");
  FUZZ_KEY(c.master.hal.stale_age_ms, "master.stale_age_ms");
  FUZZ_KEY(c.master.stale_fault_ms, "master.stale_fault_ms");
  FUZZ_CHECK(c.master.stale_fault_ms >= c.master.hal.stale_age_ms,
             "master.stale_fault_ms >= master.stale_age_ms");
  FUZZ_KEY(c.master.jump_threshold_m, "master.jump_threshold_m");
  FUZZ_KEY(c.master.orientation_jump_rad, "master.orientation_jump_rad");
  for (const teleop::control::FilterConfig* f : {&c.filters.master, &c.filters.slave}) {
    FUZZ_KEY(f->order, "filters.*.order");
    FUZZ_KEY(f->cutoff_hz, "filters.*.cutoff_hz");
    FUZZ_KEY(f->beta, "filters.*.beta");
  }
  for (const double k : c.mapping.k) {
    FUZZ_KEY(k, "mapping.k");
  }
  for (const double a : c.mapping.registration_rpy_deg) {
    FUZZ_KEY(a, "mapping.registration_rpy_deg");
  }
  FUZZ_KEY(c.mapping.kp, "mapping.kp");
  FUZZ_KEY(c.mapping.kd, "mapping.kd");
  FUZZ_KEY(c.mapping.orientation_gain_per_s, "mapping.orientation_gain_per_s");
  FUZZ_KEY(c.mapping.clutch.button, "mapping.clutch.button");
  FUZZ_CHECK(c.slave.robot.joints.size() == 6, "a 6-joint robot");
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& j = c.slave.robot.joints[i];
    FUZZ_CHECK(std::isfinite(j.min) && std::isfinite(j.max) && j.min < j.max,
               "joint " + std::to_string(i) + " has finite limits min < max");
    FUZZ_CHECK(c.slave.home[i] >= j.min && c.slave.home[i] <= j.max,
               "home of joint " + std::to_string(i) + " within its limits");
  }
  for (std::size_t a = 0; a < 3; ++a) {
    FUZZ_CHECK(c.slave.workspace.min_m[a] < c.slave.workspace.max_m[a], "workspace min < max");
  }
  FUZZ_KEY(c.slave.ik.max_increment, "slave.ik.max_increment");
  FUZZ_KEY(c.safety.max_joint_error_rad, "safety.max_joint_error_rad");
  FUZZ_KEY(c.safety.max_master_speed_m_s, "safety.max_master_speed_m_s");
  FUZZ_KEY(c.safety.master_speed_window_ms, "safety.master_speed_window_ms");
  FUZZ_KEY(c.safety.max_master_angular_speed_rad_s, "safety.max_master_angular_speed_rad_s");
  FUZZ_KEY(c.safety.max_tip_speed_m_s, "safety.max_tip_speed_m_s");
  FUZZ_KEY(c.safety.max_tracking_error_m, "safety.max_tracking_error_m");
  FUZZ_KEY(c.recording.decimation, "recording.decimation");
  FUZZ_CHECK(c.control_socket.mode <= 0777U, "control_socket.mode is a file mode");
  const auto& sys = c.can.system;
  FUZZ_CHECK(!sys.buses.empty() && sys.buses.size() == c.can.bus_backends.size(),
             "one backend per bus");
  FUZZ_CHECK(sys.drives.size() == 6, "exactly 6 drives");
  FUZZ_CHECK(std::abs(sys.cycle_period_s * c.loop.rate_hz - 1.0) < 1e-12,
             "the drive cycle is the loop period");
  std::set<std::string> buses;
  for (const auto& b : sys.buses) {
    FUZZ_CHECK(buses.insert(b.name).second, "unique bus names");
    FUZZ_KEY(b.bitrate_bps, "can.buses[i].bitrate_bps");
    FUZZ_KEY(b.feedback_every_n_sync, "can.buses[i].feedback_every_n_sync");
    FUZZ_KEY(b.budget_ceiling_percent, "can.buses[i].budget_ceiling_percent");
  }
  std::set<std::pair<std::string, int>> nodes;
  std::set<int> joints;
  for (const auto& d : sys.drives) {
    FUZZ_CHECK(buses.count(d.bus) == 1, "a drive sits on a configured bus");
    FUZZ_KEY(d.node_id, "can.drives[i].node_id");
    FUZZ_CHECK(d.node_id != sys.master_node_id, "a drive is not the master's node id");
    FUZZ_CHECK(nodes.insert({d.bus, d.node_id}).second, "unique node ids per bus");
    FUZZ_CHECK(d.joint >= 0 && d.joint < 6 && joints.insert(d.joint).second,
               "one drive per joint 0..5");
    FUZZ_KEY(d.counts_per_unit, "can.drives[i].counts_per_unit");
    FUZZ_CHECK(d.sign == 1 || d.sign == -1, "sign is +1 or -1");
    const auto& j = c.slave.robot.joints[static_cast<std::size_t>(d.joint)];
    FUZZ_CHECK(d.min_position == j.min && d.max_position == j.max,
               "drive limits come from the robot's joint");
  }
  FUZZ_CHECK(sys.heartbeat_timeout_ms > sys.drive_heartbeat_ms,
             "heartbeat timeout above the drives' heartbeat period");
  FUZZ_KEY(sys.tpdo_miss_limit, "can.tpdo_miss_limit");
  FUZZ_KEY(sys.heartbeat_timeout_ms, "can.heartbeat_timeout_ms");
}

bool same(const td::DaemonConfig& a, const td::DaemonConfig& b) {
  return a.loop.rate_hz == b.loop.rate_hz && a.mapping.k == b.mapping.k &&
         a.slave.home == b.slave.home && a.can.system.drives.size() == b.can.system.drives.size() &&
         a.safety.max_joint_error_rad == b.safety.max_joint_error_rad &&
         a.control_socket.path == b.control_socket.path &&
         a.master.hal.backend == b.master.hal.backend;
}

}  // namespace

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Robot files named in the text are read from disk through the bounded reader, which refuses
  // device nodes, FIFOs and files over its limit, so any path is safe to fuzz.
  td::DaemonConfig loaded;
  try {
    loaded = td::parse_config(text, "fuzz.yaml", TELEOP_FUZZ_CONFIG_DIR);
  } catch (const td::ConfigError& e) {
    FUZZ_CHECK(!e.issues().empty(), "a ConfigError lists its issues");
    teleop::fuzz::trace("refused: " + e.issues().front().to_string());
    for (const td::ConfigIssue& issue : e.issues()) {
      FUZZ_CHECK(!issue.message.empty() && !issue.to_string().empty(), "every issue says what");
    }
    return 0;
  }
  teleop::fuzz::trace("loaded");
  check_loaded(loaded);
  const td::DaemonConfig again = td::parse_config(text, "fuzz.yaml", TELEOP_FUZZ_CONFIG_DIR);
  FUZZ_CHECK(same(loaded, again), "loading is deterministic");
  return 0;
}
