#pragma once
// CiA 301 / CiA 402 protocol constants used by the master and the drive emulator
// (docs/reference.md: CiA 301 COB-IDs, NMT, heartbeat, SYNC, PDO; CiA 402 objects).
#include <cstdint>

#include "teleop/core/enum_names.hpp"

namespace teleop::hal::canopen {

/// A CANopen node id (1..127).
using NodeId = std::uint8_t;

/// Highest valid node id.
inline constexpr NodeId kMaxNodeId = 127;

/// Function codes (base COB-IDs; add the node id where one applies).
namespace cob {
inline constexpr std::uint32_t kNmt = 0x000;        ///< NMT command (master → all)
inline constexpr std::uint32_t kSync = 0x080;       ///< SYNC
inline constexpr std::uint32_t kEmcy = 0x080;       ///< EMCY + node id
inline constexpr std::uint32_t kTpdo1 = 0x180;      ///< TPDO1 + node id (drive → master)
inline constexpr std::uint32_t kRpdo1 = 0x200;      ///< RPDO1 + node id (master → drive)
inline constexpr std::uint32_t kTpdo2 = 0x280;      ///< TPDO2 + node id
inline constexpr std::uint32_t kRpdo2 = 0x300;      ///< RPDO2 + node id
inline constexpr std::uint32_t kTpdo3 = 0x380;      ///< TPDO3 + node id
inline constexpr std::uint32_t kRpdo3 = 0x400;      ///< RPDO3 + node id
inline constexpr std::uint32_t kTpdo4 = 0x480;      ///< TPDO4 + node id
inline constexpr std::uint32_t kRpdo4 = 0x500;      ///< RPDO4 + node id
inline constexpr std::uint32_t kSdoTx = 0x580;      ///< SDO response (server → client) + node id
inline constexpr std::uint32_t kSdoRx = 0x600;      ///< SDO request (client → server) + node id
inline constexpr std::uint32_t kHeartbeat = 0x700;  ///< heartbeat / boot-up + node id
/// Mask that separates the function code from the node id.
inline constexpr std::uint32_t kFunctionMask = 0x780;
/// Mask that extracts the node id.
inline constexpr std::uint32_t kNodeMask = 0x07F;
/// COB-ID of the default TPDO `n` (1..4) of `node`.
constexpr std::uint32_t tpdo(int n, NodeId node) noexcept {
  return kTpdo1 + 0x100U * static_cast<std::uint32_t>(n - 1) + node;
}
/// COB-ID of the default RPDO `n` (1..4) of `node`.
constexpr std::uint32_t rpdo(int n, NodeId node) noexcept {
  return kRpdo1 + 0x100U * static_cast<std::uint32_t>(n - 1) + node;
}
}  // namespace cob

/// NMT command specifiers (byte 0 of an NMT frame).
enum class NmtCommand : std::uint8_t {
  kStart = 0x01,                ///< → operational
  kStop = 0x02,                 ///< → stopped
  kEnterPreOperational = 0x80,  ///< → pre-operational
  kResetNode = 0x81,            ///< application reset
  kResetCommunication = 0x82,   ///< communication reset
};

/// NMT states as carried by the heartbeat byte.
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,          ///< boot-up message
  kStopped = 0x04,         ///< stopped
  kOperational = 0x05,     ///< operational
  kPreOperational = 0x7F,  ///< pre-operational
  kUnknown = 0xFF,         ///< nothing heard yet (not on the wire)
};

/// Names of the NMT states (fault texts).
inline constexpr teleop::EnumNames<NmtState, 5> kNmtStateNames{{
    {NmtState::kBootUp, "boot-up"},
    {NmtState::kStopped, "stopped"},
    {NmtState::kOperational, "operational"},
    {NmtState::kPreOperational, "pre-operational"},
    {NmtState::kUnknown, "unknown"},
}};

