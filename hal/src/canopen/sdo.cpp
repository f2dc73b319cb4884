#include "teleop/hal/canopen/sdo.hpp"

#include "teleop/core/enum_names.hpp"
#include "teleop/hal/can/can_codec.hpp"

namespace teleop::hal::canopen {

namespace {

/// Abort codes and their texts (docs/reference.md#cia-301-sdo-expedited-transfer).
constexpr teleop::EnumNames<std::uint32_t, 26> kSdoAbortMessages{{
    {sdo_abort::kToggleBit, "toggle bit not alternated"},
    {sdo_abort::kTimeout, "SDO protocol timed out (no reply from the node)"},
    {sdo_abort::kBadCommand, "client/server command specifier not valid or unknown"},
    {0x05040005, "out of memory"},
    {sdo_abort::kUnsupportedAccess, "unsupported access to an object"},
    {sdo_abort::kWriteOnly, "attempt to read a write-only object"},
    {sdo_abort::kReadOnly, "attempt to write a read-only object"},
    {sdo_abort::kNoObject, "object does not exist in the object dictionary"},
    {sdo_abort::kNotMappable, "object cannot be mapped to the PDO"},
    {sdo_abort::kMappingTooLong, "number and length of mapped objects would exceed the PDO length"},
    {sdo_abort::kIncompatible, "general parameter incompatibility"},
    {0x06040047, "general internal incompatibility in the device"},
    {sdo_abort::kHardware, "access failed due to a hardware error"},
    {sdo_abort::kTypeMismatch,
     "data type does not match, length of service parameter does not match"},
    {sdo_abort::kTooLong, "data type does not match, length of service parameter too high"},
    {sdo_abort::kTooShort, "data type does not match, length of service parameter too low"},
    {sdo_abort::kNoSubIndex, "sub-index does not exist"},
    {sdo_abort::kInvalidValue, "invalid value for parameter (value range exceeded)"},
    {sdo_abort::kValueTooHigh, "value of parameter written too high"},
    {sdo_abort::kValueTooLow, "value of parameter written too low"},
    {0x06090036, "maximum value is less than minimum value"},
    {sdo_abort::kGeneral, "general error"},
    {sdo_abort::kCannotTransfer, "data cannot be transferred or stored to the application"},
    {sdo_abort::kLocalControl, "data cannot be transferred because of local control"},
    {sdo_abort::kDeviceState, "data cannot be transferred because of the present device state"},
    {0x08000023, "object dictionary not present"},
}};

}  // namespace

const char* sdo_abort_message(std::uint32_t code) noexcept {
  return teleop::to_name(kSdoAbortMessages, code, "unknown abort code").data();  // a literal
}

SdoMessage decode_sdo(const CanFrame& frame) noexcept {
  SdoMessage msg{};
  if (frame.len != 8 || frame.rtr || frame.fd) {
    return msg;
  }
  const std::uint8_t cs = frame.data[0];
  (void)can_get_le(frame, 1, msg.index);
  msg.sub = frame.data[3];
  (void)can_get_le(frame, 4, msg.value);
  const unsigned ccs = cs >> 5U;
  const bool expedited = (cs & 0x02U) != 0;
  const bool size_indicated = (cs & 0x01U) != 0;
  const int size = size_indicated ? 4 - static_cast<int>((cs >> 2U) & 0x03U) : 0;
  auto truncate = [&msg](int n) {
    if (n > 0 && n < 4) {
      msg.value &= (1U << (8U * static_cast<unsigned>(n))) - 1U;
    }
  };
  switch (ccs) {
    case 1:  // initiate download request (client) — 0x2x
      msg.kind = expedited ? SdoMessage::Kind::kDownloadRequest : SdoMessage::Kind::kSegmented;
      msg.size = static_cast<std::uint8_t>(size);
      truncate(size);
      break;
    case 3:  // initiate download response (server) — 0x60
      msg.kind = SdoMessage::Kind::kDownloadReply;
      msg.value = 0;
      break;
    case 2:  // initiate upload: request 0x40 (client) or response 0x4x (server)
      if ((cs & 0x1FU) == 0) {
        msg.kind = SdoMessage::Kind::kUploadRequest;
        msg.value = 0;
      } else {
        msg.kind = expedited ? SdoMessage::Kind::kUploadReply : SdoMessage::Kind::kSegmented;
        msg.size = static_cast<std::uint8_t>(size);
        truncate(size);
      }
      break;
    case 4:  // abort 0x80
      msg.kind = SdoMessage::Kind::kAbort;
      break;
    case 0:  // segment transfers
    case 5:  // block upload
    case 6:  // block download
      msg.kind = SdoMessage::Kind::kSegmented;
      break;
    default:
      msg.kind = SdoMessage::Kind::kInvalid;
      break;
  }
  return msg;
}

CanFrame encode_sdo(std::uint32_t cob_id, const SdoMessage& msg) noexcept {
  CanFrame frame{};
  frame.id = cob_id;
  frame.len = 8;
  std::uint8_t cs = 0;
  std::uint32_t value = msg.value;
  switch (msg.kind) {
    case SdoMessage::Kind::kDownloadRequest:
      cs = msg.size >= 1 && msg.size <= 4 ? sdo_cs::download_request(msg.size) : 0x22;
      break;
    case SdoMessage::Kind::kDownloadReply:
      cs = sdo_cs::kDownloadReply;
      value = 0;
      break;
    case SdoMessage::Kind::kUploadRequest:
      cs = sdo_cs::kUploadRequest;
      value = 0;
      break;
    case SdoMessage::Kind::kUploadReply:
      cs = msg.size >= 1 && msg.size <= 4 ? sdo_cs::upload_reply(msg.size) : 0x42;
      break;
    case SdoMessage::Kind::kAbort:
      cs = sdo_cs::kAbort;
      break;
    case SdoMessage::Kind::kSegmented:
      cs = 0x00;
      break;
    case SdoMessage::Kind::kInvalid:
      cs = 0xE0;
      break;
  }
  if (msg.size >= 1 && msg.size < 4) {
    value &= (1U << (8U * msg.size)) - 1U;
  }
  frame.data[0] = cs;
  (void)can_put_le(frame, 1, msg.index);
  frame.data[3] = msg.sub;
  (void)can_put_le(frame, 4, value);
  return frame;
}

}  // namespace teleop::hal::canopen
