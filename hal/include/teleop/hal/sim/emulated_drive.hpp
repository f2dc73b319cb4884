#pragma once
// One emulated CiA 402 drive (CANopen slave): object dictionary, NMT state machine with boot-up,
// heartbeat producer, consumer heartbeat of the master, SDO server (expedited), PDOs by their
// configured mapping (synchronous RPDOs applied at the next SYNC, TPDOs sent right after SYNC,
// event-driven PDOs on change / event timer), the CiA 402 power state machine, a CSP motor from
// control::JointServoPlant with following-error detection, and fault injection.
//
// Single-threaded: handle() and tick() are called by DriveSimulator::poll from one thread; the
// fault-injection setters are thread-safe (atomics) so a test or a signal can call them.
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>

#include "teleop/control/servo_plant.hpp"
#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/canopen/cia402.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/sim/object_dictionary.hpp"

namespace teleop::hal::sim {

/// The emulated motor of one drive: the servo model in joint units (control::ServoPlantParams, the
/// one set teleopd's `can.emulation` and drivesim's motor options fill; its `counts_per_unit` is
/// the drive's encoder resolution [counts/rad or counts/m], > 0) and where it stands at power-on.
/// The drive runs the model in encoder counts, stepped once per SYNC.
struct MotorParams {
  control::ServoPlantParams servo{};  ///< delay [SYNC cycles], lag [s], velocity limit, encoder
  std::int32_t initial_position{0};   ///< position at power-on [counts]
};

/// Parameters of one emulated drive.
struct DriveParams {
  hal::canopen::NodeId node{1};  ///< node id
  MotorParams motor{};           ///< motor model
  std::int64_t boot_delay_ns{
      2'000'000};  ///< time from power-on / reset to the boot-up message [ns]
  std::int64_t mode_switch_delay_ns{2'000'000};  ///< 0x6060 → 0x6061 delay [ns]
  /// Time a commanded transition out of operation enabled or quick stop active (quick stop,
  /// shutdown, switch off, disable voltage) takes to show in the statusword: a power stage that
  /// ramps down slowly [ns] (0 = at once).
  std::int64_t power_down_delay_ns{0};
  bool fd{false};  ///< on a CAN FD channel: RPDO mappings up to 64 bytes (classical: 8)
};

/// What a drive sends (the simulator hands frames to the channel and to the log).
using FrameSender = std::function<void(const hal::CanFrame& frame)>;

/// One emulated drive.
class EmulatedDrive {
 public:
  /// A powered-off drive; power_on() starts it.
  EmulatedDrive(const DriveParams& params, FrameSender sender);

  /// Power-on at `now_ns`: boot-up after boot_delay_ns.
  void power_on(hal::TimeNs now_ns);
  /// Powered on long before `now_ns`, as real drives are when the master starts: booted
  /// (pre-operational) at once, its boot-up message long gone (none is sent); heartbeats from now.
  void power_on_booted(hal::TimeNs now_ns);
  /// Handles one received frame (NMT, SYNC, RPDO, SDO request, heartbeats of other nodes).
  void handle(const hal::CanFrame& frame, hal::TimeNs now_ns);
  /// Runs timed events up to `now_ns` (boot-up, heartbeat, event timers, consumer timeouts).
  void tick(hal::TimeNs now_ns);

  // ---- fault injection (thread-safe) ----
  /// Stops answering anything (no heartbeat, no PDO, no SDO) while `mute`.
  void set_mute(bool mute) noexcept { mute_.store(mute); }
  /// Raises a device fault: EMCY `code` then the CiA 402 fault state (applied at the next tick).
  void inject_fault(std::uint16_t code) noexcept { injected_fault_.store(code | 0x10000U); }
  /// Blocks the motor (it stops following), so a real following error develops.
  void set_stalled(bool stalled) noexcept { stalled_.store(stalled); }
  /// Drops every n-th cyclic TPDO (0 = none).
  void set_drop_every_nth_tpdo(int n) noexcept { drop_every_.store(n); }
  /// Sends cyclic TPDOs one byte too long (wrong length for the master).
  void set_tpdo_wrong_length(bool on) noexcept { tpdo_wrong_length_.store(on); }

  // ---- fault injection by phase of the master's lifecycle (thread-safe; one-shot unless said)
  // ----
  /// Ignores NMT start while `refuse` (stays pre-operational, keeps sending its heartbeats).
  void set_refuse_nmt_start(bool refuse) noexcept { refuse_nmt_start_.store(refuse); }
  /// Answers each NMT start with a pre-operational heartbeat sent just before taking it (the
  /// heartbeat and the start cross on the bus) while `on`.
  void set_crossing_heartbeat_on_start(bool on) noexcept { crossing_heartbeat_.store(on); }
  /// After the next SDO write to `index` (configuration), raises EMCY `code` and fault.
  void inject_fault_on_write(std::uint16_t index, std::uint16_t code) noexcept {
    fault_on_write_.store((std::uint64_t{1} << 32U) | (std::uint64_t{index} << 16U) | code);
  }
  /// After the next controlword carrying `command` (enable operation, quick stop, shutdown,
  /// fault reset, ...) is applied, raises EMCY `code` and fault.
  void inject_fault_on_command(hal::canopen::Cia402Command command, std::uint16_t code) noexcept {
    fault_on_command_.store((std::uint32_t{1} << 24U) |
                            (static_cast<std::uint32_t>(command) << 16U) | code);
  }
  /// Ignores controlwords (stays in its state, still answers SDO, heartbeats, PDOs) while `on`.
  void set_ignore_controlword(bool on) noexcept { ignore_controlword_.store(on); }
  /// Clock time the last phase injection above fired [ns] (-1 = none yet).
  [[nodiscard]] hal::TimeNs injection_fired_ns() const noexcept { return injection_fired_ns_; }

