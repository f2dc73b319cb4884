#include "teleop/hal/canopen/emcy.hpp"

#include "teleop/core/enum_names.hpp"
#include "teleop/hal/can/can_codec.hpp"

namespace teleop::hal::canopen {

std::optional<EmcyMessage> decode_emcy(const CanFrame& frame) noexcept {
  const std::uint32_t node = frame.id & cob::kNodeMask;
  if (frame.extended || frame.rtr || (frame.id & cob::kFunctionMask) != cob::kEmcy || node == 0) {
    return std::nullopt;
  }
  EmcyMessage msg{};
  msg.node = static_cast<NodeId>(node);
  // A short EMCY reads as if padded with zeros to its 8 bytes.
  CanFrame b{};
  b.len = kCanMaxLen;
  for (std::size_t i = 0; i < kCanMaxLen && i < frame.len; ++i) {
    b.data[i] = frame.data[i];
  }
  (void)can_get_le(b, 0, msg.code);
  msg.error_register = b.data[2];
  for (std::size_t i = 0; i < msg.vendor.size(); ++i) {
    msg.vendor[i] = b.data[3 + i];
  }
  return msg;
}

CanFrame encode_emcy(const EmcyMessage& msg) noexcept {
  CanFrame frame{};
  frame.id = cob::kEmcy + msg.node;
  frame.len = 8;
  (void)can_put_le(frame, 0, msg.code);
  frame.data[2] = msg.error_register;
  for (std::size_t i = 0; i < msg.vendor.size(); ++i) {
    frame.data[3 + i] = msg.vendor[i];
  }
  return frame;
}

namespace {

/// The EMCY codes named one by one (docs/reference.md#cia-301-emcy); others are named by their
/// class (the high byte) below.
constexpr teleop::EnumNames<std::uint16_t, 23> kEmcyCodeNames{{
    {emcy_code::kErrorReset, "error reset or no error"},
    {emcy_code::kGeneric, "generic error"},
    {emcy_code::kOverCurrent, "continuous over-current"},
    {0x2320, "short circuit or earth leakage"},
    {emcy_code::kOverVoltage, "DC link over-voltage"},
    {emcy_code::kUnderVoltage, "DC link under-voltage"},
    {emcy_code::kOverTemperature, "excess temperature device"},
    {0x4310, "excess temperature drive"},
    {0x5530, "EEPROM / data storage error"},
    {0x6100, "internal software error"},
    {0x7305, "incremental sensor 1 fault"},
    {0x7500, "communication error"},
    {emcy_code::kCanOverrun, "CAN overrun (objects lost)"},
    {emcy_code::kCanErrorPassive, "CAN in error passive mode"},
    {emcy_code::kHeartbeat, "life guard or heartbeat error"},
    {emcy_code::kBusOffRecovered, "recovered from bus-off"},
    {0x8150, "CAN-ID collision"},
    {emcy_code::kPdoTooShort, "PDO not processed due to length error"},
    {emcy_code::kPdoTooLong, "PDO length exceeded"},
    {0x8240, "unexpected SYNC data length"},
    {emcy_code::kRpdoTimeout, "RPDO timeout"},
    {emcy_code::kFollowingError, "following error"},
    {0x8612, "reference limit"},
}};

}  // namespace

const char* emcy_code_name(std::uint16_t code) noexcept {
  const std::string_view name = teleop::to_name(kEmcyCodeNames, code, {});
  if (!name.empty()) {
    return name.data();  // a literal: NUL-terminated
  }
  switch (code >> 8U) {
    case 0x00:
      return "error reset or no error";
    case 0x10:
      return "generic error";
    case 0x20:
    case 0x21:
    case 0x22:
    case 0x23:
      return "current";
    case 0x30:
    case 0x31:
    case 0x32:
    case 0x33:
      return "voltage";
    case 0x40:
    case 0x41:
    case 0x42:
    case 0x43:
      return "temperature";
    case 0x50:
      return "device hardware";
    case 0x60:
    case 0x61:
    case 0x62:
    case 0x63:
      return "device software";
    case 0x70:
    case 0x71:
    case 0x72:
    case 0x73:
    case 0x74:
    case 0x75:
      return "additional modules";
    case 0x80:
    case 0x81:
    case 0x82:
      return "communication";
    case 0x84:
    case 0x85:
    case 0x86:
      return "monitoring (device profile)";
    case 0x90:
      return "external error";
    case 0xF0:
      return "additional functions";
    case 0xFF:
      return "device specific";
    default:
      break;
  }
  return "unknown error code";
}

}  // namespace teleop::hal::canopen
