#include "teleop/daemon/bus_setup.hpp"

#include <cmath>
#include <stdexcept>

#include "teleop/daemon/rt_setup.hpp"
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
      bc.bitrates.data_bps = b.fd_data_bitrate_bps;
      auto bus = std::make_unique<hal::InMemoryBus>(clock, bc);
      hal::InMemoryEndpointConfig master_end;
      master_end.name = b.interface;
      master_end.fd = b.fd;
      hal::InMemoryEndpointConfig emulator_end;
      emulator_end.name = b.interface + "-drives";
      emulator_end.fd = b.fd;
      channels_[b.name] = &bus->add_endpoint(master_end);
      emulator_endpoints_[i] = &bus->add_endpoint(emulator_end);
      memory_buses_[i] = std::move(bus);
    } else {
      hal::SocketCanConfig sc;
      sc.interface = b.interface;
      sc.fd = b.fd ? hal::CanFdMode::kRequired : hal::CanFdMode::kOff;  // fails naming the fix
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
    sim_clock_ = true;
    if (!emulation_->attach(*sim)) {
      throw std::runtime_error("emulated drives: the simulated clock has no free hook slot");
    }
  } else {
    const hal::TimeNs now = clock_.now_ns();
    for (auto& simulator : emulation_->buses()) {
      simulator->start(now);  // power-on: boot-up messages follow
    }
    start_poller();
  }
}

void BusSet::settle_emulation() {
  if (!emulation_) {
    return;
  }
  // Past the emulated boot delay (2 ms) and the in-memory bus transit, so the power-on boot-ups
  // are on the master's side before configure() resets the drives. What they sent stays queued:
  // configure() takes it in and does not count it as an answer to its reset.
  constexpr hal::TimeNs kSettleNs = 20'000'000;
  constexpr hal::TimeNs kTransitNs = 5'000'000;
  clock_.sleep_until_ns(clock_.now_ns() + kSettleNs);
  clock_.sleep_until_ns(clock_.now_ns() + kTransitNs);
}

void BusSet::start_poller() {
  if (poller_running_.load() || !emulation_ || sim_clock_) {
    return;
  }
  poller_running_.store(true, std::memory_order_release);
  poller_ = std::thread([this] {
    // Normal scheduling, like the service steps (start-up, fault reset, shutdown) whose requests
    // it answers: a SCHED_FIFO poller every 100 us starved them in a one-CPU guest. Created from
    // the cycle it would inherit SCHED_FIFO; lowering is always permitted (0 or an errno that
    // leaves the thread as it was, which only costs the emulation its share).
    (void)use_normal_scheduling();
    constexpr hal::TimeNs kPollPeriodNs = 100'000;
    hal::TimeNs next = clock_.now_ns();
    while (poller_running_.load(std::memory_order_acquire)) {
      emulation_->poll(clock_.now_ns());
      next += kPollPeriodNs;
      const hal::TimeNs now = clock_.now_ns();
      next = next < now ? now : next;
      clock_.sleep_until_ns(next);
    }
  });
}

void BusSet::stop_poller() noexcept {
  poller_running_.store(false, std::memory_order_release);
  if (poller_.joinable()) {
    poller_.join();
  }
}

void BusSet::enter_loop_hosting() {
  if (!emulation_ || sim_clock_) {
    return;
  }
  stop_poller();
  loop_hosting_ = true;
}

void BusSet::leave_loop_hosting() {
  if (!loop_hosting_) {
    return;
  }
  loop_hosting_ = false;
  start_poller();
}

void BusSet::poll_emulation(hal::TimeNs now_ns) noexcept {
  if (loop_hosting_) {
    emulation_->poll(now_ns);
  }
}

void BusSet::stop_emulation() noexcept {
  stop_poller();
  loop_hosting_ = false;
  if (emulation_) {
    emulation_->stop();
  }
}

}  // namespace teleop::daemon
