#pragma once
// SDO (CiA 301) expedited transfer codec and abort codes. Pure functions; used by SdoClient
// (master) and by the drive emulator's SDO server.
#include <cstdint>
#include <optional>

#include "teleop/hal/can/can_frame.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

/// CiA 301 SDO abort codes used by this stack.
namespace sdo_abort {
inline constexpr std::uint32_t kToggleBit = 0x05030000;          ///< toggle bit not alternated
inline constexpr std::uint32_t kTimeout = 0x05040000;            ///< SDO protocol timed out
inline constexpr std::uint32_t kBadCommand = 0x05040001;         ///< command specifier not valid
inline constexpr std::uint32_t kUnsupportedAccess = 0x06010000;  ///< unsupported access
inline constexpr std::uint32_t kWriteOnly = 0x06010001;    ///< attempt to read a write-only object
inline constexpr std::uint32_t kReadOnly = 0x06010002;     ///< attempt to write a read-only object
inline constexpr std::uint32_t kNoObject = 0x06020000;     ///< object does not exist
inline constexpr std::uint32_t kNotMappable = 0x06040041;  ///< object cannot be mapped to a PDO
inline constexpr std::uint32_t kMappingTooLong = 0x06040042;  ///< mapping exceeds PDO length
inline constexpr std::uint32_t kIncompatible = 0x06040043;    ///< general parameter incompatibility
inline constexpr std::uint32_t kHardware = 0x06060000;        ///< access failed: hardware error
inline constexpr std::uint32_t kTypeMismatch = 0x06070010;    ///< data type / length mismatch
inline constexpr std::uint32_t kTooLong = 0x06070012;         ///< data type: length too high
inline constexpr std::uint32_t kTooShort = 0x06070013;        ///< data type: length too low
inline constexpr std::uint32_t kNoSubIndex = 0x06090011;      ///< sub-index does not exist
inline constexpr std::uint32_t kInvalidValue = 0x06090030;    ///< value range exceeded
inline constexpr std::uint32_t kValueTooHigh = 0x06090031;    ///< value too high
inline constexpr std::uint32_t kValueTooLow = 0x06090032;     ///< value too low
inline constexpr std::uint32_t kGeneral = 0x08000000;         ///< general error
inline constexpr std::uint32_t kCannotTransfer = 0x08000020;  ///< data cannot be transferred
inline constexpr std::uint32_t kLocalControl = 0x08000021;    ///< ... because of local control
inline constexpr std::uint32_t kDeviceState = 0x08000022;     ///< ... because of device state
}  // namespace sdo_abort

/// Human-readable text for an SDO abort code ("object does not exist in the object dictionary").
/// Unknown codes give "unknown abort code". Returns a static string.
const char* sdo_abort_message(std::uint32_t code) noexcept;

/// Command specifier bytes of expedited transfers.
namespace sdo_cs {
inline constexpr std::uint8_t kUploadRequest = 0x40;  ///< client: initiate upload
inline constexpr std::uint8_t kDownloadReply = 0x60;  ///< server: download confirmed
inline constexpr std::uint8_t kAbort = 0x80;          ///< either side: abort transfer
/// Expedited download request with `size` (1..4) data bytes: 0x2F/0x2B/0x27/0x23.
constexpr std::uint8_t download_request(int size) noexcept {
  return static_cast<std::uint8_t>(0x23U | (static_cast<unsigned>(4 - size) << 2U));
}
/// Expedited upload reply with `size` (1..4) data bytes: 0x4F/0x4B/0x47/0x43.
constexpr std::uint8_t upload_reply(int size) noexcept {
  return static_cast<std::uint8_t>(0x43U | (static_cast<unsigned>(4 - size) << 2U));
}
}  // namespace sdo_cs

/// A decoded SDO frame (either direction), expedited only.
struct SdoMessage {
  /// What the frame is.
  enum class Kind : std::uint8_t {
    kDownloadRequest,  ///< client → server: write `value` (`size` bytes, 0 = size not indicated)
    kDownloadReply,    ///< server → client: write confirmed
    kUploadRequest,    ///< client → server: read
    kUploadReply,      ///< server → client: `value` (`size` bytes, 0 = size not indicated)
    kAbort,            ///< either: `value` is the abort code
    kSegmented,        ///< a segmented/block transfer (not supported by this stack)
    kInvalid,          ///< not a valid SDO command specifier
  };
  Kind kind{Kind::kInvalid};  ///< kind of frame
  std::uint16_t index{0};     ///< object index
  std::uint8_t sub{0};        ///< sub-index
  std::uint8_t size{0};       ///< data size [bytes] (expedited: 1..4; 0 = not indicated)
  std::uint32_t value{0};     ///< data (little-endian, zero-extended) or abort code
};

/// Decodes an SDO frame payload (`frame.len` must be 8, else kInvalid).
SdoMessage decode_sdo(const CanFrame& frame) noexcept;

/// Encodes `msg` into an 8-byte frame with COB-ID `cob_id`.
CanFrame encode_sdo(std::uint32_t cob_id, const SdoMessage& msg) noexcept;

}  // namespace teleop::hal::canopen
