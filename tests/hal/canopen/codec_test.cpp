// Codecs checked against the byte layouts of CiA 301 (docs/reference.md, CiA 301 sections).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <span>

#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/canopen/emcy.hpp"
#include "teleop/hal/canopen/pdo.hpp"
#include "teleop/hal/canopen/sdo.hpp"

namespace co = teleop::hal::canopen;
using teleop::hal::CanFrame;

namespace {
CanFrame frame(std::uint32_t id, std::initializer_list<std::uint8_t> bytes) {
  CanFrame f{};
  f.id = id;
  f.len = static_cast<std::uint8_t>(bytes.size());
  std::size_t i = 0;
  for (auto b : bytes) {
    f.data[i++] = b;
  }
  return f;
}
}  // namespace

TEST(SdoCodec, ExpeditedDownloadCommandBytesPerSize) {
  EXPECT_EQ(co::sdo_cs::download_request(4), 0x23);
  EXPECT_EQ(co::sdo_cs::download_request(3), 0x27);
  EXPECT_EQ(co::sdo_cs::download_request(2), 0x2B);
  EXPECT_EQ(co::sdo_cs::download_request(1), 0x2F);
  EXPECT_EQ(co::sdo_cs::upload_reply(4), 0x43);
  EXPECT_EQ(co::sdo_cs::upload_reply(3), 0x47);
  EXPECT_EQ(co::sdo_cs::upload_reply(2), 0x4B);
  EXPECT_EQ(co::sdo_cs::upload_reply(1), 0x4F);
}

TEST(SdoCodec, EncodesDownloadOfTargetPositionLittleEndian) {
  co::SdoMessage m{};
  m.kind = co::SdoMessage::Kind::kDownloadRequest;
  m.index = 0x607A;
  m.sub = 0;
  m.size = 4;
  m.value = 0x12345678;
  const CanFrame f = co::encode_sdo(0x605, m);
  EXPECT_EQ(f.id, 0x605U);
  ASSERT_EQ(f.len, 8);
  const std::array<std::uint8_t, 8> expected{0x23, 0x7A, 0x60, 0x00, 0x78, 0x56, 0x34, 0x12};
  for (std::size_t i = 0; i < 8; ++i) {
    EXPECT_EQ(f.data[i], expected[i]) << i;
  }
}

TEST(SdoCodec, DecodesUploadReplyWithSizeAndTruncates) {
  // 0x4F: 1 byte indicated; bytes past the size must be ignored.
  const auto m = co::decode_sdo(frame(0x585, {0x4F, 0x61, 0x60, 0x00, 0x08, 0xAA, 0xBB, 0xCC}));
  EXPECT_EQ(m.kind, co::SdoMessage::Kind::kUploadReply);
  EXPECT_EQ(m.index, 0x6061);
  EXPECT_EQ(m.size, 1);
  EXPECT_EQ(m.value, 0x08U);
}

TEST(SdoCodec, DecodesAbortAndRequestKinds) {
  const auto a = co::decode_sdo(frame(0x585, {0x80, 0x00, 0x20, 0x01, 0x00, 0x00, 0x02, 0x06}));
  EXPECT_EQ(a.kind, co::SdoMessage::Kind::kAbort);
  EXPECT_EQ(a.value, 0x06020000U);
  EXPECT_EQ(a.sub, 1);
  EXPECT_EQ(co::decode_sdo(frame(0x605, {0x40, 0x41, 0x60, 0, 0, 0, 0, 0})).kind,
            co::SdoMessage::Kind::kUploadRequest);
  EXPECT_EQ(co::decode_sdo(frame(0x585, {0x60, 0x41, 0x60, 0, 0, 0, 0, 0})).kind,
            co::SdoMessage::Kind::kDownloadReply);
  // 0x41: segmented upload initiate; 0x21: segmented download initiate.
  EXPECT_EQ(co::decode_sdo(frame(0x585, {0x41, 0x08, 0x10, 0, 10, 0, 0, 0})).kind,
            co::SdoMessage::Kind::kSegmented);
  EXPECT_EQ(co::decode_sdo(frame(0x605, {0x21, 0x08, 0x10, 0, 10, 0, 0, 0})).kind,
            co::SdoMessage::Kind::kSegmented);
  EXPECT_EQ(co::decode_sdo(frame(0x585, {0xE0, 0, 0, 0, 0, 0, 0, 0})).kind,
            co::SdoMessage::Kind::kInvalid);
  EXPECT_EQ(co::decode_sdo(frame(0x585, {0x60, 0, 0})).kind, co::SdoMessage::Kind::kInvalid);
}

