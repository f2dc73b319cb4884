#include "teleop/hal/sim/can_backend.hpp"

#include <cstddef>

#include "teleop/hal/can/socketcan_channel.hpp"

namespace teleop::hal::sim {

OpenedCanChannel make_can_channel(const CanBusSpec& spec, Clock& clock) {
  OpenedCanChannel out;
  if (spec.backend == CanBackend::kEmulated) {
    EmulatedBusConfig ec;
    ec.name = spec.bus.interface;
    ec.bitrates.nominal_bps = spec.bus.bitrate_bps;
    ec.bitrates.data_bps = spec.bus.fd_data_bitrate_bps;
    ec.fd = spec.bus.fd;
    ec.drives = spec.drives;
    auto bus = std::make_unique<EmulatedBus>(ec, clock);
    out.emulated = bus.get();
    out.channel = std::move(bus);
    return out;
  }
  SocketCanConfig sc;
  sc.interface = spec.bus.interface;
  sc.fd = spec.bus.fd ? CanFdMode::kRequired : CanFdMode::kOff;  // fails naming the fix
  out.channel = std::make_unique<SocketCanChannel>(sc);
  return out;
}

std::vector<DriveParams> emulated_drives(const canopen::DriveSystemConfig& system,
                                         const std::string& bus_name, const EmulatedMotor& motor,
                                         std::span<const double> home) {
  std::vector<DriveParams> out;
  for (const canopen::DriveConfig& d : system.drives) {
    if (d.bus != bus_name) {
      continue;
    }
    const auto joint = static_cast<std::size_t>(d.joint);
    DriveParams p;
    p.node = d.node_id;
    p.motor.delay_cycles = motor.delay_cycles;
    p.motor.lag_time_constant_s = motor.lag_time_constant_s;
    p.motor.max_velocity_counts_s = motor.max_velocity_per_s * d.counts_per_unit;
    p.motor.initial_position = joint < home.size() ? canopen::joint_to_counts(d, home[joint]) : 0;
    out.push_back(p);
  }
  return out;
}

}  // namespace teleop::hal::sim
