#include "teleop/hal/sim/object_dictionary.hpp"

#include "teleop/hal/canopen/sdo.hpp"

namespace teleop::hal::sim {

namespace abort = hal::canopen::sdo_abort;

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
  entries_.push_back(e);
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

OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) noexcept {
  for (OdEntry& e : entries_) {
    if (e.index == index && e.sub == sub) {
      return &e;
    }
  }
  return nullptr;
}

const OdEntry* ObjectDictionary::find(std::uint16_t index, std::uint8_t sub) const noexcept {
  for (const OdEntry& e : entries_) {
    if (e.index == index && e.sub == sub) {
      return &e;
    }
  }
  return nullptr;
}

bool ObjectDictionary::has_index(std::uint16_t index) const noexcept {
  for (const OdEntry& e : entries_) {
    if (e.index == index) {
      return true;
    }
  }
  return false;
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
