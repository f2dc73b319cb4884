#pragma once
// Plain configuration of the drive system (the daemon fills it from YAML; field names below are
// the YAML keys, see docs/can.md). Units are in the names or the comments.
#include <cstdint>
#include <string>
#include <vector>

#include "teleop/core/field_issue.hpp"

namespace teleop::hal::canopen {

/// One CAN bus.
struct BusConfig {
  std::string name;       ///< bus name referenced by drives (e.g. "bus0")
  std::string interface;  ///< SocketCAN interface (e.g. "can0", "vcan0") or in-memory name
  std::uint32_t bitrate_bps{1'000'000};  ///< nominal (arbitration) bitrate [bit/s]
  bool sync{true};                       ///< this master produces SYNC on the bus
  int feedback_every_n_sync{
      1};          ///< TPDO transmission type: position feedback every n-th SYNC (1..240)
  bool fd{false};  ///< CAN FD: one shared RPDO frame carries every target of the bus (docs/can.md)
  std::uint32_t fd_data_bitrate_bps{5'000'000};  ///< FD data-phase bitrate [bit/s]
  double budget_ceiling_percent{80.0};           ///< refuse when worst-case load exceeds this [%]
};

/// One drive (one joint).
struct DriveConfig {
  std::string name;                    ///< joint name, for messages (e.g. "j1")
  int joint{0};                        ///< joint index 0..n-1 in the joint vector
  std::string bus;                     ///< name of the BusConfig it is wired to
  std::uint8_t node_id{1};             ///< CANopen node id 1..127
  double counts_per_unit{0.0};         ///< encoder counts per rad (revolute) or per m (prismatic)
  int sign{1};                         ///< +1 or -1: joint direction vs. drive counts
  double offset{0.0};                  ///< joint position [rad or m] at drive count 0
  double min_position{-3.0};           ///< lower joint limit [rad or m]
  double max_position{3.0};            ///< upper joint limit [rad or m]
  bool prismatic{false};               ///< true: unit is m, else rad
  double following_error_window{0.0};  ///< 0x6065 [rad or m] (0 = keep the drive's value)
  std::uint16_t following_error_timeout_ms{10};  ///< 0x6066 [ms]
};

/// counts per rad of a rotary joint: encoder counts per motor revolution × gear ratio / 2π.
double counts_per_radian(double encoder_counts_per_rev, double gear_ratio) noexcept;
/// counts per m of a prismatic joint driven by a screw: counts/rev × gear ratio / lead [m/rev].
double counts_per_metre(double encoder_counts_per_rev, double gear_ratio,
                        double screw_lead_m) noexcept;

/// Drive counts of joint position `value` [rad or m] of drive `drive` (rounded, saturated to the
/// int32 range).
std::int32_t joint_to_counts(const DriveConfig& drive, double value) noexcept;

/// The whole drive system.
struct DriveSystemConfig {
  double cycle_period_s{0.001};           ///< control period [s]: SYNC period, 0x1006, 0x60C2
  std::vector<BusConfig> buses;           ///< buses
  std::vector<DriveConfig> drives;        ///< drives (one per joint)
  std::uint8_t master_node_id{0x7F};      ///< node id of this master's heartbeat (0x700 + id)
  std::uint16_t master_heartbeat_ms{50};  ///< master heartbeat producer period [ms] (0 = off)
  std::uint16_t drive_master_timeout_ms{
      150};  ///< drives' consumer time of the master heartbeat (0x1016) [ms]
  std::uint16_t drive_heartbeat_ms{100};    ///< drives' producer heartbeat time (0x1017) [ms]
  std::uint16_t heartbeat_timeout_ms{250};  ///< master's consumer timeout per drive [ms]
  std::uint16_t sdo_timeout_ms{100};        ///< timeout of one SDO transfer [ms]
  std::uint16_t enable_timeout_ms{500};  ///< timeout of each CiA 402 transition / mode change [ms]
  std::uint16_t boot_timeout_ms{3000};   ///< time to wait for boot-up after NMT reset [ms]
  bool reset_nodes{true};                ///< configure() starts with NMT reset communication
  bool control_status_cyclic{
      false};  ///< controlword/statusword in the cyclic PDOs (default: event)
  /// With control_status_cyclic: controlword first, then target position in the cyclic RPDO
  /// (statusword, then position actual in the cyclic TPDO), for drives whose PDO mapping must put
  /// them in that order (set in code; the daemon's YAML has no key for it).
  bool control_status_first{false};
  std::uint16_t status_event_timer_ms{
      100};                ///< TPDO2 (statusword) event timer [ms] (0 = change only)
  int tpdo_miss_limit{2};  ///< consecutive missed position TPDOs before a fault
};

/// Checks ranges and cross-references (unknown bus, duplicate node or joint, bad counts, ...) in
/// one pass: every problem, with its field relative to DriveSystemConfig ("drives[2].node_id",
/// "buses[0].bitrate_bps", "heartbeat_timeout_ms") and a message naming the drive/bus and what is
/// allowed. Empty = the DriveSystem constructor accepts it (the bus budget aside, see
/// compute_bus_budget).
[[nodiscard]] std::vector<teleop::FieldIssue> validate(const DriveSystemConfig& config);

/// Throws DriveConfigError "drive config: ..." with every issue of validate() when there are any.
void require_valid(const DriveSystemConfig& config);

/// The shipped default: 6 revolute drives at 1 kHz on two 1 Mbit/s buses ("bus0" = can0 with nodes
/// 1-3 for joints 0-2, "bus1" = can1 with nodes 4-6 for joints 3-5), 2^17-count encoders, gear 100.
DriveSystemConfig default_drive_system_config();

}  // namespace teleop::hal::canopen
