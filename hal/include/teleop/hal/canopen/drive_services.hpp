#pragma once
// What the blocking (non-real-time) drive services report: the faults seen while they wait, handed
// on at once, and the per-drive outcome of a stop.
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "teleop/core/enum_names.hpp"
#include "teleop/hal/canopen/drive_fault.hpp"

namespace teleop::hal::canopen {

/// The blocking service a fault was seen in.
enum class ServicePhase : std::uint8_t {
  kConfigure,   ///< configure(): NMT reset, SDO configuration, NMT start
  kEnable,      ///< enable(): target := actual, CiA 402 transitions to operation enabled
  kQuickStop,   ///< quick_stop()
  kDisable,     ///< disable()
  kFaultReset,  ///< fault_reset()
};

/// Names of the service phases (log lines, the daemon's "drive fault during <phase>").
inline constexpr teleop::EnumNames<ServicePhase, 5> kServicePhaseNames{{
    {ServicePhase::kConfigure, "configure"},
    {ServicePhase::kEnable, "enable"},
    {ServicePhase::kQuickStop, "quick stop"},
    {ServicePhase::kDisable, "disable"},
    {ServicePhase::kFaultReset, "fault reset"},
}};

/// Name of a service phase (kServicePhaseNames; "service" for a value not listed). Static string.
const char* service_phase_name(ServicePhase phase) noexcept;

/// Receives every fault the moment a blocking service sees it (on the thread that called the
/// service; non-RT: it may log). `text` is DriveSystem::describe(fault) at detection time, so its
/// figures are current.
using ServiceFaultSink =
    std::function<void(ServicePhase phase, const DriveFault& fault, const std::string& text)>;

/// Faults that stop a service: everything but the warnings a next frame recovers from (transmit
/// queue full, error passive) and the cycle's own command checks.
[[nodiscard]] bool fault_stops_service(const DriveFault& fault) noexcept;

/// Outcome of quick_stop() / disable() for one drive.
enum class StopOutcome : std::uint8_t {
  kDone,     ///< reached the requested state
  kInFault,  ///< in fault (or fault reaction): held by its fault reaction, not in the state asked
  kNoResponse,  ///< did not confirm within enable_timeout_ms, or its heartbeat/SDO is lost
  kNotStarted,  ///< never energised since configure() (e.g. start-up failed before it): not sent
};

/// Names of the stop outcomes (the daemon's shutdown report).
inline constexpr teleop::EnumNames<StopOutcome, 4> kStopOutcomeNames{{
    {StopOutcome::kDone, "done"},
    {StopOutcome::kInFault, "in fault"},
    {StopOutcome::kNoResponse, "not responding"},
    {StopOutcome::kNotStarted, "not started"},
}};

/// Name of a stop outcome (kStopOutcomeNames; "unknown" for a value not listed). Static string.
const char* stop_outcome_name(StopOutcome outcome) noexcept;

/// Result of quick_stop() / disable(): one outcome per drive, and the counts.
struct StopReport {
  std::array<StopOutcome, 16> outcome{};  ///< per joint (first `joints` valid)
  int joints{0};                          ///< number of drives
  int done{0};                            ///< drives that reached the requested state
  int in_fault{0};                        ///< drives in fault
  int no_response{0};                     ///< drives that did not confirm in time
  int not_started{0};                     ///< drives never energised (not commanded)
  /// True when every drive reached the requested state.
  [[nodiscard]] bool all_done() const noexcept { return done == joints; }
};

/// The drive layer's blocking services (implemented by DriveSystem): each waits for the drives'
/// answers on the Clock, throws CanopenError subclasses (the stops return a StopReport instead) and
/// hands every fault it sees to the service fault sink at once. Never called from the SCHED_FIFO
/// loop: the daemon runs them between cycles at normal priority (ServiceSupervision), so the drive
/// peers and the SDO replies a service waits for are not starved. The real-time side is DriveCycle.
class DriveServices {
 public:
  DriveServices() = default;
  DriveServices(const DriveServices&) = delete;
  DriveServices& operator=(const DriveServices&) = delete;
  DriveServices(DriveServices&&) = delete;
  DriveServices& operator=(DriveServices&&) = delete;

  /// NMT reset, SDO configuration, NMT start (DriveSystem::configure()).
  virtual void configure() = 0;
  /// CiA 402 transitions to operation enabled, target := actual first.
  virtual void enable() = 0;
  /// Shutdown of every energised drive, waiting for confirmation; never throws on a drive's answer.
  virtual StopReport disable() = 0;
  /// Quick stop of every energised drive, waiting for confirmation; never throws on an answer.
  virtual StopReport quick_stop() = 0;
  /// Fault reset of every drive in fault, waiting for switch on disabled.
  virtual void fault_reset() = 0;
  /// Installs the sink that receives each fault a service sees, at once (empty = none).
  virtual void set_service_fault_sink(ServiceFaultSink sink) = 0;
  /// Faults seen by the last service call (valid until the next one starts).
  [[nodiscard]] virtual const FaultList& last_service_faults() const noexcept = 0;

 protected:
  ~DriveServices() = default;
};

}  // namespace teleop::hal::canopen
