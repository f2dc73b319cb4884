#pragma once
// A CAN or CAN FD frame as the project passes it around (independent of <linux/can.h>).
#include <array>
#include <cstdint>

#include "teleop/hal/core/clock.hpp"

namespace teleop::hal {

/// Largest payload of a classical CAN frame [bytes].
inline constexpr std::uint8_t kCanMaxLen = 8;
/// Largest payload of a CAN FD frame [bytes].
inline constexpr std::uint8_t kCanFdMaxLen = 64;

/// One CAN (2.0A/B) or CAN FD data frame.
struct CanFrame {
  std::uint32_t id{0};   ///< identifier, 11 bit (or 29 bit when extended), no flag bits
  bool extended{false};  ///< 29-bit identifier
  bool rtr{false};       ///< remote transmission request (classical only)
  bool fd{false};        ///< CAN FD frame
  bool brs{false};       ///< FD bit-rate switch
  std::uint8_t len{0};   ///< payload length [bytes]: 0..8, or an FD length 0..64
  std::array<std::uint8_t, kCanFdMaxLen> data{};  ///< payload; bytes past len are zero
  TimeNs timestamp_ns{0};  ///< receive time [ns], CLOCK_MONOTONIC base (0 when not received)
};

}  // namespace teleop::hal
