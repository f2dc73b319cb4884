#include "teleop/tools/drivesim/emulated_drive_set.hpp"

namespace teleop::tools::drivesim {

EmulatedDriveSet::~EmulatedDriveSet() {
  stop();
}

DriveSimulator& EmulatedDriveSet::add_bus(hal::CanChannel& endpoint,
                                          const std::vector<DriveParams>& drives) {
  sims_.push_back(std::make_unique<DriveSimulator>(endpoint, drives));
  return *sims_.back();
}

DriveSimulator& EmulatedDriveSet::add_bus_from_config(hal::CanChannel& endpoint,
                                                      const hal::canopen::DriveSystemConfig& config,
                                                      const std::string& bus_name,
                                                      const MotorParams& motor) {
  std::vector<DriveParams> drives;
  for (const auto& d : config.drives) {
    if (d.bus == bus_name) {
      DriveParams p{};
      p.node = d.node_id;
      p.motor = motor;
      drives.push_back(p);
    }
  }
  return add_bus(endpoint, drives);
}

void EmulatedDriveSet::hook(void* self, hal::TimeNs now_ns) {
  static_cast<EmulatedDriveSet*>(self)->poll(now_ns);
}

bool EmulatedDriveSet::attach(hal::SimClock& clock) {
  for (auto& s : sims_) {
    s->start(clock.now_ns());
  }
  if (!clock.add_advance_hook(&EmulatedDriveSet::hook, this)) {
    return false;
  }
  sim_clock_ = &clock;
  return true;
}

void EmulatedDriveSet::start_thread(hal::Clock& clock, hal::TimeNs period_ns) {
  stop();
  for (auto& s : sims_) {
    s->start(clock.now_ns());
  }
  running_.store(true);
  thread_ = std::thread([this, &clock, period_ns] {
    hal::TimeNs next = clock.now_ns();
    while (running_.load(std::memory_order_acquire)) {
      poll(clock.now_ns());
      next += period_ns;
      const hal::TimeNs now = clock.now_ns();
      if (next < now) {
        next = now;  // late: do not try to catch up a backlog of polls
      }
      clock.sleep_until_ns(next);
    }
  });
}

void EmulatedDriveSet::stop() {
  if (sim_clock_ != nullptr) {
    sim_clock_->remove_advance_hooks(this);
    sim_clock_ = nullptr;
  }
  running_.store(false, std::memory_order_release);
  if (thread_.joinable()) {
    thread_.join();
  }
}

void EmulatedDriveSet::poll(hal::TimeNs now_ns) {
  for (auto& s : sims_) {
    s->poll(now_ns);
  }
}

EmulatedDrive* EmulatedDriveSet::drive(hal::canopen::NodeId node) noexcept {
  for (auto& s : sims_) {
    if (EmulatedDrive* d = s->drive(node)) {
      return d;
    }
  }
  return nullptr;
}

}  // namespace teleop::tools::drivesim
