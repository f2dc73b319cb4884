#include "teleop/hal/canopen/emcy.hpp"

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

const char* emcy_code_name(std::uint16_t code) noexcept {
  switch (code) {
    case emcy_code::kErrorReset:
      return "error reset or no error";
    case emcy_code::kGeneric:
      return "generic error";
    case emcy_code::kOverCurrent:
      return "continuous over-current";
    case 0x2320:
      return "short circuit or earth leakage";
    case emcy_code::kOverVoltage:
      return "DC link over-voltage";
    case emcy_code::kUnderVoltage:
      return "DC link under-voltage";
    case emcy_code::kOverTemperature:
      return "excess temperature device";
    case 0x4310:
      return "excess temperature drive";
    case 0x5530:
      return "EEPROM / data storage error";
    case 0x6100:
      return "internal software error";
    case 0x7305:
      return "incremental sensor 1 fault";
    case 0x7500:
      return "communication error";
    case emcy_code::kCanOverrun:
      return "CAN overrun (objects lost)";
    case emcy_code::kCanErrorPassive:
      return "CAN in error passive mode";
    case emcy_code::kHeartbeat:
      return "life guard or heartbeat error";
    case emcy_code::kBusOffRecovered:
      return "recovered from bus-off";
    case 0x8150:
      return "CAN-ID collision";
    case emcy_code::kPdoTooShort:
      return "PDO not processed due to length error";
    case emcy_code::kPdoTooLong:
      return "PDO length exceeded";
    case 0x8240:
      return "unexpected SYNC data length";
    case emcy_code::kRpdoTimeout:
      return "RPDO timeout";
    case emcy_code::kFollowingError:
      return "following error";
    case 0x8612:
      return "reference limit";
    default:
      break;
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