/// Name of an NMT state (kNmtStateNames; "unknown" for a value not listed). Static string.
const char* nmt_state_name(NmtState state) noexcept;

/// Object dictionary indices used by this master.
namespace od {
inline constexpr std::uint16_t kDeviceType = 0x1000;                ///< U32 device type
inline constexpr std::uint16_t kErrorRegister = 0x1001;             ///< U8 error register
inline constexpr std::uint16_t kCommunicationCyclePeriod = 0x1006;  ///< U32 [µs]
inline constexpr std::uint16_t kConsumerHeartbeat = 0x1016;         ///< U32 array: (node<<16)|ms
inline constexpr std::uint16_t kProducerHeartbeat = 0x1017;         ///< U16 [ms]
inline constexpr std::uint16_t kIdentity = 0x1018;                  ///< identity record
inline constexpr std::uint16_t kSyncCounterOverflow = 0x1019;       ///< U8 (0 = SYNC without data)
inline constexpr std::uint16_t kRpdoComm = 0x1400;                  ///< RPDO communication (+ n-1)
inline constexpr std::uint16_t kRpdoMap = 0x1600;                   ///< RPDO mapping (+ n-1)
inline constexpr std::uint16_t kTpdoComm = 0x1800;                  ///< TPDO communication (+ n-1)
inline constexpr std::uint16_t kTpdoMap = 0x1A00;                   ///< TPDO mapping (+ n-1)
inline constexpr std::uint16_t kAbortConnection = 0x6007;           ///< I16 abort connection option
inline constexpr std::uint16_t kControlword = 0x6040;               ///< U16
inline constexpr std::uint16_t kStatusword = 0x6041;                ///< U16
inline constexpr std::uint16_t kQuickStopOption = 0x605A;           ///< I16
inline constexpr std::uint16_t kModesOfOperation = 0x6060;          ///< I8
inline constexpr std::uint16_t kModesDisplay = 0x6061;              ///< I8
inline constexpr std::uint16_t kPositionDemand = 0x6062;            ///< I32 [counts]
inline constexpr std::uint16_t kPositionActual = 0x6064;            ///< I32 [counts]
inline constexpr std::uint16_t kFollowingErrorWindow = 0x6065;      ///< U32 [counts]
inline constexpr std::uint16_t kFollowingErrorTimeout = 0x6066;     ///< U16 [ms]
inline constexpr std::uint16_t kVelocityActual = 0x606C;            ///< I32 [counts/s]
inline constexpr std::uint16_t kTargetPosition = 0x607A;            ///< I32 [counts]
inline constexpr std::uint16_t kInterpolationPeriod =
    0x60C2;  ///< record: sub1 U8, sub2 I8 exponent
inline constexpr std::uint16_t kFollowingErrorActual = 0x60F4;  ///< I32 [counts]
inline constexpr std::uint16_t kSupportedModes = 0x6502;        ///< U32, bit (mode-1)
/// Dummy mapping of an UNSIGNED32 (CiA 301 §7.4.7.1: data type index as mapped object): RPDO
/// bytes a drive skips, e.g. the other drives' targets in a shared CAN FD RPDO.
inline constexpr std::uint16_t kDummyUnsigned32 = 0x0007;
}  // namespace od

/// PDO communication parameter constants.
namespace pdo_comm {
inline constexpr std::uint32_t kCobIdInvalid = 0x8000'0000U;  ///< bit 31: PDO disabled
inline constexpr std::uint8_t kSyncAcyclic = 0;               ///< synchronous, acyclic
inline constexpr std::uint8_t kEventVendor = 254;   ///< event-driven (manufacturer specific)
inline constexpr std::uint8_t kEventProfile = 255;  ///< event-driven (device profile)
}  // namespace pdo_comm

/// CiA 402 mode of operation: cyclic synchronous position.
inline constexpr std::int8_t kModeCsp = 8;

}  // namespace teleop::hal::canopen
