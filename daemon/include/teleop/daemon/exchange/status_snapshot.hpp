#pragma once
// The status the 1 kHz loop publishes (through a hal::Seqlock) for the control socket, systemd
// STATUS= and teleopctl. Plain old data: fixed-size arrays only, trivially copyable.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "teleop/daemon/config/latency_mode.hpp"
#include "teleop/daemon/exchange/control_command.hpp"
#include "teleop/daemon/exchange/fixture_change.hpp"
#include "teleop/daemon/loop/loop_stats.hpp"

namespace teleop::daemon {

/// Top-level daemon state (see docs/operation.md for the transitions).
enum class DaemonState : std::uint8_t {
  kInit = 0,               ///< process started, nothing on the bus yet
  kConfiguringDrives = 1,  ///< SDO configuration / PDO mapping of the drives
  kEnabling = 2,           ///< CiA 402 enable sequence under way
  kReady = 3,              ///< drives enabled, slave holds, clutch out
  kFollowing = 4,          ///< clutch engaged: slave follows the master
  kFault = 5,              ///< quick stop, slave holds; only fault-reset leaves it
  kStopping = 6,           ///< SIGTERM/SIGINT: quick stop, disabling drives
  kStopped = 7,            ///< drives disabled, loop finished
};

/// Lower-case name of a state ("ready", "following", "fault", ...); "unknown" if out of range.
[[nodiscard]] std::string_view to_string(DaemonState state) noexcept;

/// Maximum number of drives in a snapshot.
inline constexpr std::size_t kMaxStatusDrives = 8;
/// Maximum number of CAN buses in a snapshot.
inline constexpr std::size_t kMaxStatusBuses = 4;
/// Size of the fixed text buffers [bytes, including the terminating NUL].
inline constexpr std::size_t kStatusTextBytes = 64;

/// Copies `text` into a fixed char buffer, truncating and always NUL-terminating (RT-safe).
template <std::size_t N>
void copy_fixed_text(std::array<char, N>& out, std::string_view text) noexcept {
  static_assert(N > 0);
  const std::size_t n = text.size() < N - 1 ? text.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i) {
    out[i] = text[i];
  }
  for (std::size_t i = n; i < N; ++i) {
    out[i] = '\0';
  }
}

/// The text of a fixed NUL-terminated char buffer.
template <std::size_t N>
[[nodiscard]] std::string_view fixed_text(const std::array<char, N>& text) noexcept {
  std::size_t n = 0;
  while (n < N && text[n] != '\0') {
    ++n;
  }
  return {text.data(), n};
}

/// One drive as the loop reports it in the status snapshot (from hal::canopen::DriveStatus).
struct DriveReport {
  std::uint8_t node_id{0};       ///< CANopen node id
  std::uint8_t bus{0};           ///< index of the bus in the configuration
  bool fault{false};             ///< drive reports fault (or EMCY / heartbeat lost)
  bool enabled{false};           ///< CiA 402 "operation enabled"
  std::uint16_t statusword{0};   ///< last 0x6041
  std::array<char, 24> state{};  ///< CiA 402 state name, e.g. "operation enabled"
  double position{0.0};          ///< measured joint position [rad] or [m] (prismatic)
  double command{0.0};           ///< last commanded joint position [rad] or [m]
};

/// One CAN bus.
struct BusStatus {
  std::array<char, 16> name{};  ///< interface name, e.g. "can0"
  double load_percent{0.0};     ///< bus load over the last second [%] (nominal bits)
  bool bus_off{false};          ///< controller is bus-off
};

/// The servo latency (mapping.latency_compensation, LatencyIdentifier).
struct LatencyStatus {
  LatencyMode mode{LatencyMode::kOff};  ///< mapping.latency_compensation.mode
  double configured_s{0.0};             ///< mapping.latency_compensation.latency_ms [s]
  bool identified_valid{false};         ///< the online estimate is valid
  double identified_s{0.0};             ///< the online estimate (a best guess if not valid) [s]
  double residual_rms{0.0};             ///< its residual, joint space [rad|m]
  double excitation_s{0.0};             ///< forgetting-weighted moving time it rests on [s]
  double compensated_s{0.0};            ///< the latency the controller compensates now [s]
};

/// What limited the tool tip or the orientation (tip-first IK), ik_limit_report.hpp.
struct TaskLimitStatus {
  bool limited{false};      ///< limited in the last following cycle
  std::int8_t joint{-1};    ///< the joint that limited it last, 0-based (-1: never)
  bool upper{false};        ///< ... at its upper bound (else lower)
  bool position{false};     ///< ... its position limit (else its velocity / increment limit)
  std::uint64_t cycles{0};  ///< following cycles it was limited in
};

