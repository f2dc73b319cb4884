#include "teleop/daemon/bus_setup.hpp"

#include <cmath>
#include <stdexcept>

#include "teleop/hal/socketcan_channel.hpp"

namespace teleop::daemon {

BusSet::BusSet(const DaemonConfig& cfg, hal::Clock& clock) : cfg_(cfg), clock_(clock) {
  const auto& buses = cfg.can.system.buses;
  memory_buses_.resize(buses.size());
  emulator_endpoints_.resize(buses.size(), nullptr);
  for (std::size_t i = 0; i < buses.size(); ++i) {
    const auto& b = buses[i];
    if (cfg.can.bus_backends.at(i) == BusBackend::kMemory) {
      hal::InMemoryBusConfig bc;
      bc.bitrates.nominal_bps = b.bitrate_bps;
      auto bus = std::make_unique<hal::InMemoryBus>(clock, bc);
      hal::InMemoryEndpointConfig master_end;
      master_end.name = b.interface;
      hal::InMemoryEndpointConfig emulator_end;
      emulator_end.name = b.interface + "-drives";
      channels_[b.name] = &bus->add_endpoint(master_end);
      emulator_endpoints_[i] = &bus->add_endpoint(emulator_end);
      memory_buses_[i] = std::move(bus);
    } else {
      hal::SocketCanConfig sc;
      sc.interface = b.interface;
      auto ch = std::make_unique<hal::SocketCanChannel>(sc);
      channels_[b.name] = ch.get();
      owned_channels_.push_back(std::move(ch));
    }
  }
}

BusSet::~BusSet() {
  stop_emulation();
}

hal::InMemoryBus* BusSet::memory_bus(std::size_t index) noexcept {
  return index < memory_buses_.size() ? memory_buses_[index].get() : nullptr;
}

void BusSet::start_emulation(const hal::canopen::DriveSystem& drives,
                             const control::JointVector& home) {
  if (!cfg_.can.emulation.enabled || emulation_) {
    return;
  }
  emulation_ = std::make_unique<tools::drivesim::EmulatedDriveSet>();
  const auto& sys = cfg_.can.system;
  const auto& emu = cfg_.can.emulation;
  for (std::size_t b = 0; b < sys.buses.size(); ++b) {
    if (emulator_endpoints_[b] == nullptr) {
      continue;
    }
    std::vector<tools::drivesim::DriveParams> params;
    for (const auto& d : sys.drives) {
      if (d.bus != sys.buses[b].name) {
        continue;
      }
      tools::drivesim::DriveParams p;
      p.node = d.node_id;
      p.motor.delay_cycles = emu.delay_cycles;
      p.motor.lag_time_constant_s = emu.lag_time_constant_s;
      p.motor.max_velocity_counts_s = emu.max_velocity_rad_s * d.counts_per_unit;
      p.motor.initial_position = drives.joint_to_counts(d.joint, home(d.joint));
      params.push_back(p);
    }
    emulation_->add_bus(*emulator_endpoints_[b], params);
  }
  if (auto* sim = dynamic_cast<hal::SimClock*>(&clock_)) {
    if (!emulation_->attach(*sim)) {
      throw std::runtime_error("emulated drives: the simulated clock has no free hook slot");
    }
  } else {
    emulation_->start_thread(clock_);
  }
}

void BusSet::stop_emulation() noexcept {
  if (emulation_) {
    emulation_->stop();
  }
}

}  // namespace teleop::daemon
