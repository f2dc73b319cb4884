#include "teleop/hal/sim/can_backend.hpp"

#include <cstddef>
#include <utility>

namespace teleop::hal::sim {

std::unique_ptr<EmulatedBus> make_emulated_bus(const canopen::BusConfig& bus,
                                               std::vector<DriveParams> drives, Clock& clock) {
  EmulatedBusConfig config;
  config.name = bus.interface;
  config.bitrates.nominal_bps = bus.bitrate_bps;
  config.bitrates.data_bps = bus.fd_data_bitrate_bps;
  config.fd = bus.fd;
  config.drives = std::move(drives);
  return std::make_unique<EmulatedBus>(config, clock);
}

std::vector<DriveParams> emulated_drives(const canopen::DriveSystemConfig& system,
                                         const std::string& bus_name,
                                         const control::ServoPlantParams& servo,
                                         std::span<const double> home) {
  std::vector<DriveParams> out;
  for (const canopen::DriveConfig& d : system.drives) {
    if (d.bus != bus_name) {
      continue;
    }
    const auto joint = static_cast<std::size_t>(d.joint);
    DriveParams p;
    p.node = d.node_id;
    p.motor.servo = servo;
    p.motor.servo.counts_per_unit = d.counts_per_unit;  // the drive's encoder
    p.motor.initial_position = joint < home.size() ? canopen::joint_to_counts(d, home[joint]) : 0;
    out.push_back(p);
  }
  return out;
}

}  // namespace teleop::hal::sim
