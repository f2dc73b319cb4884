#pragma once
// EMCY (CiA 301 emergency) message decoding and standard error-code names (CiA 301 / CiA 402).
#include <array>
#include <cstdint>
#include <optional>

#include "teleop/hal/can/can_frame.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

/// Standard EMCY error codes used by this stack.
namespace emcy_code {
inline constexpr std::uint16_t kErrorReset = 0x0000;       ///< error reset / no error
inline constexpr std::uint16_t kGeneric = 0x1000;          ///< generic error
inline constexpr std::uint16_t kOverCurrent = 0x2310;      ///< continuous over-current
inline constexpr std::uint16_t kOverVoltage = 0x3210;      ///< DC link over-voltage
inline constexpr std::uint16_t kUnderVoltage = 0x3220;     ///< DC link under-voltage
inline constexpr std::uint16_t kOverTemperature = 0x4210;  ///< excess temperature device
inline constexpr std::uint16_t kCanOverrun = 0x8110;       ///< CAN overrun (objects lost)
inline constexpr std::uint16_t kCanErrorPassive = 0x8120;  ///< CAN in error passive mode
inline constexpr std::uint16_t kHeartbeat = 0x8130;        ///< life guard / heartbeat error
inline constexpr std::uint16_t kBusOffRecovered = 0x8140;  ///< recovered from bus-off
inline constexpr std::uint16_t kPdoTooShort = 0x8210;      ///< PDO not processed: length error
inline constexpr std::uint16_t kPdoTooLong = 0x8220;       ///< PDO length exceeded
inline constexpr std::uint16_t kRpdoTimeout = 0x8250;      ///< RPDO timeout
inline constexpr std::uint16_t kFollowingError = 0x8611;   ///< CiA 402 following error
}  // namespace emcy_code

/// One decoded EMCY frame.
struct EmcyMessage {
  NodeId node{0};                        ///< producer node id
  std::uint16_t code{0};                 ///< error code (bytes 0-1, little-endian)
  std::uint8_t error_register{0};        ///< object 0x1001 (byte 2)
  std::array<std::uint8_t, 5> vendor{};  ///< manufacturer-specific bytes 3-7
};

/// Decodes an EMCY frame (COB-ID 0x081..0x0FF, 8 bytes; shorter frames are zero-padded).
/// Returns nothing for frames that are not EMCY (SYNC 0x080 or other ids).
std::optional<EmcyMessage> decode_emcy(const CanFrame& frame) noexcept;

/// Encodes an EMCY frame.
CanFrame encode_emcy(const EmcyMessage& msg) noexcept;

/// Name of an EMCY error code: the exact name for codes listed above, else the name of the CiA 301
/// class (e.g. "current", "voltage", "temperature", "communication", "device specific").
/// Returns a static string; real-time safe.
const char* emcy_code_name(std::uint16_t code) noexcept;

}  // namespace teleop::hal::canopen
