#pragma once
// The drive system: N CiA 402 drives in CSP on one or more CAN buses, seen as a joint vector.
//
// It implements both sides of the drive layer: DriveServices (drive_services.hpp), the
// non-real-time services (blocking on the Clock, throwing CanopenError subclasses): configure(),
// enable(), disable(), quick_stop(), fault_reset(); and DriveCycle (drive_cycle.hpp), the
// real-time interface the loop holds. They wait by sleeping (1 ms steps on the
// Clock, never spinning), keep the master heartbeat going and hand every fault they see to the
// service fault sink at once; a fault that makes the service fail is also in its exception text.
// Nothing seen during a service is left for read_feedback(). Real-time safe (no allocation, no
// lock, no blocking, no SDO): read_feedback() and write_commands(), called once per cycle in that
// order, and request_quick_stop().
//
// Threads: the object is not thread-safe; every call may come from any thread, one at a time (a
// service must not overlap the cycle). The services need no real-time priority: call them from a
// normal-priority thread, so drive peers and the SDO replies they wait for are not starved.
//
// Targets are absolute: the daemon passes joint targets (previous target + the control's
// increment), the drive layer converts them to counts and sends them in a synchronous RPDO. A lost
// or late RPDO therefore only delays one setpoint: the next frame carries the full absolute target,
// so no increment is ever lost or accumulated in the drive.
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "teleop/core/types.hpp"
#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/canopen/cia402.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/canopen/drive_cycle.hpp"
#include "teleop/hal/canopen/drive_fault.hpp"
#include "teleop/hal/canopen/drive_feedback.hpp"
#include "teleop/hal/canopen/drive_services.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::hal::canopen {

static_assert(std::tuple_size_v<decltype(StopReport::outcome)> == kMaxDrives);

/// Channels by bus name (BusConfig::name → channel). The channels must outlive the DriveSystem.
using ChannelMap = std::map<std::string, CanChannel*, std::less<>>;

/// Master of the drive system. Construction validates the configuration and checks the bus budget
/// (throws DriveConfigError with the budget message when over the ceiling).
class DriveSystem final : public DriveCycle, public DriveServices {
 public:
  /// `channels` must hold one channel per configured bus name; `clock` paces every wait.
  DriveSystem(DriveSystemConfig config, const ChannelMap& channels, Clock& clock);
  ~DriveSystem();
  DriveSystem(const DriveSystem&) = delete;
  DriveSystem& operator=(const DriveSystem&) = delete;

  /// NMT reset + wait for boot-up, SDO configuration (heartbeats, cycle and interpolation period,
  /// following error window, PDO remapping, mode CSP with modes-display wait, target := actual),
  /// then NMT start, confirmed by an operational heartbeat or a PDO from each drive within
  /// heartbeat_timeout_ms. Throws SdoError / DriveStateError / BusError with the drive named; a
  /// drive that stays pre-operational fails with the node-state fault (state seen, expected).
  void configure() override;
  /// Drives every drive to operation enabled, one confirmed transition at a time (fault reset
  /// first when in fault at the start), after writing target := actual. Throws DriveStateError on
  /// timeout, and at once on a fault seen meanwhile (fault_stops_service()) or a lost heartbeat.
  void enable() override;
  /// Shutdown (→ ready to switch on; from quick stop active: disable voltage) on every energised
  /// drive; waits up to enable_timeout_ms in all for confirmation. Never throws on a drive's
  /// answer: the report says which drives are disabled, in fault, not responding or never started.
  StopReport disable() override;
  /// Quick stop on every energised drive; waits up to enable_timeout_ms in all until each reports
  /// quick stop active or switch on disabled. Report as for disable().
  StopReport quick_stop() override;
  /// Fault reset (rising edge of controlword bit 7) on every drive in fault; waits for switch on
  /// disabled. Throws DriveStateError on timeout, and at once on a new fault seen meanwhile.
  void fault_reset() override;

  /// Installs the sink that receives each fault a service sees, at once (empty = none; the faults
  /// are still in last_service_faults()).
  void set_service_fault_sink(ServiceFaultSink sink) override;
  /// Faults seen by the last service call (valid until the next one starts).
  [[nodiscard]] const FaultList& last_service_faults() const noexcept override;

  /// RT: drains every bus (TPDOs, statuswords, EMCY, heartbeats, error state), checks timeouts and
  /// returns this cycle's feedback and faults (valid until the next call).
  const CycleFeedback& read_feedback() noexcept override;
  /// RT: checks and converts `joint_targets` [rad or m] (size = joints), sends one RPDO per drive,
  /// then SYNC on each bus, and the master heartbeat when due. Returns the number of faults it
  /// queued (reported by the next read_feedback, also listed in last_write_faults()).
  int write_commands(std::span<const double> joint_targets) noexcept override;
  /// RT: same for a 6-joint vector.
  int write_commands(const teleop::JointVector& joint_targets) noexcept override;
  /// RT: sends the quick-stop controlword to every drive now (no wait); the drives hold.
  void request_quick_stop() noexcept override;

  /// Last commanded (absolute) joint targets [rad or m]; after enable() they equal the measured
  /// positions, so the daemon starts its increments from here and nothing jumps.
  [[nodiscard]] std::span<const double> commanded_positions() const noexcept override;
  /// Faults queued by the last write_commands().
  [[nodiscard]] const FaultList& last_write_faults() const noexcept;
  /// Number of joints.
  [[nodiscard]] int joints() const noexcept override;
  /// Configuration in use.
  [[nodiscard]] const DriveSystemConfig& config() const noexcept;
  /// Human-readable one-line description of a fault (non-RT: allocates), naming joint/bus/node.
  [[nodiscard]] std::string describe(const DriveFault& fault) const;

  /// Joint value [rad or m] of `counts` for joint `joint`, and back (rounded; saturates at I32).
  [[nodiscard]] double counts_to_joint(int joint, std::int32_t counts) const noexcept;
  /// Counts of joint value `value` [rad or m] for joint `joint`.
  [[nodiscard]] std::int32_t joint_to_counts(int joint, double value) const noexcept;

  class Impl;  ///< implementation (private)

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace teleop::hal::canopen