TEST(SdoCodec, AbortMessagesAreReadable) {
  EXPECT_STREQ(co::sdo_abort_message(0x06020000), "object does not exist in the object dictionary");
  EXPECT_STREQ(co::sdo_abort_message(0x06010002), "attempt to write a read-only object");
  EXPECT_STREQ(co::sdo_abort_message(0x06040041), "object cannot be mapped to the PDO");
  EXPECT_STREQ(co::sdo_abort_message(0x08000022),
               "data cannot be transferred because of the present device state");
  EXPECT_STREQ(co::sdo_abort_message(0x12345678), "unknown abort code");
}

TEST(EmcyCodec, DecodesCodeRegisterAndVendorBytes) {
  const auto m = co::decode_emcy(frame(0x083, {0x30, 0x81, 0x11, 1, 2, 3, 4, 5}));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->node, 3);
  EXPECT_EQ(m->code, 0x8130);
  EXPECT_EQ(m->error_register, 0x11);
  EXPECT_EQ(m->vendor, (std::array<std::uint8_t, 5>{1, 2, 3, 4, 5}));
  EXPECT_STREQ(co::emcy_code_name(m->code), "life guard or heartbeat error");
  EXPECT_FALSE(co::decode_emcy(frame(0x080, {})).has_value());  // SYNC is not an EMCY
  EXPECT_FALSE(co::decode_emcy(frame(0x183, {0, 0})).has_value());
  const auto round = co::decode_emcy(co::encode_emcy(*m));
  ASSERT_TRUE(round.has_value());
  EXPECT_EQ(round->code, m->code);
  EXPECT_EQ(round->vendor, m->vendor);
}

TEST(EmcyCodec, NamesStandardCodesAndClasses) {
  EXPECT_STREQ(co::emcy_code_name(0x8210), "PDO not processed due to length error");
  EXPECT_STREQ(co::emcy_code_name(0x8220), "PDO length exceeded");
  EXPECT_STREQ(co::emcy_code_name(0x8110), "CAN overrun (objects lost)");
  EXPECT_STREQ(co::emcy_code_name(0x8120), "CAN in error passive mode");
  EXPECT_STREQ(co::emcy_code_name(0x8140), "recovered from bus-off");
  EXPECT_STREQ(co::emcy_code_name(0x8250), "RPDO timeout");
  EXPECT_STREQ(co::emcy_code_name(0x8611), "following error");
  EXPECT_STREQ(co::emcy_code_name(0x2311), "current");  // class fallback
  EXPECT_STREQ(co::emcy_code_name(0x4201), "temperature");
  EXPECT_STREQ(co::emcy_code_name(0xFF42), "device specific");
}

TEST(PdoCodec, MappingEntryEncodingMatchesCia301) {
  EXPECT_EQ((co::PdoEntry{0x607A, 0, 32}.encoded()), 0x607A0020U);
  EXPECT_EQ((co::PdoEntry{0x6041, 0, 16}.encoded()), 0x60410010U);
  EXPECT_EQ(co::PdoEntry::decode(0x60600008U), (co::PdoEntry{0x6060, 0, 8}));
}

TEST(PdoCodec, PacksAndUnpacksAtBitOffsets) {
  std::array<std::uint8_t, 8> data{};
  co::pack_bits(data, 0, 32, 0xFFFFFF85U);  // -123
  co::pack_bits(data, 32, 16, 0x0637U);
  EXPECT_EQ(data[0], 0x85);
  EXPECT_EQ(data[3], 0xFF);
  EXPECT_EQ(data[4], 0x37);
  EXPECT_EQ(data[5], 0x06);
  EXPECT_EQ(co::sign_extend(co::unpack_bits(data, 0, 32), 32), -123);
  EXPECT_EQ(co::unpack_bits(data, 32, 16), 0x0637U);
  EXPECT_EQ(co::sign_extend(0xFF, 8), -1);
  EXPECT_EQ(co::sign_extend(0x7F, 8), 127);
}

// Every offset and width (aligned ones take the byte path, the others go bit by bit) against a
// bit-level reading of CiA 301's rule: bit i of a mapped value is bit (offset + i) of the frame,
// counted from bit 0 of byte 0; bits past the frame are not written and read as 0.
TEST(PdoCodec, PackAndUnpackMatchTheBitLevelRuleAtEveryOffsetAndWidth) {
  std::mt19937 rng(7);
  for (int offset = 0; offset <= 64; ++offset) {
    for (int bits = 1; bits <= 32; ++bits) {
      for (const std::size_t len : {std::size_t{8}, std::size_t{5}}) {
        const std::uint32_t value = rng();
        std::array<std::uint8_t, 8> before{};
        for (auto& b : before) {
          b = static_cast<std::uint8_t>(rng());
        }
        std::array<std::uint8_t, 8> data = before;
        co::pack_bits(std::span<std::uint8_t>(data.data(), len), offset, bits, value);
        std::array<std::uint8_t, 8> expected = before;
        std::uint32_t readable = 0;
        for (int i = 0; i < bits; ++i) {
          const auto byte = static_cast<std::size_t>((offset + i) / 8);
          if (byte >= len) {
            break;
          }
          const int bit = (offset + i) % 8;
          const bool set = ((value >> i) & 1U) != 0;
          expected[byte] = static_cast<std::uint8_t>(set ? expected[byte] | (1U << bit)
                                                         : expected[byte] & ~(1U << bit));
          readable |= (set ? 1U : 0U) << i;
        }
        ASSERT_EQ(data, expected) << "offset " << offset << " bits " << bits << " len " << len;
        ASSERT_EQ(co::unpack_bits(std::span<const std::uint8_t>(data.data(), len), offset, bits),
                  readable)
            << "offset " << offset << " bits " << bits << " len " << len;
      }
    }
  }
}

