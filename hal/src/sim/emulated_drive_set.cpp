#include "teleop/hal/sim/emulated_drive_set.hpp"

namespace teleop::hal::sim {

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
      p.motor.servo.counts_per_unit = d.counts_per_unit;  // the drive's encoder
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

void EmulatedDriveSet::stop() {
  if (sim_clock_ != nullptr) {
    sim_clock_->remove_advance_hooks(this);
    sim_clock_ = nullptr;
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

}  // namespace teleop::hal::sim
