#pragma once
// Test rig: a DriveSystem and emulated drives on in-memory buses, all on one SimClock (the
// emulator runs from the clock's advance hook, so everything is single-threaded and deterministic).
#include <array>
#include <cmath>
#include <memory>
#include <vector>

#include "teleop/hal/can/in_memory_bus.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/emulated_drive_set.hpp"

namespace teleop::test {

/// An in-memory endpoint configuration with just a name.
inline hal::InMemoryEndpointConfig endpoint_config(std::string name, bool fd = false) {
  hal::InMemoryEndpointConfig c{};
  c.name = std::move(name);
  c.fd = fd;
  return c;
}

/// Drive system + emulator on SimClock.
struct DriveRig {
  hal::SimClock clock{1'000'000'000};
  hal::canopen::DriveSystemConfig config;
  std::vector<std::unique_ptr<hal::InMemoryBus>> buses;
  std::vector<hal::InMemoryEndpoint*> master_endpoints;
  std::vector<hal::InMemoryEndpoint*> tap_endpoints;  ///< passive listeners (test oracles)
  hal::sim::EmulatedDriveSet drives;
  std::unique_ptr<hal::canopen::DriveSystem> system;
  hal::TimeNs next_cycle_ns{0};

  /// Builds buses and emulated drives for `cfg` (interfaces are renamed "mem<i>").
  explicit DriveRig(hal::canopen::DriveSystemConfig cfg, const hal::sim::MotorParams& motor = {})
      : config(std::move(cfg)) {
    hal::canopen::ChannelMap map;
    for (std::size_t b = 0; b < config.buses.size(); ++b) {
      config.buses[b].interface = "mem" + std::to_string(b);
      buses.push_back(std::make_unique<hal::InMemoryBus>(clock));
      const bool fd = config.buses[b].fd;
      auto& master = buses.back()->add_endpoint(
          teleop::test::endpoint_config(config.buses[b].interface + "-master", fd));
      auto& sim = buses.back()->add_endpoint(
          teleop::test::endpoint_config(config.buses[b].interface + "-drives", fd));
      auto& tap = buses.back()->add_endpoint(
          teleop::test::endpoint_config(config.buses[b].interface + "-tap", fd));
      master_endpoints.push_back(&master);
      tap_endpoints.push_back(&tap);
      map[config.buses[b].name] = &master;
      drives.add_bus_from_config(sim, config, config.buses[b].name, motor);
    }
    (void)drives.attach(clock);
    system = std::make_unique<hal::canopen::DriveSystem>(config, map, clock);
  }
  ~DriveRig() { drives.stop(); }
  DriveRig(const DriveRig&) = delete;
  DriveRig& operator=(const DriveRig&) = delete;

  /// configure() + enable(), then aligns the cycle grid.
  void bring_up() {
    system->configure();
    system->enable();
    next_cycle_ns = clock.now_ns();
  }
  /// Sleeps to the next cycle boundary (the emulator runs), then read_feedback().
  const hal::canopen::CycleFeedback& next_cycle() {
    next_cycle_ns += static_cast<hal::TimeNs>(std::llround(config.cycle_period_s * 1e9));
    clock.sleep_until_ns(next_cycle_ns);
    return system->read_feedback();
  }
  /// Drains a tap endpoint and returns its frames.
  std::vector<hal::CanFrame> tap(std::size_t bus) {
    std::vector<hal::CanFrame> out;
    hal::CanFrame f{};
    while (tap_endpoints[bus]->receive(f)) {
      out.push_back(f);
    }
    return out;
  }
};

/// The default 6-drive config with every joint limit at ±3 rad.
inline hal::canopen::DriveSystemConfig six_drive_config() {
  return hal::canopen::default_drive_system_config();
}

}  // namespace teleop::test
