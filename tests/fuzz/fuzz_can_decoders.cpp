// Fuzz target: the stateless CAN/CANopen decoders on arbitrary frames: SDO (decode_sdo /
// encode_sdo), EMCY (decode_emcy / encode_emcy, code names), heartbeat states (nmt_state_name),
// SocketCAN error frames (decode_can_error_frame), PDO bit packing and mapping entries.
// Invariants: decoding a frame and encoding the result gives the same message (EMCY also the same
// bytes); decoded fields stay within their protocol ranges; names are never null or empty.
#include <linux/can.h>
#include <linux/can/error.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <string>

#include "frame_reader.hpp"
#include "fuzz_check.hpp"
#include "teleop/hal/can/can_error_frame.hpp"
#include "teleop/hal/canopen/emcy.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/canopen/sdo.hpp"

namespace {

namespace th = teleop::hal;
namespace co = teleop::hal::canopen;

bool named(const char* s) {
  return s != nullptr && s[0] != '\0';
}

void check_sdo(const th::CanFrame& f) {
  const co::SdoMessage m = co::decode_sdo(f);
  using Kind = co::SdoMessage::Kind;
  if (f.len != 8 || f.rtr || f.fd) {
    FUZZ_CHECK(m.kind == Kind::kInvalid, "only 8-byte classical data frames are SDOs");
    return;
  }
  FUZZ_CHECK(m.index == (f.data[1] | (f.data[2] << 8U)) && m.sub == f.data[3],
             "index and sub-index are bytes 1-3");
  FUZZ_CHECK(m.size <= 4, "expedited size 0..4");
  if (m.size >= 1 && m.size < 4) {
    FUZZ_CHECK(m.value < (1U << (8U * m.size)), "value fits the indicated size");
  }
  if (m.kind == Kind::kDownloadReply || m.kind == Kind::kUploadRequest) {
    FUZZ_CHECK(m.value == 0 && m.size == 0, "requests/replies without data carry none");
  }
  if (m.kind == Kind::kAbort) {
    FUZZ_CHECK(named(co::sdo_abort_message(m.value)), "every abort code has a text");
  }
  if (m.kind == Kind::kInvalid || m.kind == Kind::kSegmented) {
    return;
  }
  const th::CanFrame re = co::encode_sdo(f.id, m);
  FUZZ_CHECK(re.id == f.id && re.len == 8, "encode keeps the COB-ID, 8 bytes");
  const co::SdoMessage back = co::decode_sdo(re);
  FUZZ_CHECK(
      back.kind == m.kind && back.index == m.index && back.sub == m.sub && back.size == m.size &&
          back.value == m.value,
      "SDO decode(encode(decode(frame))) == decode(frame), cs 0x" + std::to_string(f.data[0]));
}

void check_emcy(const th::CanFrame& f) {
  const auto m = co::decode_emcy(f);
  const bool is_emcy = !f.extended && !f.rtr && (f.id & co::cob::kFunctionMask) == co::cob::kEmcy &&
                       (f.id & co::cob::kNodeMask) != 0;
  FUZZ_CHECK(m.has_value() == is_emcy, "EMCY exactly for COB-IDs 0x081..0x0FF");
  if (!m) {
    return;
  }
  FUZZ_CHECK(m->node >= 1 && m->node <= co::kMaxNodeId, "EMCY node 1..127");
  FUZZ_CHECK(named(co::emcy_code_name(m->code)), "every EMCY code has a name");
  const th::CanFrame re = co::encode_emcy(*m);
  FUZZ_CHECK(re.id == f.id && re.len == 8, "EMCY encode keeps the COB-ID, 8 bytes");
  for (std::size_t i = 0; i < 8; ++i) {
    const std::uint8_t expected = i < f.len ? f.data[i] : 0;
    FUZZ_CHECK(re.data[i] == expected, "EMCY round trip keeps byte " + std::to_string(i));
  }
  const auto back = co::decode_emcy(re);
  FUZZ_CHECK(back && back->node == m->node && back->code == m->code &&
                 back->error_register == m->error_register && back->vendor == m->vendor,
             "EMCY decode(encode(msg)) == msg");
}

void check_error_frame(const th::CanFrame& f, std::uint8_t extra) {
  std::array<std::uint8_t, 8> data{};
  std::memcpy(data.data(), f.data.data(), data.size());
  const auto previous = static_cast<th::BusState>(extra % 4U);
  const std::uint32_t can_id = f.id;
  const th::CanErrorFrameInfo info =
      th::decode_can_error_frame(can_id | CAN_ERR_FLAG, data, previous);
  FUZZ_CHECK(static_cast<unsigned>(info.state) <= static_cast<unsigned>(th::BusState::kBusOff),
             "a known bus state");
  FUZZ_CHECK((info.flags & ~0x1FFU) == 0, "only known error flags");
  const std::uint32_t klass = can_id & CAN_ERR_MASK;
  if ((klass & CAN_ERR_BUSOFF) != 0) {
    FUZZ_CHECK(info.state == th::BusState::kBusOff && (info.flags & th::kCanErrBusOff) != 0,
               "CAN_ERR_BUSOFF gives bus-off");
  }
  if ((klass & CAN_ERR_CNT) != 0) {
    FUZZ_CHECK(info.has_counters && info.tx_errors == data[6] && info.rx_errors == data[7],
               "CAN_ERR_CNT carries the counters in bytes 6, 7");
  } else {
    FUZZ_CHECK(!info.has_counters, "no counters without CAN_ERR_CNT");
  }
  if ((klass & (CAN_ERR_CRTL | CAN_ERR_RESTARTED | CAN_ERR_BUSOFF | CAN_ERR_CNT)) == 0) {
    FUZZ_CHECK(info.state == previous, "a frame without state information keeps the state");
  }
  const th::CanErrorFrameInfo again = th::decode_can_error_frame(can_id, data, previous);
  FUZZ_CHECK(again.flags == info.flags && again.state == info.state,
             "CAN_ERR_FLAG in the id does not change the decoding");
}

void check_pdo(teleop::fuzz::ByteReader& in) {
  std::array<std::uint8_t, th::kCanFdMaxLen> buf{};
  const int offset = in.u16() % 600;
  const int bits = 1 + in.u8() % 32;
  const std::uint32_t value = in.u32();
  co::pack_bits(buf, offset, bits, value);
  const std::uint32_t mask = bits == 32 ? 0xFFFFFFFFU : (1U << static_cast<unsigned>(bits)) - 1U;
  const std::uint32_t got = co::unpack_bits(buf, offset, bits);
  if (offset + bits <= 8 * static_cast<int>(buf.size())) {
    FUZZ_CHECK(got == (value & mask), "unpack_bits(pack_bits(v)) == v");
  }
  const std::int32_t s = co::sign_extend(got, bits);
  if (bits < 32) {
    FUZZ_CHECK(s >= -(1LL << (bits - 1)) && s < (1LL << (bits - 1)), "sign_extend range");
    FUZZ_CHECK((static_cast<std::uint32_t>(s) & mask) == got, "sign_extend keeps the low bits");
  }
  const std::uint32_t encoded = in.u32();
  FUZZ_CHECK(co::PdoEntry::decode(encoded).encoded() == encoded, "mapping entry round trip");
  const int bytes = static_cast<int>(in.u8()) - 64;
  const std::uint8_t fd_len = co::can_fd_length(bytes);
  if (bytes >= 0 && bytes <= 64) {
    FUZZ_CHECK(fd_len >= bytes, "the FD length holds the bytes");
  }
  FUZZ_CHECK(fd_len <= 64, "an FD length is at most 64");
}

}  // namespace

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  teleop::fuzz::ByteReader in({data, size});
  for (int n = 0; n < 64 && in.more(); ++n) {
    std::uint8_t extra = 0;
    const th::CanFrame f = in.frame(extra);
    check_sdo(f);
    check_emcy(f);
    FUZZ_CHECK(named(co::nmt_state_name(static_cast<co::NmtState>(f.len > 0 ? f.data[0] : 0xFF))),
               "every heartbeat byte has a state name");
    check_error_frame(f, extra);
    check_pdo(in);
  }
  return 0;
}
