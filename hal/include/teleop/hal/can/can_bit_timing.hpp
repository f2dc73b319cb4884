#pragma once
// Bit-time arithmetic of CAN frames (ISO 11898-1:2015; docs/reference.md#can-frame-bit-counts),
// shared by the in-memory bus timing model and the CANopen bus-load budget. Everything is constexpr
// and exact (integer bits).
//
// Classical frame, 11-bit id (2.0A), n data bytes, 3-bit interframe space included:
//   SOF 1 + id 11 + RTR 1 + IDE 1 + r0 1 + DLC 4 + data 8n + CRC 15 + CRC delim 1 + ACK 2 + EOF 7
//   + IFS 3 = 47 + 8n bits. Stuff bits may occur in SOF..CRC (34 + 8n bits); the worst case is
//   one after the first 5 bits and then one every 4 bits: floor((34 + 8n - 1) / 4).
// Extended (29-bit, 2.0B) adds SRR 1 + id 18 + r1 1 = 20 bits to both: 67 + 8n, stuffable 54 + 8n.
//
// CAN FD (ISO 11898-1:2015) is split into the part sent at the nominal (arbitration) bit rate and
// the part sent at the data bit rate when BRS is set:
//   arbitration: SOF 1 + id 11 + RRS 1 + IDE 1 + FDF 1 + res 1 + BRS 1 = 17, CRC delim 1, ACK 1 +
//     ACK delim 1 + EOF 7 + IFS 3 = 30 bits (extended id: + 19 -> 49 bits)
//   data phase: ESI 1 + DLC 4 + data 8n + stuff count 4 + CRC 17 (n <= 16) or 21 (n > 16) + fixed
//     stuff bits (one before the stuff count, one after every 4 bits of stuff count + CRC: 6 or 7)
//     = 32 + 8n (n <= 16) or 37 + 8n (n > 16) bits.
//   The approximation "30 us + (32 + 8n) * 0.2 us" at 1/5 Mbit/s is this for n <= 16.
//   Dynamic stuffing applies to SOF..data (the fixed stuff bits are already counted); in the worst
//   case floor((L - 1) / 4) for the L dynamic bits, of which floor((17 - 1) / 4) = 4 fall in the
//   arbitration part (extended: 36 dynamic arbitration bits -> 8).
#include <cstdint>

#include "teleop/hal/can/can_frame.hpp"

namespace teleop::hal {

/// Which stuff-bit count a bit-time calculation assumes.
enum class CanStuffing : std::uint8_t {
  kNone,      ///< no timing at all (the in-memory bus delivers instantly)
  kNominal,   ///< no stuff bits (the usual "nominal" figure)
  kWorstCase  ///< the maximum number of stuff bits a frame of that length can carry
};

/// Worst-case dynamic stuff bits in a run of `stuffable_bits` stuffable bits.
[[nodiscard]] constexpr std::uint32_t can_worst_stuff_bits(std::uint32_t stuffable_bits) noexcept {
  return stuffable_bits == 0 ? 0 : (stuffable_bits - 1) / 4;
}

/// Bits on the wire of one classical CAN data frame with `len` data bytes (0..8), interframe space
/// included. `extended` selects the 29-bit format. kNone counts like kNominal.
[[nodiscard]] constexpr std::uint32_t can_frame_bits(std::uint32_t len, CanStuffing stuffing,
                                                     bool extended = false) noexcept {
  const std::uint32_t header = extended ? 67U : 47U;
  const std::uint32_t stuffable = (extended ? 54U : 34U) + 8U * len;
  const std::uint32_t bits = header + 8U * len;
  return stuffing == CanStuffing::kWorstCase ? bits + can_worst_stuff_bits(stuffable) : bits;
}

/// Bits of one CAN FD frame, split by the bit rate they are sent at.
struct CanFdFrameBits {
  std::uint32_t arbitration{0};  ///< bits at the nominal (arbitration) bit rate
  std::uint32_t data{0};         ///< bits at the data bit rate (when BRS is set)
  /// Total bits.
  [[nodiscard]] constexpr std::uint32_t total() const noexcept { return arbitration + data; }
};

/// Bits of one CAN FD data frame with `len` payload bytes (a valid FD length 0..64).
[[nodiscard]] constexpr CanFdFrameBits can_fd_frame_bits(std::uint32_t len, CanStuffing stuffing,
                                                         bool extended = false) noexcept {
  const std::uint32_t arb_dynamic = extended ? 36U : 17U;  // SOF .. BRS
  CanFdFrameBits bits{};
  bits.arbitration = arb_dynamic + 13U;  // + CRC delim, ACK, ACK delim, EOF, IFS
  bits.data = (len <= 16 ? 32U : 37U) + 8U * len;
  if (stuffing == CanStuffing::kWorstCase) {
    const std::uint32_t dynamic = arb_dynamic + 5U + 8U * len;  // SOF .. end of data
    const std::uint32_t total_stuff = can_worst_stuff_bits(dynamic);
    const std::uint32_t arb_stuff = can_worst_stuff_bits(arb_dynamic);
    bits.arbitration += arb_stuff;
    bits.data += total_stuff - arb_stuff;
  }
  return bits;
}

/// Time [ns] that `bits` bits take at `bitrate_bps` [bit/s], rounded up; 0 when bitrate is 0.
[[nodiscard]] constexpr std::int64_t can_bits_to_ns(std::uint64_t bits,
                                                    std::uint32_t bitrate_bps) noexcept {
  if (bitrate_bps == 0) {
    return 0;
  }
  constexpr std::uint64_t kNsPerSecond = 1'000'000'000;
  return static_cast<std::int64_t>((bits * kNsPerSecond + bitrate_bps - 1) / bitrate_bps);
}

/// Bus bit rates for timing calculations.
struct CanBitrates {
  std::uint32_t nominal_bps{0};  ///< arbitration / classical bit rate [bit/s]; 0 = no timing
  std::uint32_t data_bps{0};     ///< CAN FD data-phase bit rate [bit/s]; 0 = same as nominal
};

/// Time [ns] a frame occupies the bus: `len` bytes, classical or FD (with or without bit-rate
/// switch), at the given bit rates. Returns 0 when `stuffing` is kNone or no bit rate is set.
[[nodiscard]] constexpr std::int64_t can_frame_time_ns(std::uint32_t len, bool fd, bool brs,
                                                       bool extended, CanStuffing stuffing,
                                                       CanBitrates rates) noexcept {
  if (stuffing == CanStuffing::kNone || rates.nominal_bps == 0) {
    return 0;
  }
  if (!fd) {
    return can_bits_to_ns(can_frame_bits(len, stuffing, extended), rates.nominal_bps);
  }
  const CanFdFrameBits bits = can_fd_frame_bits(len, stuffing, extended);
  const std::uint32_t data_rate = (brs && rates.data_bps != 0) ? rates.data_bps : rates.nominal_bps;
  return can_bits_to_ns(bits.arbitration, rates.nominal_bps) + can_bits_to_ns(bits.data, data_rate);
}

/// Time [ns] `frame` occupies the bus (an RTR frame carries no data bits).
[[nodiscard]] constexpr std::int64_t can_frame_time_ns(const CanFrame& frame, CanStuffing stuffing,
                                                       CanBitrates rates) noexcept {
  return can_frame_time_ns(frame.rtr ? 0U : frame.len, frame.fd, frame.brs, frame.extended,
                           stuffing, rates);
}

}  // namespace teleop::hal
