#pragma once
// The teleopd configuration: one YAML file, every key documented in docs/configuration.md. Units
// are in the key names ([m], [rad], [Hz], [ms], [bit/s]). Defaults are the values used when a key
// is absent; config/teleopd.yaml (the embedded default) spells every section out.
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "teleop/control/chain_description.hpp"
#include "teleop/control/fixtures.hpp"
#include "teleop/control/haptic_renderer.hpp"
#include "teleop/control/servo_plant.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/control/vector_filter.hpp"
#include "teleop/core/enum_names.hpp"
#include "teleop/daemon/config/latency_mode.hpp"
#include "teleop/daemon/config/log_sink.hpp"
#include "teleop/hal/can/can_backend.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/master/master_config.hpp"

namespace teleop::daemon {

/// `loop:` the real-time cycle.
struct LoopConfig {
  double rate_hz{1000.0};        ///< cycle rate [Hz] (100..4000)
  int cpu{-1};                   ///< CPU the loop is pinned to; -1 = no affinity
  int priority{80};              ///< SCHED_FIFO priority (1..99)
  bool require_realtime{false};  ///< refuse to run when SCHED_FIFO/mlockall is not permitted
  bool lock_memory{true};        ///< mlockall(MCL_CURRENT | MCL_FUTURE)
  int stack_prefault_kib{256};   ///< stack pre-faulted by the loop thread [KiB]
  int overrun_fault_after{10};   ///< this many consecutive overruns -> fault (0 = count only)
  /// Cycle period [s]: the one conversion of the rate into the components' periods.
  [[nodiscard]] double period_s() const noexcept { return 1.0 / rate_hz; }
  /// Cycle period [ns].
  [[nodiscard]] std::int64_t period_ns() const noexcept {
    return static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  }
};

/// `master:` the master HAL's settings (hal::MasterConfig, YAML key = field name) plus the
/// daemon's own fault thresholds on the sample stream.
struct MasterSection {
  hal::MasterConfig hal;  ///< backend, rate, stale age, mock/replay/openhaptics settings
  double stale_fault_ms{
      20.0};  ///< no fresh sample for longer than this while following -> fault [ms]
  double jump_threshold_m{0.01};  ///< sample-to-sample jump beyond this -> fault [m]
  /// Stylus turn between two consecutive samples beyond this -> fault [rad]; after a gap longer
  /// than this / safety.max_master_angular_speed_rad_s the limit is that speed times the gap.
  double orientation_jump_rad{0.2};
};

/// `filters:` the filters of the controller (docs/control.md); each is control::FilterConfig,
/// whose fields are the keys. The sample rate is the loop rate.
struct FiltersConfig {
  control::FilterConfig master;  ///< `filters.master:` on the master tip position
  control::FilterConfig slave;   ///< `filters.slave:` on the joint command
};

/// Clutch behaviour of the button.
enum class ClutchMode : std::uint8_t {
  kHold,    ///< engaged while the button is held
  kToggle,  ///< each press toggles
};
/// YAML spellings of the clutch modes (`mapping.clutch.mode`).
inline constexpr teleop::EnumNames<ClutchMode, 2> kClutchModeNames{{
    {ClutchMode::kHold, "hold"},
    {ClutchMode::kToggle, "toggle"},
}};

/// `mapping.latency_compensation:` (control::LatencyCompensationConfig, docs/control.md).
struct LatencyCompensationSection {
  LatencyMode mode{LatencyMode::kOff};  ///< off, configured or identified
  double latency_ms{0.0};       ///< configured latency [ms]; in identified mode the start value
  double max_horizon_ms{20.0};  ///< the prediction horizon never exceeds this [ms]
  double min_speed_m_s{0.002};  ///< master speed below which the prediction fades out [m/s]
  double ramp_in_ms{50.0};      ///< ramp-in of the prediction after each engagement [ms]
  double max_offset_m{0.001};   ///< largest prediction offset, master frame [m]
};

/// `mapping.clutch:` the stylus button that engages the mapping.
struct ClutchConfig {
  int button{1};                       ///< stylus button 1 or 2
  ClutchMode mode{ClutchMode::kHold};  ///< hold or toggle
};

/// `mapping:` master -> slave.
struct MappingConfig {
  std::array<double, 3> k{1.0, 1.0, 1.0};  ///< motion scale per axis (master/slave, eq. 9)
  std::array<double, 3> registration_rpy_deg{0.0, 0.0, 0.0};  ///< master->slave base rotation
  double kp{0.3};                                             ///< PD proportional gain (eq. 8)
  double kd{0.001};                                           ///< PD derivative gain (eq. 8) [s]
  double orientation_gain_per_s{300.0};             ///< PD pole of the orientation error [1/s]
  bool lock_translation{false};                     ///< slave position held
  bool lock_orientation{true};                      ///< slave orientation held
  ClutchConfig clutch;                              ///< the clutch button
  LatencyCompensationSection latency_compensation;  ///< servo latency compensation
};

/// `slave.workspace:` the box the slave tip is kept in, base frame.
struct WorkspaceConfig {
  std::array<double, 3> min_m{-1.0, -1.0, -1.0};  ///< lower corner [m]
  std::array<double, 3> max_m{1.0, 1.0, 1.0};     ///< upper corner [m]
};

/// `slave.ik:` the inverse kinematics.
struct IkConfig {
  double damping_max_m{0.02};             ///< maximum DLS damping lambda [m]
  double manipulability_threshold{1e-3};  ///< damping rises below this |det J| [m^3]
  double max_increment{0.005};            ///< largest joint step per cycle [rad] or [m]
  control::IkPriority priority{control::IkPriority::kTipFirst};  ///< tip first or weighted
  double singular_value_threshold{0.02};  ///< tip first: damping below this singular value
  double orientation_weight{1.0};         ///< weighted: orientation rows' weight [m/rad]
};

/// `slave:`.
struct SlaveConfig {
  /// The robot file as resolved (docs/configuration.md); empty when the model is inline
  /// (`robot`).
  std::string robot_file;
  control::ChainDescription robot;  ///< kinematics and limits (from `robot_file` or inline)
  std::array<double, 6> home{};     ///< start posture (emulated drives) [rad]/[m]
  control::FeedbackSource feedback{control::FeedbackSource::kCommanded};  ///< PD law Xs
  WorkspaceConfig workspace;                                              ///< tip box
  IkConfig ik;                                                            ///< inverse kinematics
  /// The key the robot model came from: "slave.robot_file" or "slave.robot" (inline).
  [[nodiscard]] const char* robot_key() const noexcept {
    return robot_file.empty() ? "slave.robot" : "slave.robot_file";
  }
};

/// `can.emulation:` drives emulated in-process (embedded default): whether, and the servo model
/// of every emulated drive, control::ServoPlantParams (YAML key = field name: delay_cycles,
/// lag_time_constant_s, max_velocity_rad_s; not counts_per_unit, each drive's encoder is its
/// `can.drives[i].counts_per_unit`). drivesim's motor options fill the same struct, with the same
/// defaults.
struct EmulationConfig {
  bool enabled{false};              ///< run the drive emulator in the daemon
  control::ServoPlantParams servo;  ///< the emulated servo (delay, lag, velocity limit)
};

/// `can:` the drive system (fields and keys of hal::canopen::DriveSystemConfig, see docs/can.md)
/// plus how each bus is reached and the optional in-process emulation.
struct CanConfig {
  hal::canopen::DriveSystemConfig system;  ///< buses, drives, heartbeat and timeouts
  /// Default of `buses[i].budget_ceiling_percent` [%] (hal::canopen::BusConfig's).
  double budget_ceiling_percent{hal::canopen::BusConfig{}.budget_ceiling_percent};
  std::vector<hal::CanBackend> bus_backends;  ///< per entry of system.buses
  EmulationConfig emulation;                  ///< in-process emulated drives
};

/// `safety:`.
struct SafetyConfig {
  double max_joint_error_rad{0.2};      ///< |commanded - measured| beyond this -> fault [rad]/[m]
  double max_master_speed_m_s{1.0};     ///< master tip speed over the window above this -> fault
  double master_speed_window_ms{15.0};  ///< window the master speed is judged over [ms]
  double max_tip_speed_m_s{0.25};       ///< commanded slave tip speed clamped to this [m/s]
  double max_tracking_error_m{0.02};    ///< |reference - commanded/measured tip| above -> fault
  /// Stylus angular speed over the master speed window above this -> fault [rad/s].
  double max_master_angular_speed_rad_s{20.0};
};

/// `logging:`.
struct LoggingConfig {
  Severity level{Severity::kInfo};  ///< minimum severity (kLogLevelNames)
  LogSink target{LogSink::kAuto};   ///< auto (journal under systemd), journal, console
  int rate_limit_per_s{5};          ///< identical messages per second before suppression
};

/// `recording:`.
struct RecordingConfig {
  bool enabled{false};  ///< record from start
  std::string path;     ///< CSV file (relative: to the working directory)
  int decimation{1};    ///< record every n-th cycle
  /// Size cap of one recording, header included [bytes]; 0 = none (docs/recording.md).
  std::uint64_t max_bytes{std::uint64_t{1} << 30U};
  /// Duration cap of one recording [s of loop time]; 0 = none (docs/recording.md).
  double max_duration_s{3600.0};
};

/// `control_socket:`.
struct ControlSocketConfig {
  bool enabled{true};                             ///< serve the control socket
  std::string path{"/run/teleopd/teleopd.sock"};  ///< socket path
  std::uint32_t mode{0660};                       ///< file mode (octal)
  int max_clients{16};          ///< concurrent connections (the longest idle is evicted)
  int max_clients_per_peer{8};  ///< connections of one uid
  int ack_timeout_ms{1000};     ///< a loop command not taken by then is withdrawn [ms]
  int reset_timeout_ms{15000};  ///< a taken fault-reset's outcome is waited for this long [ms]
  int idle_timeout_ms{30000};   ///< a connection without a request for this long is closed [ms]
  std::string operator_group;   ///< members may command besides root and the daemon's user
  bool record_while_following{false};  ///< record-start allowed while following
};

/// The whole file.
struct DaemonConfig {
  std::string source_file;             ///< path it was loaded from
  LoopConfig loop;                     ///< `loop:`
  MasterSection master;                ///< `master:`
  FiltersConfig filters;               ///< `filters:`
  MappingConfig mapping;               ///< `mapping:`
  SlaveConfig slave;                   ///< `slave:`
  CanConfig can;                       ///< `can:`
  SafetyConfig safety;                 ///< `safety:`
  LoggingConfig logging;               ///< `logging:`
  RecordingConfig recording;           ///< `recording:`
  ControlSocketConfig control_socket;  ///< `control_socket:`
  /// `fixtures:` the virtual fixtures in use at start (docs/fixtures.md); the workspace box is
  /// `slave.workspace`.
  control::FixtureConfig fixtures;
  control::HapticConfig haptics;  ///< `haptics:` the force rendered to the master
};

}  // namespace teleop::daemon
