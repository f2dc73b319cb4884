#pragma once
// PDO mapping (CiA 301): mapping entries, packing/unpacking values by a mapping, and the default
// layout of this master (docs/reference.md#cia-301-pdo-communication-and-mapping, #can-bus-load).
#include <array>
#include <cstdint>
#include <span>

#include "teleop/hal/can/can_frame.hpp"

namespace teleop::hal::canopen {

/// One mapped object: index, sub-index and length [bits] (8, 16 or 32).
struct PdoEntry {
  std::uint16_t index{0};  ///< object index
  std::uint8_t sub{0};     ///< sub-index
  std::uint8_t bits{0};    ///< length [bits]

  /// The 32-bit mapping value `(index<<16)|(sub<<8)|bits`, e.g. 0x607A0020.
  [[nodiscard]] constexpr std::uint32_t encoded() const noexcept {
    return (static_cast<std::uint32_t>(index) << 16U) | (static_cast<std::uint32_t>(sub) << 8U) |
           bits;
  }
  /// Decodes a 32-bit mapping value.
  static constexpr PdoEntry decode(std::uint32_t value) noexcept {
    return PdoEntry{static_cast<std::uint16_t>(value >> 16U),
                    static_cast<std::uint8_t>((value >> 8U) & 0xFFU),
                    static_cast<std::uint8_t>(value & 0xFFU)};
  }
  friend constexpr bool operator==(const PdoEntry&, const PdoEntry&) = default;
};

/// Largest number of entries in one mapping (CiA 301 allows 64; classical CAN needs at most 8,
/// a 64-byte CAN FD PDO of 32-bit values 16).
inline constexpr int kMaxPdoEntries = 16;

/// Length [bits] of a dummy mapping entry (CiA 301: a data type index 0x0002..0x0007 mapped as an
/// object: INTEGER8/16/32, UNSIGNED8/16/32), 0 for any other index.
[[nodiscard]] constexpr int dummy_mapping_bits(std::uint16_t index) noexcept {
  constexpr std::array<int, 8> kBits{0, 0, 8, 16, 32, 8, 16, 32};
  return index < kBits.size() ? kBits[index] : 0;
}

/// True for indices below 0x0008: data types, which a mapping can only hold as dummy entries.
[[nodiscard]] constexpr bool is_data_type_index(std::uint16_t index) noexcept {
  return index < 0x0008;
}

/// A PDO mapping: up to kMaxPdoEntries entries.
struct PdoMapping {
  std::array<PdoEntry, kMaxPdoEntries> entries{};  ///< mapped objects, in frame order
  std::uint8_t count{0};                           ///< number of valid entries

  /// Total length [bytes] (bits rounded up).
  [[nodiscard]] int size_bytes() const noexcept;
  /// Appends an entry (false when full).
  bool add(PdoEntry entry) noexcept;
  /// The entries in use.
  [[nodiscard]] std::span<const PdoEntry> view() const noexcept { return {entries.data(), count}; }
};

/// Writes `value` (little-endian, `bits` wide) at bit offset `bit_offset` of `data`.
void pack_bits(std::span<std::uint8_t> data, int bit_offset, int bits,
               std::uint32_t value) noexcept;
/// Reads `bits` (<= 32) at bit offset `bit_offset` of `data`, zero-extended.
std::uint32_t unpack_bits(std::span<const std::uint8_t> data, int bit_offset, int bits) noexcept;
/// Sign-extends a `bits`-wide value.
std::int32_t sign_extend(std::uint32_t value, int bits) noexcept;

/// Communication + mapping of one PDO as the master configures it.
struct PdoConfig {
  std::uint32_t cob_id{0};              ///< COB-ID (without the invalid bit)
  std::uint8_t transmission_type{1};    ///< 1..240 = every n-th SYNC, 254/255 = event-driven
  std::uint16_t inhibit_time_100us{0};  ///< inhibit time [100 µs] (TPDO)
  std::uint16_t event_timer_ms{0};      ///< event timer [ms] (0 = off)
  PdoMapping mapping{};                 ///< mapped objects
};

/// The PDO layout of one drive: what the master maps and where the values sit.
struct DrivePdoLayout {
  PdoConfig rpdo_cyclic{};            ///< RPDO1: target position (+ controlword when cyclic)
  PdoConfig rpdo_event{};             ///< RPDO2: controlword, event-driven (unused when cyclic)
  PdoConfig tpdo_cyclic{};            ///< TPDO1: position actual (+ statusword when cyclic)
  PdoConfig tpdo_event{};             ///< TPDO2: statusword, event-driven (unused when cyclic)
  bool control_status_cyclic{false};  ///< controlword/statusword inside the cyclic PDOs
};

/// The layout this master uses for `node`.
/// - default (`control_status_cyclic` false): RPDO1 = 0x607A (4 B, sync type 1), RPDO2 = 0x6040
///   (2 B, event 255), TPDO1 = 0x6064 (4 B, sync type `feedback_every_n_sync`), TPDO2 = 0x6041
///   (2 B, event 255 on change, plus the event timer `status_event_timer_ms`).
/// - cyclic control/status: RPDO1 = 0x607A + 0x6040 (6 B), TPDO1 = 0x6064 + 0x6041 (6 B); PDO2s
/// off. With `control_status_first` the order is 0x6040 + 0x607A and 0x6041 + 0x6064.
DrivePdoLayout make_drive_pdo_layout(std::uint8_t node, bool control_status_cyclic,
                                     int feedback_every_n_sync, std::uint16_t status_event_timer_ms,
                                     bool control_status_first = false) noexcept;

/// Smallest CAN FD payload length (0..8, 12, 16, 20, 24, 32, 48, 64) that holds `bytes` [bytes].
std::uint8_t can_fd_length(int bytes) noexcept;

/// Turns `layout`'s cyclic RPDO into this drive's view of a CAN FD RPDO shared by the `drives`
/// drives of one bus (CAN FD mode): COB-ID `shared_cob_id`, one 32-bit slot per drive in bus
/// order, the drive's own target position at `slot` and dummy UNSIGNED32 entries elsewhere, padded
/// with dummies to the FD frame length. Every drive then consumes the same frame and reads its
/// own 4 bytes (CiA 301 dummy mapping). Needs controlword/statusword event-driven.
void make_shared_fd_rpdo(DrivePdoLayout& layout, std::uint32_t shared_cob_id, int slot,
                         int drives) noexcept;

}  // namespace teleop::hal::canopen
