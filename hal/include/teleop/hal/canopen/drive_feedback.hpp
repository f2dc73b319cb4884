#pragma once
// What one cycle of the drive layer reports: measured positions, per-drive status and the faults
// seen since the previous cycle (DriveCycle::read_feedback()).
#include <array>
#include <cstdint>

#include "teleop/core/types.hpp"
#include "teleop/hal/canopen/cia402.hpp"
#include "teleop/hal/canopen/drive_fault.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::hal::canopen {

/// Largest number of drives (joints) of one drive system.
inline constexpr int kMaxDrives = 16;
/// Largest number of buses of one drive system.
inline constexpr int kMaxBuses = 4;

/// Per-drive state as seen by the master in the current cycle (indexed by joint).
struct DriveStatus {
  Cia402State state{Cia402State::kUnknown};  ///< decoded from the last statusword
  std::uint16_t statusword{0};               ///< last statusword
  NmtState nmt{NmtState::kUnknown};          ///< last heartbeat state
  bool heartbeat_ok{false};                  ///< heartbeat seen within the timeout
  bool feedback_fresh{false};                ///< position TPDO received this cycle
  int missed_tpdo{0};                        ///< consecutive expected TPDOs not received
  std::int32_t position_counts{0};           ///< last 0x6064 [counts]
  std::int32_t target_counts{0};             ///< last commanded 0x607A [counts]
  TimeNs last_heartbeat_ns{0};  ///< receive time of the last heartbeat [ns] (Clock time)
};

/// Result of read_feedback(): one cycle's measurement.
struct CycleFeedback {
  int joints{0};                                 ///< number of joints (drives)
  std::array<double, kMaxDrives> positions{};    ///< measured joint positions [rad or m]
  std::array<DriveStatus, kMaxDrives> drives{};  ///< status per joint
  FaultList faults;                              ///< faults detected since the previous call
  bool all_operation_enabled{false};             ///< every drive reports operation enabled
  TimeNs time_ns{0};                             ///< time of the read [ns]
  std::uint64_t cycle{0};                        ///< number of SYNCs sent so far

  /// Measured positions as the slave joint vector (first 6 joints).
  [[nodiscard]] teleop::JointVector joint_vector() const noexcept;
};

}  // namespace teleop::hal::canopen
