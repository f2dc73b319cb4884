#include "teleop/daemon/app/bus_setup.hpp"

#include <utility>

namespace teleop::daemon {

BusSet::BusSet(const DaemonConfig& cfg, hal::Clock& clock) {
  const auto& sys = cfg.can.system;
  const auto& emu = cfg.can.emulation;
  opened_.reserve(sys.buses.size());
  emulated_.reserve(sys.buses.size());
  for (std::size_t i = 0; i < sys.buses.size(); ++i) {
    const hal::canopen::BusConfig& bus = sys.buses[i];
    if (cfg.can.bus_backends.at(i) == hal::CanBackend::kMemory) {
      std::vector<hal::sim::DriveParams> drives;
      if (emu.enabled) {
        drives = hal::sim::emulated_drives(sys, bus.name, emu.servo, cfg.slave.home);
      }
      std::unique_ptr<hal::sim::EmulatedBus> channel =
          hal::sim::make_emulated_bus(bus, std::move(drives), clock);
      emulated_.push_back(channel.get());
      opened_.push_back(std::move(channel));
    } else {
      emulated_.push_back(nullptr);
      opened_.push_back(hal::make_socketcan_channel(bus.interface, bus.fd));
    }
    channels_[bus.name] = opened_.back().get();
  }
}

hal::sim::EmulatedBus* BusSet::emulated(std::size_t index) const noexcept {
  return index < emulated_.size() ? emulated_[index] : nullptr;
}

hal::sim::EmulatedDrive* BusSet::emulated_drive(hal::canopen::NodeId node) const noexcept {
  for (hal::sim::EmulatedBus* bus : emulated_) {
    if (bus != nullptr) {
      if (hal::sim::EmulatedDrive* d = bus->drive(node)) {
        return d;
      }
    }
  }
  return nullptr;
}

}  // namespace teleop::daemon
