#include "teleop/hal/sim/object_dictionary.hpp"

#include <algorithm>

#include "teleop/hal/canopen/sdo.hpp"

namespace teleop::hal::sim {

namespace abort = hal::canopen::sdo_abort;

namespace {

/// Hash key of an entry: index, then sub-index.
constexpr std::uint32_t key_of(std::uint16_t index, std::uint8_t sub) noexcept {
  return (static_cast<std::uint32_t>(index) << 8U) | sub;
}

/// Slot of `key` in a table of `mask` + 1 slots (Fibonacci hashing).
std::size_t slot_of(std::uint32_t key, std::size_t mask) noexcept {
  return static_cast<std::size_t>((key * 2654435769U) >> 16U) & mask;
}

}  // namespace

void ObjectDictionary::add(std::uint16_t index, std::uint8_t sub, std::uint8_t size, Access access,
                           std::uint32_t value, bool mappable, bool is_signed) {
  OdEntry e{};
  e.index = index;
  e.sub = sub;
  e.size = size;
  e.access = access;
  e.mappable = mappable;
  e.is_signed = is_signed;
  e.value = value;
  e.default_value = value;
  e.communication = index >= 0x1000 && index < 0x2000;
  // Hashed: find() is a probe or two (simulated runs look up several entries per PDO per cycle).
  if (position(index, sub) < entries_.size()) {
    return;  // added again: the first definition stays (as lookups always found it)
  }
  entries_.push_back(e);
  if (2 * entries_.size() > slots_.size()) {
    rebuild_slots();  // at most half full
  } else {
    insert_slot(entries_.size() - 1);
  }
}

ObjectDictionary::Callbacks* ObjectDictionary::callbacks(std::uint16_t index) {
  for (Callbacks& c : callbacks_) {
    if (c.index == index) {
      return &c;
    }
  }
  callbacks_.push_back(Callbacks{index, {}, {}});
  return &callbacks_.back();
}

const ObjectDictionary::Callbacks* ObjectDictionary::callbacks(std::uint16_t index) const noexcept {
  for (const Callbacks& c : callbacks_) {
    if (c.index == index) {
      return &c;
    }
  }
  return nullptr;
}

void ObjectDictionary::set_check(std::uint16_t index, OdWriteCheck check) {
  callbacks(index)->check = std::move(check);
}

void ObjectDictionary::set_hook(std::uint16_t index, OdWriteHook hook) {
  callbacks(index)->hook = std::move(hook);
}

void ObjectDictionary::rebuild_slots() {
  std::size_t size = 16;
  while (size < 2 * entries_.size()) {
    size *= 2;
  }
  slots_.assign(size, kNoSlot);
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    insert_slot(i);
  }
}

void ObjectDictionary::insert_slot(std::size_t i) noexcept {
  const std::size_t mask = slots_.size() - 1;
  std::size_t at = slot_of(key_of(entries_[i].index, entries_[i].sub), mask);
  while (slots_[at] != kNoSlot) {
    at = (at + 1) & mask;
  }
  slots_[at] = static_cast<std::uint32_t>(i);
}

std::size_t ObjectDictionary::position(std::uint16_t index, std::uint8_t sub) const noexcept {
  if (slots_.empty()) {
    return entries_.size();
  }
  // Open addressing, linear probing; the table is at most half full, so a miss ends soon.
  const std::uint32_t key = key_of(index, sub);
  const std::size_t mask = slots_.size() - 1;
  for (std::size_t at = slot_of(key, mask);; at = (at + 1) & mask) {
    const std::uint32_t i = slots_[at];
    if (i == kNoSlot) {
      return entries_.size();
    }
    if (key_of(entries_[i].index, entries_[i].sub) == key) {
      return i;
    }
  }
}

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) noexcept {
  const std::size_t i = position(index, sub);
  return i < entries_.size() ? &entries_[i] : nullptr;
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  const std::size_t i = position(index, sub);
  return i < entries_.size() ? &entries_[i] : nullptr;
}

bool ObjectDictionary::has_index(std::uint16_t index) const noexcept {
  // Only asked after a failed lookup (to choose the SDO abort code): a scan is enough.
  return std::any_of(entries_.begin(), entries_.end(),
                     [index](const OdEntry& e) { return e.index == index; });
}

std::uint32_t ObjectDictionary::sdo_read(std::uint16_t index, std::uint8_t sub,
                                         std::uint32_t& value, std::uint8_t& size) const noexcept {
  const OdEntry* e = find(index, sub);
  if (e == nullptr) {
    return has_index(index) ? abort::kNoSubIndex : abort::kNoObject;
  }
  if (e->access == Access::kWriteOnly) {
    return abort::kWriteOnly;
  }
  value = e->value;
  size = e->size;
  return 0;
}

std::uint32_t ObjectDictionary::sdo_write(std::uint16_t index, std::uint8_t sub,
                                          std::uint32_t value, std::uint8_t size) {
  OdEntry* e = find(index, sub);
  if (e == nullptr) {
    return has_index(index) ? abort::kNoSubIndex : abort::kNoObject;
  }
  if (e->access == Access::kReadOnly || e->access == Access::kConst) {
    return abort::kReadOnly;
  }
  if (size != 0 && size != e->size) {
    return size > e->size ? abort::kTooLong : abort::kTooShort;
  }
  if (e->size < 4) {
    value &= (1U << (8U * e->size)) - 1U;
  }
  const Callbacks* cb = callbacks(index);
  if (cb != nullptr && cb->check) {
    const std::uint32_t code = cb->check(*e, value);
    if (code != 0) {
      return code;
    }
  }
  e->value = value;
  if (cb != nullptr && cb->hook) {
    cb->hook(*e);
  }
  return 0;
}

void ObjectDictionary::set(std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                           bool run_hook) {
  OdEntry* e = find(index, sub);
  if (e == nullptr) {
    return;
  }
  if (e->size < 4) {
    value &= (1U << (8U * e->size)) - 1U;
  }
  e->value = value;
  if (run_hook) {
    const Callbacks* cb = callbacks(index);
    if (cb != nullptr && cb->hook) {
      cb->hook(*e);
    }
  }
}

std::uint32_t ObjectDictionary::get(std::uint16_t index, std::uint8_t sub) const noexcept {
  const OdEntry* e = find(index, sub);
  return e == nullptr ? 0U : e->value;
}

void ObjectDictionary::reset(bool communication_only) noexcept {
  for (OdEntry& e : entries_) {
    if (!communication_only || e.communication) {
      e.value = e.default_value;
    }
  }
}

}  // namespace teleop::hal::sim
