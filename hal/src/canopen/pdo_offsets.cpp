#include "teleop/hal/canopen/pdo_offsets.hpp"

#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/canopen/protocol.hpp"

namespace teleop::hal::canopen {

PdoField find_pdo_field(const PdoMapping& mapping, std::uint16_t index, std::uint8_t sub) noexcept {
  int bit = 0;
  for (const PdoEntry& e : mapping.view()) {
    if (e.index == index && e.sub == sub && !is_data_type_index(index)) {
      const bool whole = e.bits == 8 || e.bits == 16 || e.bits == 32;
      if (!whole || bit % 8 != 0 || bit / 8 + e.bits / 8 > kCanFdMaxLen) {
        return PdoField{};
      }
      return PdoField{static_cast<std::uint8_t>(bit / 8), static_cast<std::uint8_t>(e.bits / 8)};
    }
    bit += e.bits;
  }
  return PdoField{};
}

bool put_pdo_field(CanFrame& frame, PdoField field, std::uint32_t value) noexcept {
  switch (field.size) {
    case 1:
      return can_put_le(frame, field.offset, static_cast<std::uint8_t>(value));
    case 2:
      return can_put_le(frame, field.offset, static_cast<std::uint16_t>(value));
    case 4:
      return can_put_le(frame, field.offset, value);
    default:
      return false;
  }
}

bool get_pdo_field(const CanFrame& frame, PdoField field, std::uint32_t& out) noexcept {
  switch (field.size) {
    case 1: {
      std::uint8_t v = 0;
      if (!can_get_le(frame, field.offset, v)) {
        return false;
      }
      out = v;
      return true;
    }
    case 2: {
      std::uint16_t v = 0;
      if (!can_get_le(frame, field.offset, v)) {
        return false;
      }
      out = v;
      return true;
    }
    case 4:
      return can_get_le(frame, field.offset, out);
    default:
      return false;
  }
}

DrivePdoOffsets compute_drive_pdo_offsets(const DrivePdoLayout& layout) noexcept {
  DrivePdoOffsets o{};
  const PdoMapping& rpdo = layout.rpdo_cyclic.mapping;
  const PdoMapping& tpdo = layout.tpdo_cyclic.mapping;
  o.target = find_pdo_field(rpdo, od::kTargetPosition);
  o.actual = find_pdo_field(tpdo, od::kPositionActual);
  o.rpdo_len = static_cast<std::uint8_t>(rpdo.size_bytes());
  o.tpdo_len = static_cast<std::uint8_t>(tpdo.size_bytes());
  if (layout.control_status_cyclic) {
    o.control_cyclic = find_pdo_field(rpdo, od::kControlword);
    o.status_cyclic = find_pdo_field(tpdo, od::kStatusword);
  } else {
    o.control_event = find_pdo_field(layout.rpdo_event.mapping, od::kControlword);
    o.status_event = find_pdo_field(layout.tpdo_event.mapping, od::kStatusword);
    o.rpdo_event_len = static_cast<std::uint8_t>(layout.rpdo_event.mapping.size_bytes());
    o.tpdo_event_len = static_cast<std::uint8_t>(layout.tpdo_event.mapping.size_bytes());
  }
  return o;
}

}  // namespace teleop::hal::canopen