  // ---- inspection ----
  [[nodiscard]] hal::canopen::NodeId node() const noexcept { return params_.node; }
  [[nodiscard]] hal::canopen::NmtState nmt_state() const noexcept { return nmt_; }
  [[nodiscard]] hal::canopen::Cia402State state() const noexcept { return state_; }
  [[nodiscard]] std::uint16_t statusword() const noexcept;
  [[nodiscard]] std::int32_t position() const noexcept;
  [[nodiscard]] std::int32_t target() const noexcept { return target_; }
  [[nodiscard]] std::uint64_t syncs() const noexcept { return syncs_; }
  [[nodiscard]] ObjectDictionary& od() noexcept { return od_; }
  [[nodiscard]] const control::JointServoPlant& plant() const noexcept { return plant_; }

 private:
  void build_dictionary();
  void boot(hal::TimeNs now_ns, bool announce = true);
  void send(const hal::CanFrame& frame);
  void send_emcy(std::uint16_t code, std::uint8_t register_bits);
  void on_nmt(std::uint8_t command, hal::TimeNs now_ns);
  void on_sdo(const hal::CanFrame& frame);
  void on_sync(hal::TimeNs now_ns);
  void on_rpdo(int n, const hal::CanFrame& frame, hal::TimeNs now_ns);
  void apply_rpdo(int n, const hal::CanFrame& frame);
  bool send_tpdo(int n, bool cyclic);
  [[nodiscard]] hal::CanFrame build_tpdo(int n) const;
  void on_controlword(std::uint16_t cw);
  void enter(hal::canopen::Cia402State state);
  void enter_fault(std::uint16_t emcy);
  void request_transition(hal::canopen::Cia402State next);
  void check_event_tpdos(hal::TimeNs now_ns);
  // Phase fault injection (emulated_drive_injection.cpp).
  bool nmt_start_refused();
  void after_sdo_write(std::uint16_t index);
  void after_controlword(hal::canopen::Cia402Command command);
  [[nodiscard]] std::uint32_t check_mapping_write(std::uint16_t index, std::uint8_t sub,
                                                  std::uint32_t value) const;

  DriveParams params_;
  FrameSender sender_;
  ObjectDictionary od_;
  control::JointServoPlant plant_;
  hal::canopen::NmtState nmt_{hal::canopen::NmtState::kUnknown};
  hal::canopen::Cia402State state_{hal::canopen::Cia402State::kNotReadyToSwitchOn};
  bool powered_{false};
  hal::TimeNs boot_at_ns_{-1};
  hal::TimeNs next_heartbeat_ns_{0};
  hal::TimeNs mode_display_at_ns_{-1};
  hal::TimeNs power_down_at_ns_{-1};  // a delayed transition is due then (-1: none pending)
  hal::canopen::Cia402State power_down_to_{hal::canopen::Cia402State::kUnknown};
  std::uint16_t last_controlword_{0};
  std::int32_t target_{0};
  bool following_error_{false};
  hal::TimeNs following_since_ns_{-1};
  hal::TimeNs now_ns_{0};
  // Pending synchronous RPDO data (applied at the next SYNC).
  std::array<std::optional<hal::CanFrame>, 4> pending_rpdo_{};
  std::array<std::uint32_t, 4> tpdo_sync_count_{};
  std::array<std::optional<hal::CanFrame>, 4> last_event_tpdo_{};
  std::array<hal::TimeNs, 4> event_timer_due_ns_{};
  std::array<bool, 4> rpdo_length_error_{};
  // Master heartbeat consumer.
  hal::TimeNs master_last_heartbeat_ns_{-1};
  bool master_lost_{false};
  std::uint64_t syncs_{0};
  std::uint64_t cyclic_tpdo_count_{0};
  std::atomic<bool> mute_{false};
  std::atomic<std::uint32_t> injected_fault_{0};
  std::atomic<bool> stalled_{false};
  std::atomic<int> drop_every_{0};
  std::atomic<bool> tpdo_wrong_length_{false};
  // Phase fault injection.
  std::atomic<bool> refuse_nmt_start_{false};
  std::atomic<bool> crossing_heartbeat_{false};
  std::atomic<std::uint64_t> fault_on_write_{0};
  std::atomic<std::uint32_t> fault_on_command_{0};
  std::atomic<bool> ignore_controlword_{false};
  std::atomic<hal::TimeNs> injection_fired_ns_{-1};
};

}  // namespace teleop::hal::sim
