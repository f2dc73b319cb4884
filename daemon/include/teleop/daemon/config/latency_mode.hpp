#pragma once
// Where the servo latency the controller compensates comes from (config and status).
#include <cstdint>

#include "teleop/core/enum_names.hpp"

namespace teleop::daemon {

/// Where the latency the controller compensates comes from (`mapping.latency_compensation.mode`).
enum class LatencyMode : std::uint8_t {
  kOff,         ///< no compensation
  kConfigured,  ///< latency_ms as configured
  kIdentified,  ///< identified online from commanded vs measured joints (latency_ms until then)
};
/// YAML spellings of the latency modes.
inline constexpr teleop::EnumNames<LatencyMode, 3> kLatencyModeNames{{
    {LatencyMode::kOff, "off"},
    {LatencyMode::kConfigured, "configured"},
    {LatencyMode::kIdentified, "identified"},
}};

}  // namespace teleop::daemon