TEST(PdoLayout, DefaultCarriesOnlyPositionsCyclically) {
  const auto l = co::make_drive_pdo_layout(3, false, 1, 100);
  EXPECT_EQ(l.rpdo_cyclic.cob_id, 0x203U);
  EXPECT_EQ(l.rpdo_cyclic.mapping.size_bytes(), 4);
  EXPECT_EQ(l.rpdo_cyclic.mapping.entries[0].encoded(), 0x607A0020U);
  EXPECT_EQ(l.tpdo_cyclic.cob_id, 0x183U);
  EXPECT_EQ(l.tpdo_cyclic.mapping.entries[0].encoded(), 0x60640020U);
  EXPECT_EQ(l.tpdo_cyclic.transmission_type, 1);
  EXPECT_EQ(l.rpdo_event.cob_id, 0x303U);
  EXPECT_EQ(l.rpdo_event.transmission_type, 255);
  EXPECT_EQ(l.tpdo_event.mapping.entries[0].encoded(), 0x60410010U);
  const auto c = co::make_drive_pdo_layout(3, true, 2, 100);
  EXPECT_EQ(c.rpdo_cyclic.mapping.size_bytes(), 6);
  EXPECT_EQ(c.tpdo_cyclic.mapping.size_bytes(), 6);
  EXPECT_EQ(c.tpdo_cyclic.transmission_type, 2);
  EXPECT_NE(c.rpdo_event.cob_id & co::pdo_comm::kCobIdInvalid, 0U);
}

TEST(JointMapping, CountsPerUnitFromEncoderAndGear) {
  EXPECT_NEAR(co::counts_per_radian(131072.0, 100.0), 131072.0 * 100.0 / (2 * std::numbers::pi),
              1e-6);
  // 4096 counts/rev, gear 1, 5 mm lead screw: 819200 counts/m.
  EXPECT_NEAR(co::counts_per_metre(4096.0, 1.0, 0.005), 819200.0, 1e-6);
  EXPECT_EQ(co::counts_per_metre(4096.0, 1.0, 0.0), 0.0);
}

TEST(DriveConfigValidation, RejectsWithNamedField) {
  auto cfg = co::default_drive_system_config();
  EXPECT_TRUE(co::validate(cfg).empty());
  EXPECT_NO_THROW(co::require_valid(cfg));
  cfg.drives[2].bus = "bus7";
  auto issues = co::validate(cfg);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].field, "drives[2].bus");
  EXPECT_NE(issues[0].message.find("bus 'bus7'"), std::string::npos) << issues[0].message;
  try {
    co::require_valid(cfg);
    FAIL() << "expected DriveConfigError";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("drives[2].bus: drive 'j3' (joint 2): bus 'bus7'"),
              std::string::npos)
        << e.what();
  }
  cfg = co::default_drive_system_config();
  cfg.drives[4].node_id = cfg.drives[3].node_id;
  issues = co::validate(cfg);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].field, "drives[4].node_id");
  cfg = co::default_drive_system_config();
  cfg.drives[0].sign = 0;
  issues = co::validate(cfg);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].field, "drives[0].sign");
  cfg = co::default_drive_system_config();
  cfg.heartbeat_timeout_ms = 50;  // below the 100 ms producer time
  issues = co::validate(cfg);
  ASSERT_EQ(issues.size(), 1U);
  EXPECT_EQ(issues[0].field, "heartbeat_timeout_ms");
  // One pass reports every problem, not only the first.
  cfg.drives[1].counts_per_unit = 0.0;
  cfg.buses[1].bitrate_bps = 5000;
  issues = co::validate(cfg);
  ASSERT_EQ(issues.size(), 3U);
  EXPECT_EQ(issues[0].field, "buses[1].bitrate_bps");
  EXPECT_EQ(issues[1].field, "drives[1].counts_per_unit");
  EXPECT_EQ(issues[2].field, "heartbeat_timeout_ms");
}
