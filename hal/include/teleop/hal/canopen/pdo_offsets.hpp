#pragma once
// Where the objects of a PDO mapping sit in the frame: byte offsets and sizes computed once from
// the same PdoMapping the master writes to the drive (0x1600/0x1A00), so the cycle encodes and
// decodes by the mapping instead of fixed positions. Allocation-free, usable in the 1 kHz loop.
#include <cstdint>

#include "teleop/hal/can/can_frame.hpp"
#include "teleop/hal/canopen/pdo.hpp"

namespace teleop::hal::canopen {

/// One mapped object in a PDO payload.
struct PdoField {
  std::uint8_t offset{0};  ///< first byte in the payload [bytes]
  std::uint8_t size{0};    ///< length [bytes]: 1, 2 or 4; 0 = not mapped

  [[nodiscard]] constexpr bool mapped() const noexcept { return size != 0; }
  friend constexpr bool operator==(const PdoField&, const PdoField&) = default;
};

/// The field of object `index`/`sub` in `mapping` (its first entry with that object). Not mapped
/// (size 0) when the mapping does not hold it, or holds it off a byte boundary or with a length
/// other than 8, 16 or 32 bits.
[[nodiscard]] PdoField find_pdo_field(const PdoMapping& mapping, std::uint16_t index,
                                      std::uint8_t sub = 0) noexcept;

/// Writes `value` (its low field.size bytes, little-endian) at `field` of `frame`; false (nothing
/// written) when the field is not mapped or lies past 64 bytes. Does not change frame.len.
bool put_pdo_field(CanFrame& frame, PdoField field, std::uint32_t value) noexcept;

/// Reads `field` of `frame` (little-endian, zero-extended) into `out`; false (out unchanged) when
/// the field is not mapped or lies past frame.len.
bool get_pdo_field(const CanFrame& frame, PdoField field, std::uint32_t& out) noexcept;

/// The payload positions of the objects the drive layer writes and reads every cycle, computed
/// from a DrivePdoLayout (compute_drive_pdo_offsets) when the drive system is built.
struct DrivePdoOffsets {
  PdoField target;                 ///< 0x607A target position in the cyclic RPDO
  PdoField control_cyclic;         ///< 0x6040 controlword in the cyclic RPDO (cyclic control only)
  PdoField control_event;          ///< 0x6040 controlword in the event RPDO (event control only)
  PdoField actual;                 ///< 0x6064 position actual in the cyclic TPDO
  PdoField status_cyclic;          ///< 0x6041 statusword in the cyclic TPDO (cyclic status only)
  PdoField status_event;           ///< 0x6041 statusword in the event TPDO (event status only)
  std::uint8_t rpdo_len{0};        ///< cyclic RPDO payload length [bytes]
  std::uint8_t rpdo_event_len{0};  ///< event RPDO payload length [bytes]
  std::uint8_t tpdo_len{0};        ///< cyclic TPDO payload length [bytes]
  std::uint8_t tpdo_event_len{0};  ///< event TPDO payload length [bytes]
};

/// The offsets of `layout`'s mappings (fields a PDO does not map stay unmapped).
[[nodiscard]] DrivePdoOffsets compute_drive_pdo_offsets(const DrivePdoLayout& layout) noexcept;

}  // namespace teleop::hal::canopen
