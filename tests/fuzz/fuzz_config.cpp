// Fuzz target: the daemon's YAML configuration from text (parse_config), the path --check-config
// and start-up take after reading the file. Robot files resolve against the source tree's config/
// (as for config/teleopd.yaml), so the shipped robots/*.yaml load.
// Invariants: nothing but ConfigError escapes; every issue has a message; a configuration that
// loads has every value within the range docs/configuration.md documents, exactly 6 drives on
// configured buses with unique node ids and joints, joint limits from the robot, and loads again
// to the same values (deterministic).
#include <cmath>
#include <cstdint>
#include <set>
#include <string>
#include <utility>

#include "fuzz_check.hpp"
#include "teleop/daemon/config_loader.hpp"

namespace {

namespace td = teleop::daemon;

bool within(double v, double lo, double hi) {
  return std::isfinite(v) && v >= lo && v <= hi;
}

#define FUZZ_RANGE(value, lo, hi)         \
  FUZZ_CHECK(within((value), (lo), (hi)), \
             #value " = " + std::to_string(value) + " outside the documented range")

void check_loaded(const td::DaemonConfig& c) {
  FUZZ_RANGE(c.loop.rate_hz, 100.0, 4000.0);
  FUZZ_RANGE(c.loop.priority, 1, 99);
  FUZZ_RANGE(c.loop.cpu, -1, 1023);
  FUZZ_RANGE(c.loop.stack_prefault_kib, 0, 65536);
  FUZZ_RANGE(c.loop.overrun_fault_after, 0, 100000);
  FUZZ_CHECK(c.loop.period_ns() >= 250'000 && c.loop.period_ns() <= 10'000'000,
             "the loop period follows from rate_hz");
  FUZZ_RANGE(c.master.hal.rate_hz, 10.0, 10000.0);
  FUZZ_RANGE(c.master.hal.stale_age_ms, 0.5, 1000.0);
  FUZZ_RANGE(c.master.stale_fault_ms, c.master.hal.stale_age_ms, 10000.0);
  FUZZ_CHECK(c.master.jump_threshold_m > 0.0 && c.master.jump_threshold_m <= 1.0,
             "master.jump_threshold_m in (0, 1]");
  for (const td::FilterSection* f : {&c.master_filter, &c.slave_filter}) {
    FUZZ_RANGE(f->order, 1, 1000);
    FUZZ_CHECK(f->cutoff_hz > 0.0 && f->cutoff_hz <= 400.0, "filter cutoff_hz in (0, 400]");
    FUZZ_CHECK(std::isfinite(f->beta) && f->beta >= 0.0, "filter beta finite, >= 0");
  }
  for (const double k : c.mapping.k) {
    FUZZ_RANGE(k, 0.01, 100.0);
  }
  for (const double a : c.mapping.registration_rpy_deg) {
    FUZZ_RANGE(a, -360.0, 360.0);
  }
  FUZZ_RANGE(c.mapping.kp, 0.0, 100.0);
  FUZZ_CHECK(c.mapping.kd > 0.0 && c.mapping.kd <= 10.0, "mapping.kd in (0, 10]");
  FUZZ_RANGE(c.mapping.orientation_gain_per_s, 0.0, 1900.0);
  FUZZ_RANGE(c.mapping.clutch_button, 1, 2);
  FUZZ_CHECK(c.slave.robot.joints.size() == 6, "a 6-joint robot");
  for (std::size_t i = 0; i < 6; ++i) {
    const auto& j = c.slave.robot.joints[i];
    FUZZ_CHECK(std::isfinite(j.min) && std::isfinite(j.max) && j.min < j.max,
               "joint " + std::to_string(i) + " has finite limits min < max");
    FUZZ_CHECK(c.slave.home_rad[i] >= j.min && c.slave.home_rad[i] <= j.max,
               "home of joint " + std::to_string(i) + " within its limits");
  }
  for (std::size_t a = 0; a < 3; ++a) {
    FUZZ_CHECK(c.slave.workspace_min_m[a] < c.slave.workspace_max_m[a], "workspace min < max");
  }
  FUZZ_CHECK(c.slave.max_increment > 0.0 && c.slave.max_increment <= 1.0,
             "slave.ik.max_increment in (0, 1]");
  FUZZ_CHECK(c.safety.max_joint_error_rad > 0.0 && c.safety.max_joint_error_rad <= 10.0,
             "safety.max_joint_error_rad in (0, 10]");
  FUZZ_CHECK(c.recording.decimation >= 1 && c.recording.decimation <= 10000,
             "recording.decimation in 1..10000");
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
    FUZZ_RANGE(b.bitrate_bps, 10000U, 1000000U);
    FUZZ_RANGE(b.feedback_every_n_sync, 1, 240);
    FUZZ_CHECK(b.budget_ceiling > 0.0 && b.budget_ceiling <= 1.0, "bus budget ceiling in (0, 1]");
  }
  std::set<std::pair<std::string, int>> nodes;
  std::set<int> joints;
  for (const auto& d : sys.drives) {
    FUZZ_CHECK(buses.count(d.bus) == 1, "a drive sits on a configured bus");
    FUZZ_RANGE(d.node_id, 1, 127);
    FUZZ_CHECK(d.node_id != sys.master_node_id, "a drive is not the master's node id");
    FUZZ_CHECK(nodes.insert({d.bus, d.node_id}).second, "unique node ids per bus");
    FUZZ_CHECK(d.joint >= 0 && d.joint < 6 && joints.insert(d.joint).second,
               "one drive per joint 0..5");
    FUZZ_CHECK(std::isfinite(d.counts_per_unit) && d.counts_per_unit > 0.0,
               "counts_per_unit finite, > 0");
    FUZZ_CHECK(d.sign == 1 || d.sign == -1, "sign is +1 or -1");
    const auto& j = c.slave.robot.joints[static_cast<std::size_t>(d.joint)];
    FUZZ_CHECK(d.min_position == j.min && d.max_position == j.max,
               "drive limits come from the robot's joint");
  }
  FUZZ_CHECK(sys.heartbeat_timeout_ms > sys.drive_heartbeat_ms,
             "heartbeat timeout above the drives' heartbeat period");
  FUZZ_CHECK(sys.tpdo_miss_limit >= 1 && sys.tpdo_miss_limit <= 1000, "tpdo_miss_limit 1..1000");
}

bool same(const td::DaemonConfig& a, const td::DaemonConfig& b) {
  return a.loop.rate_hz == b.loop.rate_hz && a.mapping.k == b.mapping.k &&
         a.slave.home_rad == b.slave.home_rad &&
         a.can.system.drives.size() == b.can.system.drives.size() &&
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
