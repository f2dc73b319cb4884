// Frame helpers: DLC table (ISO 11898-1), validation, filters, little-endian packing.
#include "teleop/hal/can/can_codec.hpp"

#include <gtest/gtest.h>

#include <cstdint>

namespace teleop::hal {
namespace {

TEST(CanCodec, DlcTable) {
  const std::uint8_t fd_len[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  for (std::uint8_t dlc = 0; dlc < 16; ++dlc) {
    EXPECT_EQ(can_dlc_to_len(dlc, true), fd_len[dlc]);
    EXPECT_EQ(can_dlc_to_len(dlc, false), dlc > 8 ? 8 : dlc);
    EXPECT_EQ(can_len_to_dlc(fd_len[dlc]), dlc);
  }
  EXPECT_EQ(can_len_to_dlc(9), 9);
  EXPECT_EQ(can_len_to_dlc(13), 10);
  EXPECT_EQ(can_len_to_dlc(33), 14);
  EXPECT_EQ(can_len_to_dlc(49), 15);
  EXPECT_EQ(can_fd_padded_len(9), 12);
  EXPECT_EQ(can_fd_padded_len(25), 32);
  EXPECT_EQ(can_fd_padded_len(64), 64);
  int valid = 0;
  for (int len = 0; len <= 70; ++len) {
    valid += can_fd_len_valid(static_cast<std::uint8_t>(len)) ? 1 : 0;
  }
  EXPECT_EQ(valid, 16);
  EXPECT_FALSE(can_fd_len_valid(65));
}

TEST(CanCodec, Validation) {
  CanFrame f = make_can_frame(0x7FF, {1, 2, 3});
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kNone);
  f.id = 0x800;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kIdRange);
  f.extended = true;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kNone);
  f.id = 0x20000000;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kIdRange);
  f = make_can_frame(0x100, {});
  f.len = 9;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kLength);
  f.fd = true;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kLength);
  f.len = 12;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kNone);
  f.rtr = true;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kRtrOnFd);
  f = make_can_frame(0x100, {1});
  f.brs = true;
  EXPECT_EQ(can_frame_fault(f), CanFrameFault::kBrsOnClassical);
}

TEST(CanCodec, MakeFrame) {
  const CanFrame f = make_can_frame(0x181, {0x11, 0x22});
  EXPECT_EQ(f.id, 0x181U);
  EXPECT_EQ(f.len, 2);
  EXPECT_FALSE(f.fd);
  EXPECT_EQ(f.data[0], 0x11);
  EXPECT_EQ(f.data[1], 0x22);
  EXPECT_EQ(f.data[2], 0);
  const CanFrame g = make_can_frame(0x200, {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12});
  EXPECT_TRUE(g.fd);
  EXPECT_EQ(g.len, 12);
}

TEST(CanCodec, Filters) {
  const CanFilter tpdo1{0x180, 0x780, false};  // 0x180..0x1FF
  EXPECT_TRUE(can_filter_matches(tpdo1, make_can_frame(0x181, {})));
  EXPECT_TRUE(can_filter_matches(tpdo1, make_can_frame(0x1FF, {})));
  EXPECT_FALSE(can_filter_matches(tpdo1, make_can_frame(0x200, {})));
  EXPECT_FALSE(can_filter_matches(tpdo1, make_can_frame(0x17F, {})));
  // The id format must match unless the mask is 0.
  EXPECT_FALSE(can_filter_matches(tpdo1, make_can_frame(0x181, {}, false, true)));
  const CanFilter all{0, 0, false};
  EXPECT_TRUE(can_filter_matches(all, make_can_frame(0x181, {}, false, true)));
  const CanFilter ext{0x18FF0000, 0x1FFF0000, true};
  EXPECT_TRUE(can_filter_matches(ext, make_can_frame(0x18FF1234, {}, false, true)));
  EXPECT_FALSE(can_filter_matches(ext, make_can_frame(0x18FE1234, {}, false, true)));
}

TEST(CanCodec, LittleEndian) {
  CanFrame f{};
  // A CANopen PDO mapping entry: 0x607A0020 -> 20 00 7A 60 on the wire.
  ASSERT_TRUE(can_put_le<std::uint32_t>(f, 4, 0x607A0020U));
  EXPECT_EQ(f.data[4], 0x20);
  EXPECT_EQ(f.data[5], 0x00);
  EXPECT_EQ(f.data[6], 0x7A);
  EXPECT_EQ(f.data[7], 0x60);
  ASSERT_TRUE(can_put_le<std::int16_t>(f, 0, -2));
  EXPECT_EQ(f.data[0], 0xFE);
  EXPECT_EQ(f.data[1], 0xFF);
  ASSERT_TRUE(can_put_le<std::uint8_t>(f, 2, 0xAB));
  f.len = 8;
  std::uint32_t u = 0;
  ASSERT_TRUE(can_get_le(f, 4, u));
  EXPECT_EQ(u, 0x607A0020U);
  std::int16_t s = 0;
  ASSERT_TRUE(can_get_le(f, 0, s));
  EXPECT_EQ(s, -2);
  std::int32_t neg = 0;
  ASSERT_TRUE(can_put_le<std::int32_t>(f, 0, -123456789));
  ASSERT_TRUE(can_get_le(f, 0, neg));
  EXPECT_EQ(neg, -123456789);
  // Reading past len or writing past 64 bytes fails and changes nothing.
  std::uint32_t untouched = 7;
  EXPECT_FALSE(can_get_le(f, 5, untouched));
  EXPECT_EQ(untouched, 7U);
  EXPECT_FALSE(can_put_le<std::uint64_t>(f, 60, 1));
  EXPECT_TRUE(can_put_le<std::uint64_t>(f, 56, 0x0102030405060708ULL));
  EXPECT_EQ(f.data[63], 0x01);
}

}  // namespace
}  // namespace teleop::hal
