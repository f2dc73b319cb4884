#include "teleop/daemon/app/bus_setup.hpp"

namespace teleop::daemon {

BusSet::BusSet(const DaemonConfig& cfg, hal::Clock& clock) {
  const auto& sys = cfg.can.system;
  const auto& emu = cfg.can.emulation;
  hal::sim::EmulatedMotor motor;
  motor.delay_cycles = emu.delay_cycles;
  motor.lag_time_constant_s = emu.lag_time_constant_s;
  motor.max_velocity_per_s = emu.max_velocity_rad_s;
  opened_.reserve(sys.buses.size());
  for (std::size_t i = 0; i < sys.buses.size(); ++i) {
    hal::sim::CanBusSpec spec;
    spec.bus = sys.buses[i];
    if (cfg.can.bus_backends.at(i) == BusBackend::kMemory) {
      spec.backend = hal::sim::CanBackend::kEmulated;
      if (emu.enabled) {
        spec.drives = hal::sim::emulated_drives(sys, spec.bus.name, motor, cfg.slave.home_rad);
      }
    }
    opened_.push_back(hal::sim::make_can_channel(spec, clock));
    channels_[spec.bus.name] = opened_.back().channel.get();
  }
}

hal::sim::EmulatedBus* BusSet::emulated(std::size_t index) const noexcept {
  return index < opened_.size() ? opened_[index].emulated : nullptr;
}

hal::sim::EmulatedDrive* BusSet::emulated_drive(hal::canopen::NodeId node) const noexcept {
  for (const auto& o : opened_) {
    if (o.emulated != nullptr) {
      if (hal::sim::EmulatedDrive* d = o.emulated->drive(node)) {
        return d;
      }
    }
  }
  return nullptr;
}

}  // namespace teleop::daemon
