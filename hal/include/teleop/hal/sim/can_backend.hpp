#pragma once
// The CAN backend of a configured bus: make_can_channel() opens the channel a bus is reached by,
// a SocketCanChannel on its kernel interface, or an EmulatedBus (an in-memory bus with emulated
// CiA 402 drives on it, run on the clock it is given). Its user sees a CanChannel either way and
// never steps an emulator.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/emulated_bus.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop::hal::sim {

/// How a bus is reached.
enum class CanBackend : std::uint8_t {
  kSocketCan,  ///< kernel SocketCAN interface (can0, vcan0)
  kEmulated,   ///< in-memory bus with emulated drives, in-process
};

/// One bus to open.
struct CanBusSpec {
  canopen::BusConfig bus;                      ///< interface (or in-memory name), bit rates, FD
  CanBackend backend{CanBackend::kSocketCan};  ///< how it is reached
  std::vector<DriveParams> drives;             ///< kEmulated: the drives emulated on it
};

/// A channel make_can_channel() opened.
struct OpenedCanChannel {
  std::unique_ptr<CanChannel> channel;  ///< the channel (an EmulatedBus owns its drives)
  EmulatedBus* emulated{nullptr};       ///< the same channel when emulated, else nullptr
};

/// Opens the channel of `spec`, timed by `clock` (which must outlive it). SocketCAN: throws
/// hal::CanError naming the interface and the fix (an FD bus needs an FD-capable interface).
[[nodiscard]] OpenedCanChannel make_can_channel(const CanBusSpec& spec, Clock& clock);

/// The emulated motor of every drive, in joint units.
struct EmulatedMotor {
  int delay_cycles{1};                ///< transport delay of the target [SYNC cycles]
  double lag_time_constant_s{0.002};  ///< first-order lag [s]
  double max_velocity_per_s{10.0};    ///< velocity limit [rad/s or m/s]
};

/// The drives of `system` wired to bus `bus_name`, emulated with `motor`, each standing at joint
/// position home[joint] [rad or m] at power-on (joints past home's end stand at count 0).
[[nodiscard]] std::vector<DriveParams> emulated_drives(const canopen::DriveSystemConfig& system,
                                                       const std::string& bus_name,
                                                       const EmulatedMotor& motor,
                                                       std::span<const double> home);

}  // namespace teleop::hal::sim
