#pragma once
// Object dictionary of one emulated drive: typed entries with access rights, SDO read/write with
// the CiA 301 abort codes (unknown object / sub-index, read-only, write-only, wrong size, value
// range, not mappable).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

namespace teleop::hal::sim {

/// Access right of an entry.
enum class Access : std::uint8_t {
  kReadOnly,   ///< ro: SDO write aborts 0x06010002
  kWriteOnly,  ///< wo: SDO read aborts 0x06010001
  kReadWrite,  ///< rw
  kConst,      ///< const: like ro
};

/// One object dictionary entry (scalar, at most 32 bit).
struct OdEntry {
  std::uint16_t index{0};             ///< object index
  std::uint8_t sub{0};                ///< sub-index
  std::uint8_t size{4};               ///< size [bytes] (1, 2 or 4)
  Access access{Access::kReadWrite};  ///< access right
  bool mappable{false};               ///< may be mapped into a PDO
  bool is_signed{false};              ///< signed type (range check)
  std::uint32_t value{0};             ///< current value (zero-extended)
  std::uint32_t default_value{0};     ///< value after reset
  bool communication{false};          ///< 0x1000-0x1FFF: restored by NMT reset communication
};

/// Validator called before an SDO write: returns 0 to accept or an abort code.
using OdWriteCheck = std::function<std::uint32_t(const OdEntry& entry, std::uint32_t value)>;
/// Called after an entry changed through SDO or PDO.
using OdWriteHook = std::function<void(const OdEntry& entry)>;

/// The dictionary.
class ObjectDictionary {
 public:
  /// Adds an entry (value = default).
  void add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, Access access,
           std::uint32_t value, bool mappable = false, bool is_signed = false);
  /// Installs a write validator for every sub-index of `index`.
  void set_check(std::uint16_t index, OdWriteCheck check);
  /// Installs a hook called after every write to `index`.
  void set_hook(std::uint16_t index, OdWriteHook hook);

  /// The entry, or nullptr.
  [[nodiscard]] OdEntry* find(std::uint16_t index, std::uint8_t sub) noexcept;
  /// The entry, or nullptr.
  [[nodiscard]] const OdEntry* find(std::uint16_t index, std::uint8_t sub) const noexcept;
  /// True when any sub-index of `index` exists.
  [[nodiscard]] bool has_index(std::uint16_t index) const noexcept;

  /// SDO read: 0 and value/size, or an abort code.
  std::uint32_t sdo_read(std::uint16_t index, std::uint8_t sub, std::uint32_t& value,
                         std::uint8_t& size) const noexcept;
  /// SDO write of `size` bytes (0 = size not indicated): 0 or an abort code. Runs check and hook.
  std::uint32_t sdo_write(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                          std::uint8_t size);
  /// Internal write (PDO data or the device itself): no access check; runs the hook when
  /// `run_hook`.
  void set(std::uint16_t index, std::uint8_t sub, std::uint32_t value, bool run_hook = false);
  /// Internal read (0 when missing).
  [[nodiscard]] std::uint32_t get(std::uint16_t index, std::uint8_t sub) const noexcept;
  /// Restores defaults (communication entries only, or all).
  void reset(bool communication_only) noexcept;

 private:
  struct Callbacks {
    std::uint16_t index{0};
    OdWriteCheck check;
    OdWriteHook hook;
  };
  static constexpr std::uint32_t kNoSlot = 0xFFFFFFFFU;
  void rebuild_slots();
  /// Puts entries_[i] into the table (which has a free slot).
  void insert_slot(std::size_t i) noexcept;
  /// Position of the entry in entries_, entries_.size() when missing.
  [[nodiscard]] std::size_t position(std::uint16_t index, std::uint8_t sub) const noexcept;
  Callbacks* callbacks(std::uint16_t index);
  const Callbacks* callbacks(std::uint16_t index) const noexcept;

  std::vector<OdEntry> entries_;      ///< in the order added
  std::vector<std::uint32_t> slots_;  ///< hash table of positions in entries_ (kNoSlot: empty)
  std::vector<Callbacks> callbacks_;
};

}  // namespace teleop::hal::sim
