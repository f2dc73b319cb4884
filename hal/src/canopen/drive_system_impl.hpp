#pragma once
// Private state of DriveSystem (shared by drive_system.cpp and drive_system_cycle.cpp).
#include <array>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/canopen/pdo_offsets.hpp"
#include "teleop/hal/canopen/sdo_client.hpp"

namespace teleop::hal::canopen {

/// Step of every service wait [ns]: the services sleep this long between polls (no spinning).
inline constexpr TimeNs kServiceStepNs = 1'000'000;
/// One millisecond [ns].
inline constexpr TimeNs kMsNs = 1'000'000;

/// "0x%0*X" of `v` (non-RT).
inline std::string hex(unsigned v, int width) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%0*X", width, v);
  return buf;
}

/// One bus at run time.
struct BusRuntime {
  const BusConfig* config{nullptr};
  CanChannel* channel{nullptr};
  std::unique_ptr<SdoClient> sdo;
  BusState last_state{BusState::kErrorActive};
  std::array<int, kMaxNodeId + 1> drive_of_node{};  ///< node id → drive (joint) index, -1 = none
  std::uint32_t fd_cob_id{0};  ///< CAN FD mode: COB-ID of the RPDO shared by the bus's drives
  std::uint8_t fd_len{0};      ///< CAN FD mode: its length [bytes] (0 = classical RPDOs)
};

/// One drive at run time (index = joint index).
struct DriveRuntime {
  const DriveConfig* config{nullptr};
  int bus{0};
  NodeId node{0};
  DrivePdoLayout layout{};
  /// Where the cycle writes and reads its objects, computed from `layout` (the mapping the drive
  /// is configured with) when the drive system is built.
  DrivePdoOffsets pdo{};
  std::uint16_t controlword{0};
  std::uint16_t statusword{0};
  Cia402State state{Cia402State::kUnknown};
  NmtState nmt{NmtState::kUnknown};
  bool boot_seen{false};  ///< a boot-up received after reset_sent_ns (see dispatch())
  /// Clock time just before configure() sent NMT reset communication [ns]; a boot-up stamped
  /// at or before it is stale (sent before the reset) and does not count. 0 = no reset sent.
  TimeNs reset_sent_ns{0};
  /// The last boot-up that did not count as the answer to the reset: its receive stamp and the
  /// clock time it was taken in [ns] (0 = none); named in configure()'s boot timeout message.
  TimeNs stale_boot_stamp_ns{0};
  TimeNs stale_boot_taken_ns{0};
  TimeNs last_heartbeat_ns{0};
  /// After the NMT start: until this time a pre-operational heartbeat may have been sent before
  /// the drive took the start (they cross on the bus) and is not a state change; 0 once an
  /// operational heartbeat confirmed the start.
  TimeNs nmt_start_deadline_ns{0};
  NmtState pending_state{NmtState::kUnknown};  ///< last state heard while the start is pending
  bool heartbeat_timed_out{false};
  std::int32_t position{0};
  std::int32_t target{0};
  std::uint64_t last_tpdo_sync{0};
  bool fresh{false};
  int missed{0};
  bool missed_reported{false};
  bool expect_enabled{false};  ///< enable() completed: leaving OE is a fault
  /// Seen in (or commanded towards) a state with the power stage on since configure(): only such
  /// a drive is sent a quick stop or shutdown.
  bool energised{false};
  bool left_reported{false};
  bool following_reported{false};
  bool fault_reported{false};
  bool limited{false};
  bool invalid{false};
};

/// Implementation of DriveSystem.
class DriveSystem::Impl final : public FramePump {
 public:
  Impl(DriveSystemConfig config, const ChannelMap& channels, Clock& clock);

  // FramePump (non-RT waits): drains every bus, runs the master heartbeat and the timeouts, and
  // hands what it found to the service fault sink (deliver_faults()).
  void pump(TimeNs now_ns) override;

