#pragma once
// Frame helpers: DLC <-> length, frame validation, acceptance filters and little-endian payload
// packing (CANopen is little-endian). All constexpr, allocation-free, usable in the 1 kHz loop.
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <type_traits>

#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/can/can_frame.hpp"

namespace teleop::hal {

/// Largest 11-bit identifier.
inline constexpr std::uint32_t kCanMaxStdId = 0x7FFU;
/// Largest 29-bit identifier.
inline constexpr std::uint32_t kCanMaxExtId = 0x1FFFFFFFU;

/// Payload length [bytes] of a data length code (0..15): 0..8, then 12, 16, 20, 24, 32, 48, 64.
/// Classical frames (fd = false) saturate at 8 for DLC 9..15, as ISO 11898-1 specifies.
[[nodiscard]] constexpr std::uint8_t can_dlc_to_len(std::uint8_t dlc, bool fd) noexcept {
  constexpr std::uint8_t kFdLen[16] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 12, 16, 20, 24, 32, 48, 64};
  const std::uint8_t code = dlc & 0x0FU;
  if (!fd) {
    return code > 8 ? 8 : code;
  }
  return kFdLen[code];
}

/// Smallest DLC whose length holds `len` bytes (len 0..64; larger gives 15).
[[nodiscard]] constexpr std::uint8_t can_len_to_dlc(std::uint8_t len) noexcept {
  if (len <= 8) {
    return len;
  }
  if (len <= 24) {
    return static_cast<std::uint8_t>(8 + (len - 8 + 3) / 4);  // 12, 16, 20, 24 -> 9..12
  }
  if (len <= 32) {
    return 13;
  }
  return len <= 48 ? 14 : 15;
}

/// True when `len` is a length a CAN FD frame can carry exactly (0..8, 12, 16, 20, 24, 32, 48, 64).
[[nodiscard]] constexpr bool can_fd_len_valid(std::uint8_t len) noexcept {
  return len <= kCanFdMaxLen && can_dlc_to_len(can_len_to_dlc(len), true) == len;
}

/// Length a `len`-byte FD payload is padded to on the wire (the next valid FD length).
[[nodiscard]] constexpr std::uint8_t can_fd_padded_len(std::uint8_t len) noexcept {
  return can_dlc_to_len(can_len_to_dlc(len), true);
}

/// Why a frame is not valid.
enum class CanFrameFault : std::uint8_t {
  kNone,           ///< valid
  kIdRange,        ///< id above 0x7FF (standard) or 0x1FFFFFFF (extended)
  kLength,         ///< len above 8 (classical) or not an FD length (FD)
  kRtrOnFd,        ///< CAN FD has no remote frames
  kBrsOnClassical  ///< bit-rate switch on a classical frame
};

/// Checks a frame's id, length and flags.
[[nodiscard]] constexpr CanFrameFault can_frame_fault(const CanFrame& frame) noexcept {
  if (frame.id > (frame.extended ? kCanMaxExtId : kCanMaxStdId)) {
    return CanFrameFault::kIdRange;
  }
  if (frame.fd) {
    if (frame.rtr) {
      return CanFrameFault::kRtrOnFd;
    }
    return can_fd_len_valid(frame.len) ? CanFrameFault::kNone : CanFrameFault::kLength;
  }
  if (frame.brs) {
    return CanFrameFault::kBrsOnClassical;
  }
  return frame.len <= kCanMaxLen ? CanFrameFault::kNone : CanFrameFault::kLength;
}

/// True when the frame is valid (see can_frame_fault).
[[nodiscard]] constexpr bool can_frame_valid(const CanFrame& frame) noexcept {
  return can_frame_fault(frame) == CanFrameFault::kNone;
}

/// True when `frame` passes `filter`: a mask of 0 accepts every frame; otherwise the frame must
/// have the filter's id format (standard/extended) and (frame.id & mask) == (filter.id & mask).
/// This is exactly what SocketCanChannel programs into CAN_RAW_FILTER.
[[nodiscard]] constexpr bool can_filter_matches(const CanFilter& filter,
                                                const CanFrame& frame) noexcept {
  if (filter.mask == 0) {
    return true;
  }
  return frame.extended == filter.extended && (frame.id & filter.mask) == (filter.id & filter.mask);
}

/// Builds a data frame from an id and payload bytes (at most 64; FD when more than 8 are given or
/// `fd` is set). Bytes past 64 are ignored.
[[nodiscard]] constexpr CanFrame make_can_frame(std::uint32_t id,
                                                std::initializer_list<std::uint8_t> bytes,
                                                bool fd = false, bool extended = false) noexcept {
  CanFrame frame{};
  frame.id = id;
  frame.extended = extended;
  std::size_t n = 0;
  for (const std::uint8_t b : bytes) {
    if (n == kCanFdMaxLen) {
      break;
    }
    frame.data[n++] = b;
  }
  frame.len = static_cast<std::uint8_t>(n);
  frame.fd = fd || n > kCanMaxLen;
  return frame;
}

/// Writes `value` little-endian into frame.data at byte `offset`; false (nothing written) when it
/// would not fit in 64 bytes. Does not change frame.len.
template <typename T>
constexpr bool can_put_le(CanFrame& frame, std::size_t offset, T value) noexcept {
  static_assert(std::is_integral_v<T>, "can_put_le packs integers");
  if (offset + sizeof(T) > frame.data.size()) {
    return false;
  }
  using U = std::make_unsigned_t<T>;
  auto u = static_cast<U>(value);
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    frame.data[offset + i] = static_cast<std::uint8_t>(u & 0xFFU);
    if constexpr (sizeof(T) > 1) {
      u = static_cast<U>(u >> 8U);
    }
  }
  return true;
}

/// Reads a little-endian integer of type T from frame.data at byte `offset` into `out`; false (out
/// unchanged) when the bytes lie past frame.len.
template <typename T>
constexpr bool can_get_le(const CanFrame& frame, std::size_t offset, T& out) noexcept {
  static_assert(std::is_integral_v<T>, "can_get_le unpacks integers");
  if (offset + sizeof(T) > frame.len) {
    return false;
  }
  using U = std::make_unsigned_t<T>;
  U u = 0;
  for (std::size_t i = sizeof(T); i-- > 0;) {
    if constexpr (sizeof(T) > 1) {
      u = static_cast<U>(u << 8U);
    }
    u = static_cast<U>(u | frame.data[offset + i]);
  }
  out = static_cast<T>(u);
  return true;
}

}  // namespace teleop::hal
