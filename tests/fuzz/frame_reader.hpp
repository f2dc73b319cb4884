#pragma once
// Turns fuzz bytes into CAN frames and small values (little-endian, zero once the input ends), so
// every input, however short, is a valid sequence.
#include <cstddef>
#include <cstdint>
#include <span>

#include "teleop/hal/can/can_frame.hpp"

namespace teleop::fuzz {

/// Reads values from the front of a fuzz input.
class ByteReader {
 public:
  /// Reads from `data` (not owned).
  explicit ByteReader(std::span<const std::uint8_t> data) : data_(data) {}
  /// True while unread bytes remain.
  [[nodiscard]] bool more() const { return at_ < data_.size(); }
  /// Next byte (0 past the end).
  std::uint8_t u8() { return at_ < data_.size() ? data_[at_++] : 0; }
  /// Next 16-bit value.
  std::uint16_t u16() { return static_cast<std::uint16_t>(u8() | (u8() << 8U)); }
  /// Next 32-bit value.
  std::uint32_t u32() {
    const std::uint32_t lo = u16();
    return lo | (static_cast<std::uint32_t>(u16()) << 16U);
  }

  /// One frame: a flags byte (bit 0 extended, 1 rtr, 2 fd, 3 brs, 4-7 free for the caller,
  /// returned in `extra`), the id (2 bytes standard, 4 extended), a length byte (mod 65 for FD,
  /// mod 9 classical) and that many data bytes.
  hal::CanFrame frame(std::uint8_t& extra) {
    hal::CanFrame f{};
    const std::uint8_t flags = u8();
    extra = static_cast<std::uint8_t>(flags >> 4U);
    f.extended = (flags & 0x01U) != 0;
    f.rtr = (flags & 0x02U) != 0;
    f.fd = (flags & 0x04U) != 0;
    f.brs = (flags & 0x08U) != 0;
    f.id = f.extended ? (u32() & 0x1FFFFFFFU) : (u16() & 0x7FFU);
    f.len = static_cast<std::uint8_t>(u8() % (f.fd ? 65U : 9U));
    for (std::size_t i = 0; i < f.len; ++i) {
      f.data[i] = u8();
    }
    return f;
  }

 private:
  std::span<const std::uint8_t> data_;
  std::size_t at_{0};
};

}  // namespace teleop::fuzz
