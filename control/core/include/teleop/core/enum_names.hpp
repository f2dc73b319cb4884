#pragma once
// One table of {value, name} per enum that has text names (YAML values, status fields): the parser,
// the printers and the messages' "allowed:" lists all read the same table, so a spelling is written
// once. Used by control, hal and daemon.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace teleop {

/// One spelling of an enum value.
template <typename E>
struct EnumName {
  E value;                ///< the value
  std::string_view name;  ///< its spelling in files and status output
};

/// The names of enum `E`, in the order they are listed in messages; `N` entries.
template <typename E, std::size_t N>
using EnumNames = std::array<EnumName<E>, N>;

/// The value spelled `name`, empty when no entry has that spelling (case-sensitive).
template <typename E, std::size_t N>
[[nodiscard]] constexpr std::optional<E> from_name(const EnumNames<E, N>& names,
                                                   std::string_view name) noexcept {
  for (const EnumName<E>& entry : names) {
    if (entry.name == name) {
      return entry.value;
    }
  }
  return std::nullopt;
}

/// The first spelling of `value`, `fallback` when the table has none.
template <typename E, std::size_t N>
[[nodiscard]] constexpr std::string_view to_name(const EnumNames<E, N>& names, E value,
                                                 std::string_view fallback = "unknown") noexcept {
  for (const EnumName<E>& entry : names) {
    if (entry.value == value) {
      return entry.name;
    }
  }
  return fallback;
}

/// The spellings joined by ", " (for "allowed: ..." in messages).
template <typename E, std::size_t N>
[[nodiscard]] std::string joined_names(const EnumNames<E, N>& names) {
  std::string out;
  for (const EnumName<E>& entry : names) {
    out += out.empty() ? "" : ", ";
    out += entry.name;
  }
  return out;
}

}  // namespace teleop
