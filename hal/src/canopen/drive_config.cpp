#include "teleop/hal/canopen/drive_config.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>

#include "teleop/core/number_text.hpp"
#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

double counts_per_radian(double encoder_counts_per_rev, double gear_ratio) noexcept {
  return encoder_counts_per_rev * gear_ratio / (2.0 * std::numbers::pi);
}

double counts_per_metre(double encoder_counts_per_rev, double gear_ratio,
                        double screw_lead_m) noexcept {
  return screw_lead_m > 0.0 ? encoder_counts_per_rev * gear_ratio / screw_lead_m : 0.0;
}

std::int32_t joint_to_counts(const DriveConfig& drive, double value) noexcept {
  const double counts =
      std::round(static_cast<double>(drive.sign) * (value - drive.offset) * drive.counts_per_unit);
  constexpr auto kMax = static_cast<double>(std::numeric_limits<std::int32_t>::max());
  constexpr auto kMin = static_cast<double>(std::numeric_limits<std::int32_t>::min());
  if (!(counts < kMax)) {
    return std::numeric_limits<std::int32_t>::max();
  }
  if (!(counts > kMin)) {
    return std::numeric_limits<std::int32_t>::min();
  }
  return static_cast<std::int32_t>(counts);
}

namespace {

std::string bus_field(std::size_t i, const char* key) {
  return "buses[" + std::to_string(i) + "]." + key;
}

std::string drive_field(std::size_t i, const char* key) {
  return "drives[" + std::to_string(i) + "]." + key;
}

void bus_issues(const DriveSystemConfig& config, std::set<std::string>& bus_names,
                std::vector<teleop::FieldIssue>& out) {
  for (std::size_t i = 0; i < config.buses.size(); ++i) {
    const BusConfig& bus = config.buses[i];
    if (bus.name.empty() || !bus_names.insert(bus.name).second) {
      out.push_back({bus_field(i, "name"), "bus name '" + bus.name + "' is empty or used twice"});
    }
    if (bus.interface.empty()) {
      out.push_back({bus_field(i, "interface"),
                     "bus '" + bus.name + "': interface is empty (e.g. can0, vcan0)"});
    }
    if (bus.bitrate_bps < 10'000 || bus.bitrate_bps > 1'000'000) {
      out.push_back({bus_field(i, "bitrate_bps"), "bus '" + bus.name + "': bitrate " +
                                                      std::to_string(bus.bitrate_bps) +
                                                      " bit/s is outside 10000..1000000"});
    }
    if (bus.feedback_every_n_sync < 1 || bus.feedback_every_n_sync > 240) {
      out.push_back({bus_field(i, "feedback_every_n_sync"),
                     "bus '" + bus.name + "': feedback_every_n_sync " +
                         std::to_string(bus.feedback_every_n_sync) + " is outside 1..240"});
    }
    if (!(bus.budget_ceiling_percent > 0.0 && bus.budget_ceiling_percent <= 100.0)) {
      out.push_back({bus_field(i, "budget_ceiling_percent"),
                     "bus '" + bus.name + "': budget_ceiling_percent must be in (0, 100]"});
    }
    if (bus.fd && config.control_status_cyclic) {
      out.push_back({bus_field(i, "fd"),
                     "bus '" + bus.name +
                         "': fd: true packs the 4-byte target positions of the bus into one "
                         "frame; it needs control_status_cyclic: false (controlword/statusword "
                         "event-driven)"});
    }
    if (bus.fd &&
        (bus.fd_data_bitrate_bps < bus.bitrate_bps || bus.fd_data_bitrate_bps > 8'000'000)) {
      out.push_back({bus_field(i, "fd_data_bitrate_bps"),
                     "bus '" + bus.name + "': fd_data_bitrate_bps " +
                         std::to_string(bus.fd_data_bitrate_bps) + " is outside " +
                         std::to_string(bus.bitrate_bps) +
                         "..8000000 (at least the nominal bitrate)"});
    }
  }
}

void drive_issues(const DriveSystemConfig& config, const std::set<std::string>& bus_names,
                  std::vector<teleop::FieldIssue>& out) {
  std::set<int> joints;
  std::set<std::pair<std::string, int>> nodes;
  const int n = static_cast<int>(config.drives.size());
  for (std::size_t i = 0; i < config.drives.size(); ++i) {
    const DriveConfig& d = config.drives[i];
    const std::string who = "drive '" + d.name + "' (joint " + std::to_string(d.joint) + ")";
    if (d.joint < 0 || d.joint >= n || !joints.insert(d.joint).second) {
      out.push_back({drive_field(i, "joint"),
                     who + ": joint index must be unique and in 0.." + std::to_string(n - 1)});
    }
    if (bus_names.count(d.bus) == 0) {
      out.push_back(
          {drive_field(i, "bus"), who + ": bus '" + d.bus + "' is not among the configured buses"});
    }
    if (d.node_id < 1 || d.node_id > kMaxNodeId || d.node_id == config.master_node_id) {
      out.push_back(
          {drive_field(i, "node_id"), who + ": node_id " + std::to_string(d.node_id) +
                                          " must be in 1..127 and differ from master_node_id"});
    }
    if (!nodes.insert({d.bus, d.node_id}).second) {
      out.push_back({drive_field(i, "node_id"), who + ": node_id " + std::to_string(d.node_id) +
                                                    " is used twice on bus '" + d.bus + "'"});
    }
    if (!(std::isfinite(d.counts_per_unit) && std::abs(d.counts_per_unit) > 1e-9)) {
      out.push_back({drive_field(i, "counts_per_unit"),
                     who + ": counts_per_unit must be finite and non-zero (encoder counts/rev x "
                           "gear / 2pi)"});
    }
    if (d.sign != 1 && d.sign != -1) {
      out.push_back({drive_field(i, "sign"), who + ": sign must be +1 or -1"});
    }
    if (d.following_error_window < 0.0) {
      out.push_back({drive_field(i, "following_error_window"),
                     who + ": following_error_window must be >= 0"});
    }
    if (!(std::isfinite(d.min_position) && std::isfinite(d.max_position) &&
          d.min_position < d.max_position && std::isfinite(d.offset))) {
      out.push_back(
          {drive_field(i, "offset"), who + ": need finite offset and min_position < max_position"});
      continue;
    }
    const double span_counts =
        std::max(std::abs(d.min_position - d.offset), std::abs(d.max_position - d.offset)) *
        std::abs(d.counts_per_unit);
    if (span_counts > 2.0e9) {
      out.push_back({drive_field(i, "counts_per_unit"),
                     who + ": the joint limits (" + teleop::format_number(d.min_position) + ".." +
                         teleop::format_number(d.max_position) + ", offset " +
                         teleop::format_number(d.offset) +
                         ") exceed the 32-bit count range with this counts_per_unit; allowed: "
                         "|limit - offset| * |counts_per_unit| <= 2e9"});
    }
  }
}

void timing_issues(const DriveSystemConfig& config, std::vector<teleop::FieldIssue>& out) {
  if (config.heartbeat_timeout_ms != 0 && config.drive_heartbeat_ms != 0 &&
      config.heartbeat_timeout_ms <= config.drive_heartbeat_ms) {
    out.push_back({"heartbeat_timeout_ms", "heartbeat_timeout_ms (" +
                                               std::to_string(config.heartbeat_timeout_ms) +
                                               ") must exceed drive_heartbeat_ms (" +
                                               std::to_string(config.drive_heartbeat_ms) + ")"});
  }
  if (config.drive_master_timeout_ms != 0 && config.master_heartbeat_ms != 0 &&
      config.drive_master_timeout_ms <= config.master_heartbeat_ms) {
    out.push_back({"drive_master_timeout_ms",
                   "drive_master_timeout_ms (" + std::to_string(config.drive_master_timeout_ms) +
                       ") must exceed master_heartbeat_ms (" +
                       std::to_string(config.master_heartbeat_ms) + ")"});
  }
  if (config.master_heartbeat_ms == 0 && config.drive_master_timeout_ms != 0) {
    out.push_back({"drive_master_timeout_ms",
                   "drive_master_timeout_ms needs master_heartbeat_ms > 0 (the drives would time "
                   "out); allowed: 0 with master_heartbeat_ms 0"});
  }
  if (config.sdo_timeout_ms == 0) {
    out.push_back({"sdo_timeout_ms", "sdo_timeout_ms must be > 0"});
  }
  if (config.enable_timeout_ms == 0) {
    out.push_back({"enable_timeout_ms", "enable_timeout_ms must be > 0"});
  }
  if (config.control_status_first && !config.control_status_cyclic) {
    out.push_back({"control_status_first",
                   "control_status_first orders controlword/statusword before the positions in "
                   "the cyclic PDOs; it needs control_status_cyclic: true"});
  }
  if (config.tpdo_miss_limit < 1) {
    out.push_back({"tpdo_miss_limit", "tpdo_miss_limit must be >= 1"});
  }
}

}  // namespace

