#pragma once
// How a configured bus is reached (its backend, `can.buses[i].backend` in teleopd.yaml) and the
// factory of the kernel one. The in-process backend's factory is the emulator's
// (hal/sim/can_backend.hpp: an in-memory bus with the emulated drives on it); whoever opens the
// buses (the daemon's BusSet) picks the factory by the backend and sees a CanChannel either way.
#include <cstdint>
#include <memory>
#include <string>

#include "teleop/core/enum_names.hpp"
#include "teleop/hal/can/can_channel.hpp"

namespace teleop::hal {

/// How a bus is reached.
enum class CanBackend : std::uint8_t {
  kMemory,     ///< in-process in-memory bus, with emulated drives on it (embedded default, tests)
  kSocketCan,  ///< kernel SocketCAN interface (can0, vcan0)
};
/// YAML spellings of the backends (`can.buses[i].backend`), in the order messages list them.
inline constexpr teleop::EnumNames<CanBackend, 2> kCanBackendNames{{
    {CanBackend::kMemory, "memory"},
    {CanBackend::kSocketCan, "socketcan"},
}};

/// Opens the SocketCAN interface `interface` of a configured bus: CAN FD required when `fd`,
/// classical frames otherwise. Throws CanError naming the interface and the fix (an FD bus needs
/// an FD-capable interface; a missing or down interface).
[[nodiscard]] std::unique_ptr<CanChannel> make_socketcan_channel(const std::string& interface,
                                                                 bool fd);

}  // namespace teleop::hal
