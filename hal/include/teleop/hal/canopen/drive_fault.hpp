#pragma once
// Typed faults reported by the drive system's cycle API (fixed capacity, real-time safe).
#include <array>
#include <cstdint>

#include "teleop/core/enum_names.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::hal::canopen {

/// Kinds of faults (each reported in the cycle it is detected).
enum class FaultKind : std::uint8_t {
  kTxQueueFull,       ///< a PDO or SYNC could not be queued (ENOBUFS): the cycle's command is lost
  kSendFailed,        ///< another send error (kInvalid/kError)
  kMissedTpdo,        ///< no position feedback for `tpdo_miss_limit` consecutive expected SYNCs
  kHeartbeatTimeout,  ///< no heartbeat from a drive within heartbeat_timeout_ms
  kNodeStateChanged,  ///< a drive's heartbeat reports boot-up / stopped / pre-operational
  kEmcy,              ///< EMCY received (code, register, vendor bytes, name)
  kDriveFault,        ///< statusword reports fault / fault reaction active
  kLeftOperationEnabled,  ///< a drive left "operation enabled" while enabled
  kFollowingError,        ///< statusword bit 13 (CSP following error)
  kBusOff,                ///< controller bus-off
  kErrorPassive,          ///< controller error passive
  kBusError,              ///< other bus errors (ACK, overflow, TX timeout)
  kPdoLength,             ///< a TPDO with an unexpected length
  kInvalidCommand,        ///< a joint target was not finite: previous target kept
  kCommandLimited,        ///< a joint target was outside the joint limits: clamped
};

/// Names of the fault kinds (DriveFault::name, log lines).
inline constexpr teleop::EnumNames<FaultKind, 15> kFaultKindNames{{
    {FaultKind::kTxQueueFull, "CAN transmit queue full"},
    {FaultKind::kSendFailed, "CAN send failed"},
    {FaultKind::kMissedTpdo, "missed position feedback (TPDO)"},
    {FaultKind::kHeartbeatTimeout, "heartbeat timeout"},
    {FaultKind::kNodeStateChanged, "drive NMT state changed"},
    {FaultKind::kEmcy, "emergency (EMCY)"},
    {FaultKind::kDriveFault, "drive in fault"},
    {FaultKind::kLeftOperationEnabled, "drive left operation enabled"},
    {FaultKind::kFollowingError, "following error"},
    {FaultKind::kBusOff, "bus-off"},
    {FaultKind::kErrorPassive, "error passive"},
    {FaultKind::kBusError, "CAN bus error"},
    {FaultKind::kPdoLength, "PDO length mismatch"},
    {FaultKind::kInvalidCommand, "non-finite joint target"},
    {FaultKind::kCommandLimited, "joint target outside limits (clamped)"},
}};

/// Name of a fault kind ("heartbeat timeout"; kFaultKindNames, "unknown fault" for a value not
/// listed). Static string.
const char* fault_kind_name(FaultKind kind) noexcept;

/// One fault event.
struct DriveFault {
  FaultKind kind{FaultKind::kEmcy};  ///< what happened
  int bus{-1};                       ///< bus index in the config (-1 = none)
  int drive{-1};                     ///< drive index in the config (-1 = bus-level)
  std::uint8_t node{0};              ///< node id (0 = bus-level)
  /// EMCY code / statusword / NMT state / COB-ID / error flags; kHeartbeatTimeout: time since the
  /// drive's last heartbeat at detection [ms] (saturates at 65535).
  std::uint16_t code{0};
  std::uint8_t error_register{0};        ///< EMCY error register
  std::array<std::uint8_t, 5> vendor{};  ///< EMCY vendor bytes
  TimeNs time_ns{0};                     ///< detection time [ns]
  /// Decoded name: the EMCY code name for kEmcy, else fault_kind_name(kind). Static string.
  const char* name{""};
};

/// Fixed-capacity list of the faults of one cycle.
struct FaultList {
  /// Capacity per cycle; further faults are counted in `overflow`.
  static constexpr int kCapacity = 32;
  std::array<DriveFault, kCapacity> items{};  ///< faults, in detection order
  int count{0};                               ///< valid entries
  int overflow{0};                            ///< faults that did not fit

  /// Appends (or counts the overflow).
  void push(const DriveFault& fault) noexcept {
    if (count < kCapacity) {
      items[static_cast<std::size_t>(count++)] = fault;
    } else {
      ++overflow;
    }
  }
  /// Empties the list.
  void clear() noexcept {
    count = 0;
    overflow = 0;
  }
  /// True when no fault is listed.
  [[nodiscard]] bool empty() const noexcept { return count == 0 && overflow == 0; }
  /// True when a fault of `kind` is listed.
  [[nodiscard]] bool contains(FaultKind kind) const noexcept {
    for (int i = 0; i < count; ++i) {
      if (items[static_cast<std::size_t>(i)].kind == kind) {
        return true;
      }
    }
    return false;
  }
};

}  // namespace teleop::hal::canopen