  // Service bookkeeping (non-RT).
  /// Starts a service: delivers what is still queued, then collects afresh for `phase`.
  void begin_service(ServicePhase phase);
  /// Moves every queued fault to service_faults_ and the sink, described now.
  void deliver_faults();
  /// From now on only faults seen after this call stop the service (throw_if_stopping_fault).
  void arm_stopping_faults() noexcept {
    armed_ = true;
    drive_fault_stops_ = true;
    have_stop_fault_ = false;
  }
  /// Throws DriveStateError for the first stopping fault delivered since arm_stopping_faults().
  void throw_if_stopping_fault(const std::string& during);
  /// Waits until every drive confirmed the NMT start (operational heartbeat or a PDO).
  void confirm_nmt_start();
  /// configure()'s message when drive `d` sent no boot-up that answers the reset in time.
  [[nodiscard]] std::string boot_timeout_text(const DriveRuntime& d) const;
  /// quick_stop() (quick = true) or disable() (drive_stop.cpp).
  StopReport stop_all(bool quick);
  /// stop_all()'s first step for drive `d`: its outcome when it is known at once (not started, not
  /// answering, in fault, already stopped), or none when the stop was sent and is waited for.
  std::optional<StopOutcome> send_stop(DriveRuntime& d, bool quick);
  /// stop_all()'s wait: polls the drives `waiting` marks until each has stopped, faulted, stopped
  /// answering or enable_timeout_ms has passed, and sets its report.outcome.
  void wait_stopped(bool quick, std::vector<bool>& waiting, StopReport& report);
  /// refresh_status(); false when the read fails (SDO mode: the drive does not answer).
  bool refresh_answers(DriveRuntime& d);

  // Frame handling (RT-safe).
  void drain(TimeNs now_ns) noexcept;
  void dispatch(int bus, const CanFrame& frame, TimeNs now_ns) noexcept;
  void update_status(DriveRuntime& d, std::uint16_t statusword, TimeNs now_ns) noexcept;
  void check_timeouts(TimeNs now_ns) noexcept;
  void produce_heartbeat(TimeNs now_ns) noexcept;
  void push_fault(FaultKind kind, int bus, int drive, std::uint16_t code, TimeNs now_ns) noexcept;
  SendStatus send(int bus, const CanFrame& frame, int drive, TimeNs now_ns) noexcept;
  /// Records the fault of a frame the channel refused with `status`.
  void send_failed(int bus, const CanFrame& frame, int drive, SendStatus status,
                   TimeNs now_ns) noexcept;
  /// Sends tx_frames_[0, count) on `bus` as one batch (tx_drive_ names each frame's drive, -1 for
  /// none); a refused frame becomes a fault and the rest are still tried.
  void send_tx_frames(int bus, std::size_t count, TimeNs now_ns) noexcept;
  bool send_controlword_pdo(DriveRuntime& d, std::uint16_t cw, TimeNs now_ns) noexcept;

  // Non-RT services.
  void send_nmt(int bus, NmtCommand command, NodeId node);
  void send_controlword(DriveRuntime& d, std::uint16_t cw);
  void refresh_status(DriveRuntime& d);
  void configure_drive(DriveRuntime& d);
  /// Computes d.pdo from d.layout; throws DriveConfigError when a PDO lacks an object the cycle
  /// needs.
  void compute_offsets(DriveRuntime& d);
  void remap_pdo(DriveRuntime& d, std::uint16_t comm_index, std::uint16_t map_index,
                 const PdoConfig& pdo, bool tpdo);
  void write_optional(DriveRuntime& d, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                      int size);
  void sleep_step(TimeNs step_ns);
  [[nodiscard]] std::string who(const DriveRuntime& d) const;
  [[nodiscard]] std::string describe(const DriveFault& fault) const;

  DriveSystemConfig config_;
  Clock& clock_;
  std::vector<BusRuntime> buses_;
  std::vector<DriveRuntime> drives_;
  std::vector<double> commanded_;
  CycleFeedback feedback_{};
  FaultList pending_{};
  FaultList write_faults_{};
  std::uint64_t sync_count_{0};
  TimeNs next_master_heartbeat_ns_{0};
  /// One bus's frames of a cycle: a cyclic RPDO per drive, then the SYNC (sent as one batch).
  std::array<CanFrame, kMaxDrives + 1> tx_frames_{};
  std::array<int, kMaxDrives + 1> tx_drive_{};
  /// Receive batch of drain().
  std::array<CanFrame, 32> rx_frames_{};
  bool configured_{false};
  // Services (non-RT).
  ServiceFaultSink sink_;
  ServicePhase phase_{ServicePhase::kConfigure};
  FaultList service_faults_{};
  bool armed_{false};  ///< stopping faults count (arm_stopping_faults())
  bool have_stop_fault_{false};
  bool drive_fault_stops_{true};  ///< a statusword fault is a stopping fault (not in configure)
                                  ///< ///< stop_fault_ holds the first stopping fault since arming
  DriveFault stop_fault_{};
};

}  // namespace teleop::hal::canopen
