#pragma once
// The emulated CAN backend (hal::CanBackend::kMemory, hal/can/can_backend.hpp): a configured bus
// opened as an EmulatedBus, an in-memory bus with emulated CiA 402 drives on it, run on the clock
// it is given. Its user sees a CanChannel and never steps an emulator. The kernel backend's
// factory is make_socketcan_channel() of the CAN library.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "teleop/control/servo_plant.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/emulated_bus.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop::hal::sim {

/// Opens bus `bus` in memory (named by its interface, with its bit rates and FD) with `drives`
/// emulated on it, timed by `clock` (which must outlive it).
[[nodiscard]] std::unique_ptr<EmulatedBus> make_emulated_bus(const canopen::BusConfig& bus,
                                                             std::vector<DriveParams> drives,
                                                             Clock& clock);

/// The drives of `system` wired to bus `bus_name`, each with the servo model `servo` (its
/// counts_per_unit replaced by the drive's own) and standing at joint position home[joint]
/// [rad or m] at power-on (joints past home's end stand at count 0).
[[nodiscard]] std::vector<DriveParams> emulated_drives(const canopen::DriveSystemConfig& system,
                                                       const std::string& bus_name,
                                                       const control::ServoPlantParams& servo,
                                                       std::span<const double> home);

}  // namespace teleop::hal::sim