/// The virtual fixtures in use and where the tip is (docs/fixtures.md).
struct FixtureStatus {
  AxisSpec axis{};               ///< the insertion axis (mode off: none)
  std::uint8_t region_count{0};  ///< valid entries in `regions`
  std::array<RegionSpec, control::kMaxFixtureRegions> regions{};  ///< forbidden regions
  double axis_distance_m{0.0};      ///< commanded tip's distance from the axis line [m]
  double depth_m{0.0};              ///< commanded tip's position along E -> T from E [m]
  double to_stop_m{0.0};            ///< distance left to the depth stop [m] (< 0: past it)
  int region_contact{-1};           ///< region the tip touches (0-based; 8 = workspace; -1 none)
  bool limited{false};              ///< a fixture changed the reference this cycle
  bool guarded{false};              ///< the hard guard shortened the command this cycle
  std::uint64_t guarded_cycles{0};  ///< cycles the guard acted in
  std::uint64_t contact_cycles{0};  ///< following cycles at the depth stop or a region
};

/// The force rendered to the master (docs/fixtures.md).
struct HapticStatus {
  bool enabled{false};                ///< haptics.enabled
  std::array<double, 3> force_n{};    ///< the force commanded this cycle, device frame [N]
  double force_norm_n{0.0};           ///< its magnitude [N]
  double max_force_n{0.0};            ///< largest magnitude commanded so far [N]
  double energy_j{0.0};               ///< passivity observer energy [J]
  double min_energy_j{0.0};           ///< its lowest so far [J]
  double passivity_damping{0.0};      ///< damping the passivity controller added [N s/m]
  std::uint64_t passivity_cycles{0};  ///< cycles the passivity controller acted in
  std::uint64_t clamped_cycles{0};    ///< cycles the force hit the clamp
};

/// Everything `teleopctl status` shows. Published by the loop once per cycle (or every N cycles).
struct StatusSnapshot {
  std::int64_t t_ns{0};                         ///< loop time of the snapshot [ns]
  DaemonState state{DaemonState::kInit};        ///< current state
  std::array<char, kStatusTextBytes> reason{};  ///< why we are in this state (fault text, ...)
  bool master_valid{false};                     ///< a fresh, finite master sample is available
  /// The master sample's status: "ok", "stale", "error", "not-started", "not-calibrated".
  std::array<char, 16> master_status{};
  /// The device's message with it (error text, what to do to calibrate, a force fault).
  std::array<char, 96> master_message{};  // as long as the device's (MasterErrorText)
  bool master_force_fault{false};         ///< the device latched a force fault (force output off)
  bool clutch_engaged{false};             ///< clutch pressed (following when in kFollowing)
  /// Motion scale k per axis x, y, z (the slave moves 1/k of the master; set-scale: uniform).
  std::array<double, 3> scale_k{1.0, 1.0, 1.0};
  LoopStats loop{};              ///< timing statistics
  double tracking_error_m{0.0};  ///< |e| this cycle [m] (master units)
  /// Measured slave tip vs the controller's reference (filtered master), while following [m].
  double tracking_error_rms_m{0.0};  ///< RMS
  double tracking_error_max_m{0.0};  ///< max
  /// Commanded slave tip vs the reference the command aims at (the filtered master, predicted
  /// the compensated latency ahead), while following [m].
  double command_error_rms_m{0.0};  ///< RMS
  double command_error_max_m{0.0};  ///< max
  /// Measured slave tip vs the hand's reference (raw master, scaled), while following [m].
  double hand_error_rms_m{0.0};          ///< RMS
  double hand_error_max_m{0.0};          ///< max
  double hand_error_settled_max_m{0.0};  ///< max after kTrackingSettleS of each engagement
  /// Commanded slave tip vs the hand's reference, while following [m].
  double hand_command_error_rms_m{0.0};  ///< RMS
  double hand_command_error_max_m{0.0};  ///< max
  LatencyStatus latency{};               ///< servo latency: identified and compensated
  double master_speed_m_s{0.0};          ///< master speed over safety.master_speed_window_ms [m/s]
  std::uint64_t tip_speed_limited_cycles{0};  ///< cycles the tip speed clamp acted in
  TaskLimitStatus tip_limit{};                ///< what kept the tool tip from its demand
  TaskLimitStatus orientation_limit{};        ///< what kept the orientation from its demand
  std::uint8_t drive_count{0};                ///< valid entries in `drives`
  std::array<DriveReport, kMaxStatusDrives> drives{};  ///< per-drive state
  std::uint8_t bus_count{0};                           ///< valid entries in `buses`
  std::array<BusStatus, kMaxStatusBuses> buses{};      ///< per-bus load
  FixtureStatus fixtures{};                            ///< virtual fixtures and the tip
  HapticStatus haptics{};                              ///< the rendered force
  std::uint64_t command_ack_id{0};                     ///< id of the last ControlCommand processed
  CommandResult command_ack_result{CommandResult::kOk};      ///< its outcome
  std::array<char, kStatusTextBytes> command_ack_message{};  ///< why it was rejected, if it was
  /// The last stop request (CommandChannel::request_stop) the loop acted on: a disengage is
  /// answered once this reaches its sequence number.
  std::uint64_t stop_ack{0};
};

}  // namespace teleop::daemon