std::vector<teleop::FieldIssue> validate(const DriveSystemConfig& config) {
  std::vector<teleop::FieldIssue> out;
  if (!(config.cycle_period_s >= 1e-4 && config.cycle_period_s <= 0.1)) {
    out.push_back(
        {"cycle_period_s", "cycle_period_s = " + teleop::format_number(config.cycle_period_s) +
                               " is outside 0.0001..0.1 s"});
  }
  if (config.buses.empty()) {
    out.push_back({"buses", "no bus configured (buses: needs at least one entry)"});
  }
  if (config.drives.empty()) {
    out.push_back({"drives", "no drive configured (drives: needs at least one entry)"});
  }
  if (config.drives.size() > 16 || config.buses.size() > 4) {
    out.push_back({config.drives.size() > 16 ? "drives" : "buses",
                   "at most 16 drives on at most 4 buses are supported"});
  }
  std::set<std::string> bus_names;
  bus_issues(config, bus_names, out);
  drive_issues(config, bus_names, out);
  timing_issues(config, out);
  return out;
}

void require_valid(const DriveSystemConfig& config) {
  const std::vector<teleop::FieldIssue> issues = validate(config);
  if (!issues.empty()) {
    throw DriveConfigError("drive config: " + teleop::describe(issues));
  }
}

DriveSystemConfig default_drive_system_config() {
  DriveSystemConfig config{};
  config.buses.push_back(BusConfig{.name = "bus0", .interface = "can0"});
  config.buses.push_back(BusConfig{.name = "bus1", .interface = "can1"});
  constexpr double kEncoderCounts = 131072.0;  // 2^17 counts per motor revolution
  constexpr double kGear = 100.0;
  for (int j = 0; j < 6; ++j) {
    DriveConfig d{};
    d.name = "j" + std::to_string(j + 1);
    d.joint = j;
    d.bus = j < 3 ? "bus0" : "bus1";
    d.node_id = static_cast<std::uint8_t>(j + 1);
    d.counts_per_unit = counts_per_radian(kEncoderCounts, kGear);
    d.min_position = -3.0;
    d.max_position = 3.0;
    d.following_error_window = 0.05;
    config.drives.push_back(d);
  }
  return config;
}

}  // namespace teleop::hal::canopen
