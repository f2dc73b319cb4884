#include "teleop/hal/canopen/pdo.hpp"

#include <array>

#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

int PdoMapping::size_bytes() const noexcept {
  int bits = 0;
  for (const PdoEntry& e : view()) {
    bits += e.bits;
  }
  return (bits + 7) / 8;
}

bool PdoMapping::add(PdoEntry entry) noexcept {
  if (count >= kMaxPdoEntries) {
    return false;
  }
  entries[count++] = entry;
  return true;
}

namespace {

/// The entry is whole bytes at a byte boundary, inside a frame of `size` bytes (every mapping we
/// produce): pack_bits / unpack_bits then go a byte at a time, little endian.
bool whole_bytes(std::size_t size, int bit_offset, int bits) noexcept {
  return bit_offset >= 0 && bits > 0 && bits <= 32 && bit_offset % 8 == 0 && bits % 8 == 0 &&
         static_cast<std::size_t>((bit_offset + bits) / 8) <= size;
}

}  // namespace

void pack_bits(std::span<std::uint8_t> data, int bit_offset, int bits,
               std::uint32_t value) noexcept {
  // Anything but whole bytes goes bit by bit.
  if (whole_bytes(data.size(), bit_offset, bits)) {
    const auto first = static_cast<std::size_t>(bit_offset / 8);
    for (int b = 0; b < bits / 8; ++b) {
      data[first + static_cast<std::size_t>(b)] =
          static_cast<std::uint8_t>(value >> static_cast<unsigned>(8 * b));
    }
    return;
  }
  for (int i = 0; i < bits; ++i) {
    const int bit = bit_offset + i;
    const auto byte = static_cast<std::size_t>(bit / 8);
    if (byte >= data.size()) {
      return;
    }
    const auto mask = static_cast<std::uint8_t>(1U << static_cast<unsigned>(bit % 8));
    if (((value >> static_cast<unsigned>(i)) & 1U) != 0) {
      data[byte] = static_cast<std::uint8_t>(data[byte] | mask);
    } else {
      data[byte] = static_cast<std::uint8_t>(data[byte] & ~mask);
    }
  }
}

std::uint32_t unpack_bits(std::span<const std::uint8_t> data, int bit_offset, int bits) noexcept {
  std::uint32_t value = 0;
  if (whole_bytes(data.size(), bit_offset, bits)) {
    const auto first = static_cast<std::size_t>(bit_offset / 8);
    for (int b = 0; b < bits / 8; ++b) {
      value |= static_cast<std::uint32_t>(data[first + static_cast<std::size_t>(b)])
               << static_cast<unsigned>(8 * b);
    }
    return value;
  }
  for (int i = 0; i < bits && i < 32; ++i) {
    const int bit = bit_offset + i;
    const auto byte = static_cast<std::size_t>(bit / 8);
    if (byte >= data.size()) {
      break;
    }
    if (((data[byte] >> static_cast<unsigned>(bit % 8)) & 1U) != 0) {
      value |= 1U << static_cast<unsigned>(i);
    }
  }
  return value;
}

std::int32_t sign_extend(std::uint32_t value, int bits) noexcept {
  if (bits <= 0 || bits >= 32) {
    return static_cast<std::int32_t>(value);
  }
  const std::uint32_t sign = 1U << static_cast<unsigned>(bits - 1);
  const std::uint32_t mask = (1U << static_cast<unsigned>(bits)) - 1U;
  value &= mask;
  return static_cast<std::int32_t>((value ^ sign)) - static_cast<std::int32_t>(sign);
}

DrivePdoLayout make_drive_pdo_layout(std::uint8_t node, bool control_status_cyclic,
                                     int feedback_every_n_sync, std::uint16_t status_event_timer_ms,
                                     bool control_status_first) noexcept {
  const PdoEntry target{od::kTargetPosition, 0, 32};
  const PdoEntry control{od::kControlword, 0, 16};
  const PdoEntry actual{od::kPositionActual, 0, 32};
  const PdoEntry status{od::kStatusword, 0, 16};
  DrivePdoLayout layout{};
  layout.control_status_cyclic = control_status_cyclic;
  layout.rpdo_cyclic.cob_id = cob::rpdo(1, node);
  layout.rpdo_cyclic.transmission_type = 1;
  const bool first = control_status_cyclic && control_status_first;
  if (first) {
    layout.rpdo_cyclic.mapping.add(control);
  }
  layout.rpdo_cyclic.mapping.add(target);
  layout.tpdo_cyclic.cob_id = cob::tpdo(1, node);
  layout.tpdo_cyclic.transmission_type = static_cast<std::uint8_t>(
      feedback_every_n_sync < 1 ? 1 : (feedback_every_n_sync > 240 ? 240 : feedback_every_n_sync));
  if (first) {
    layout.tpdo_cyclic.mapping.add(status);
  }
  layout.tpdo_cyclic.mapping.add(actual);
  layout.rpdo_event.cob_id = cob::rpdo(2, node);
  layout.tpdo_event.cob_id = cob::tpdo(2, node);
  if (control_status_cyclic) {
    if (!first) {
      layout.rpdo_cyclic.mapping.add(control);
      layout.tpdo_cyclic.mapping.add(status);
    }
    layout.rpdo_event.cob_id |= pdo_comm::kCobIdInvalid;
    layout.tpdo_event.cob_id |= pdo_comm::kCobIdInvalid;
  } else {
    layout.rpdo_event.transmission_type = pdo_comm::kEventProfile;
    layout.rpdo_event.mapping.add(control);
    layout.tpdo_event.transmission_type = pdo_comm::kEventProfile;
    layout.tpdo_event.event_timer_ms = status_event_timer_ms;
    layout.tpdo_event.mapping.add(status);
  }
  return layout;
}

std::uint8_t can_fd_length(int bytes) noexcept {
  constexpr std::array<std::uint8_t, 8> kFdLengths{8, 12, 16, 20, 24, 32, 48, 64};
  if (bytes <= 8) {
    return static_cast<std::uint8_t>(bytes < 0 ? 0 : bytes);
  }
  for (const std::uint8_t len : kFdLengths) {
    if (bytes <= len) {
      return len;
    }
  }
  return 64;
}

void make_shared_fd_rpdo(DrivePdoLayout& layout, std::uint32_t shared_cob_id, int slot,
                         int drives) noexcept {
  const PdoEntry target{od::kTargetPosition, 0, 32};
  const PdoEntry dummy{od::kDummyUnsigned32, 0, 32};
  PdoMapping mapping{};
  const int slots = can_fd_length(4 * drives) / 4;
  for (int i = 0; i < slots; ++i) {
    (void)mapping.add(i == slot ? target : dummy);
  }
  layout.rpdo_cyclic.cob_id = shared_cob_id;
  layout.rpdo_cyclic.mapping = mapping;
}

}  // namespace teleop::hal::canopen
