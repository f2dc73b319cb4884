// Bit-time arithmetic against docs/reference.md#can-frame-bit-counts and against an independent
// bit-level frame encoder (real CRC-15 and real bit stuffing).
#include "teleop/hal/can/can_bit_timing.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <random>
#include <vector>

namespace teleop::hal {
namespace {

// ---- an independent oracle: encode a classical frame bit by bit ----
std::vector<int> frame_bits_before_crc_delim(std::uint32_t id, bool extended,
                                             const std::vector<std::uint8_t>& data) {
  std::vector<int> bits;
  auto put = [&bits](std::uint32_t value, int n) {
    for (int i = n - 1; i >= 0; --i) {
      bits.push_back(static_cast<int>((value >> static_cast<unsigned>(i)) & 1U));
    }
  };
  put(0, 1);  // SOF
  if (extended) {
    put(id >> 18U, 11);
    put(1, 1);  // SRR
    put(1, 1);  // IDE
    put(id & 0x3FFFFU, 18);
    put(0, 1);  // RTR
    put(0, 1);  // r1
    put(0, 1);  // r0
  } else {
    put(id, 11);
    put(0, 1);  // RTR
    put(0, 1);  // IDE
    put(0, 1);  // r0
  }
  put(static_cast<std::uint32_t>(data.size()), 4);
  for (const std::uint8_t b : data) {
    put(b, 8);
  }
  // CRC-15/CAN, polynomial 0x4599, over SOF .. data.
  std::uint32_t crc = 0;
  for (const int b : bits) {
    const std::uint32_t next = static_cast<std::uint32_t>(b) ^ ((crc >> 14U) & 1U);
    crc = (crc << 1U) & 0x7FFFU;
    if (next != 0) {
      crc ^= 0x4599U;
    }
  }
  put(crc, 15);
  return bits;
}

int count_stuff_bits(const std::vector<int>& bits) {
  int stuff = 0;
  int run = 0;
  int last = -1;
  for (const int b : bits) {
    if (b == last) {
      ++run;
    } else {
      last = b;
      run = 1;
    }
    if (run == 5) {  // a complementary stuff bit follows and starts a new run
      ++stuff;
      last = 1 - b;
      run = 1;
    }
  }
  return stuff;
}

TEST(CanBitTiming, ReferenceTable) {
  // The table of docs/reference.md#can-frame-bit-counts.
  EXPECT_EQ(can_frame_bits(0, CanStuffing::kNominal), 47U);
  EXPECT_EQ(can_frame_bits(4, CanStuffing::kNominal), 79U);
  EXPECT_EQ(can_frame_bits(6, CanStuffing::kNominal), 95U);
  EXPECT_EQ(can_frame_bits(8, CanStuffing::kNominal), 111U);
  EXPECT_EQ(can_frame_bits(0, CanStuffing::kWorstCase), 55U);
  EXPECT_EQ(can_frame_bits(4, CanStuffing::kWorstCase), 95U);
  EXPECT_EQ(can_frame_bits(6, CanStuffing::kWorstCase), 115U);
  EXPECT_EQ(can_frame_bits(8, CanStuffing::kWorstCase), 135U);
  static_assert(can_frame_bits(8, CanStuffing::kWorstCase) == 135U);
}

TEST(CanBitTiming, ReferenceBusLoadBudget) {
  // 1 SYNC (0 B) + 6 RPDO + 6 TPDO per 1 ms cycle at 1 Mbit/s (1000 bit times).
  auto load_permille = [](std::uint32_t pdo_len, CanStuffing s) {
    return (can_frame_bits(0, s) + 12U * can_frame_bits(pdo_len, s)) * 1000U / 1000U;
  };
  EXPECT_EQ(load_permille(4, CanStuffing::kNominal), 995U);     // 99.5 %
  EXPECT_EQ(load_permille(4, CanStuffing::kWorstCase), 1195U);  // 119.5 %
  EXPECT_EQ(load_permille(6, CanStuffing::kNominal), 1187U);    // 118.7 % ("119 %")
  EXPECT_EQ(load_permille(6, CanStuffing::kWorstCase), 1435U);  // 143.5 %
}

TEST(CanBitTiming, NominalLengthMatchesBitLevelEncoder) {
  // Encoded length (SOF..CRC) + CRC delim 1 + ACK 2 + EOF 7 + IFS 3 must equal the nominal count.
  for (std::uint32_t n = 0; n <= 8; ++n) {
    const std::vector<std::uint8_t> data(n, 0xA5);
    EXPECT_EQ(frame_bits_before_crc_delim(0x123, false, data).size() + 13U,
              can_frame_bits(n, CanStuffing::kNominal))
        << "n=" << n;
    EXPECT_EQ(frame_bits_before_crc_delim(0x1234567, true, data).size() + 13U,
              can_frame_bits(n, CanStuffing::kNominal, true))
        << "extended n=" << n;
  }
}

TEST(CanBitTiming, WorstCaseBoundsRealStuffing) {
  // Real stuffing of random frames (and all-zero ones) never exceeds the worst-case count.
  std::mt19937 rng(42);
  for (std::uint32_t n = 0; n <= 8; ++n) {
    const std::uint32_t bound_std =
        can_frame_bits(n, CanStuffing::kWorstCase) - can_frame_bits(n, CanStuffing::kNominal);
    const std::uint32_t bound_ext = can_frame_bits(n, CanStuffing::kWorstCase, true) -
                                    can_frame_bits(n, CanStuffing::kNominal, true);
    for (int trial = 0; trial < 3000; ++trial) {
      std::vector<std::uint8_t> data(n);
      for (auto& b : data) {
        b = static_cast<std::uint8_t>(trial % 3 == 0 ? 0 : rng() & 0xFFU);
      }
      const std::uint32_t id = trial % 3 == 0 ? 0 : static_cast<std::uint32_t>(rng() & 0x7FFU);
      EXPECT_LE(static_cast<std::uint32_t>(
                    count_stuff_bits(frame_bits_before_crc_delim(id, false, data))),
                bound_std);
      const auto eid = static_cast<std::uint32_t>(rng() & 0x1FFFFFFFU);
      EXPECT_LE(static_cast<std::uint32_t>(
                    count_stuff_bits(frame_bits_before_crc_delim(eid, true, data))),
                bound_ext);
    }
  }
}

TEST(CanBitTiming, WorstCasePatternReachesTheBound) {
  // The worst pattern for L stuffable bits, 00000 1111 0000 1111 ..., makes the real stuffer insert
  // one bit after the first 5 and then after every 4: exactly can_worst_stuff_bits(L).
  for (std::uint32_t len = 1; len <= 120; ++len) {
    std::vector<int> bits;
    int value = 0;
    int run = 0;
    for (std::uint32_t i = 0; i < len; ++i) {
      bits.push_back(value);
      ++run;
      if (run == (bits.size() <= 5 ? 5 : 4)) {
        value = 1 - value;  // the stuff bit is 1 - value; the next run repeats it
        run = 0;
      }
    }
    EXPECT_EQ(static_cast<std::uint32_t>(count_stuff_bits(bits)), can_worst_stuff_bits(len))
        << "L=" << len;
  }
}

TEST(CanBitTiming, FdFrameBits) {
  // 8 bytes: arbitration 30, data 32 + 64 = 96 (CRC-17); 48 bytes: data 37 + 384 = 421 (CRC-21).
  EXPECT_EQ(can_fd_frame_bits(8, CanStuffing::kNominal).arbitration, 30U);
  EXPECT_EQ(can_fd_frame_bits(8, CanStuffing::kNominal).data, 96U);
  EXPECT_EQ(can_fd_frame_bits(16, CanStuffing::kNominal).data, 160U);
  EXPECT_EQ(can_fd_frame_bits(20, CanStuffing::kNominal).data, 197U);
  EXPECT_EQ(can_fd_frame_bits(48, CanStuffing::kNominal).data, 421U);
  EXPECT_EQ(can_fd_frame_bits(8, CanStuffing::kNominal, true).arbitration, 49U);
  // Worst case: dynamic stuffing over SOF..data = 22 + 8n bits -> floor((21 + 8n) / 4); 4 of them
  // in the 17 arbitration bits.
  const CanFdFrameBits w = can_fd_frame_bits(8, CanStuffing::kWorstCase);
  EXPECT_EQ(w.arbitration, 34U);
  EXPECT_EQ(w.total(), 30U + 96U + (21U + 64U) / 4U);
}

TEST(CanBitTiming, FrameTimes) {
  const CanBitrates one_mbit{1'000'000, 0};
  EXPECT_EQ(can_frame_time_ns(8, false, false, false, CanStuffing::kNominal, one_mbit), 111'000);
  EXPECT_EQ(can_frame_time_ns(8, false, false, false, CanStuffing::kWorstCase, one_mbit), 135'000);
  EXPECT_EQ(can_frame_time_ns(8, false, false, false, CanStuffing::kNominal, {500'000, 0}),
            222'000);
  EXPECT_EQ(can_frame_time_ns(8, false, false, false, CanStuffing::kNone, one_mbit), 0);
  // CAN FD 1/5 Mbit/s: ~30 us + (32 + 8n) * 0.2 us for n <= 16
  // (docs/reference.md#can-frame-bit-counts).
  const CanBitrates fd_rates{1'000'000, 5'000'000};
  EXPECT_EQ(can_frame_time_ns(6, true, true, false, CanStuffing::kNominal, fd_rates),
            30'000 + (32 + 48) * 200);
  // Without BRS everything runs at the nominal rate.
  EXPECT_EQ(can_frame_time_ns(6, true, false, false, CanStuffing::kNominal, fd_rates),
            (30 + 32 + 48) * 1000);
  // docs/reference.md#can-bus-load: one 48-byte FD command frame + six 6-byte FD TPDOs + a
  // classical SYNC ~ 44 %.
  const std::int64_t cycle =
      can_frame_time_ns(48, true, true, false, CanStuffing::kNominal, fd_rates) +
      6 * can_frame_time_ns(6, true, true, false, CanStuffing::kNominal, fd_rates) +
      can_frame_time_ns(0, false, false, false, CanStuffing::kNominal, one_mbit);
  EXPECT_NEAR(static_cast<double>(cycle) / 1e6, 0.44, 0.005);
  // The CanFrame overload: an RTR frame carries no data bits whatever its len.
  CanFrame rtr{};
  rtr.id = 0x701;
  rtr.rtr = true;
  rtr.len = 8;
  EXPECT_EQ(can_frame_time_ns(rtr, CanStuffing::kNominal, one_mbit), 47'000);
  CanFrame ext{};
  ext.id = 0x18FF0001;
  ext.extended = true;
  ext.len = 8;
  EXPECT_EQ(can_frame_time_ns(ext, CanStuffing::kNominal, one_mbit), 131'000);  // 67 + 64 bits
  // Non-integer ns per bit rounds up: 3 bits at 800 kbit/s = 3.75 us.
  EXPECT_EQ(can_bits_to_ns(3, 800'000), 3750);
  EXPECT_EQ(can_bits_to_ns(1, 3'000'000), 334);
}

}  // namespace
}  // namespace teleop::hal
