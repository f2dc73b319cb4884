#pragma once
// Emulated drives on endpoints a test wires up itself: one DriveSimulator per bus endpoint, hosted
// by a SimClock advance hook (sim time, one thread, deterministic) or polled by hand. The daemon's
// emulated buses are EmulatedBus (emulated_bus.hpp).
#include <memory>
#include <vector>

#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/drive_simulator.hpp"

namespace teleop::hal::sim {

/// A set of emulated drives, one DriveSimulator per bus.
class EmulatedDriveSet {
 public:
  EmulatedDriveSet() = default;
  ~EmulatedDriveSet();
  EmulatedDriveSet(const EmulatedDriveSet&) = delete;
  EmulatedDriveSet& operator=(const EmulatedDriveSet&) = delete;

  /// Adds the drives of one bus on `endpoint` (the emulator's endpoint of that bus).
  DriveSimulator& add_bus(hal::CanChannel& endpoint, const std::vector<DriveParams>& drives);
  /// Adds every drive of `config` that sits on bus `bus_name`, on `endpoint`, with `motor` (the
  /// servo model's counts_per_unit is each drive's own, from `config`).
  DriveSimulator& add_bus_from_config(hal::CanChannel& endpoint,
                                      const hal::canopen::DriveSystemConfig& config,
                                      const std::string& bus_name, const MotorParams& motor = {});

  /// Sim time: powers the drives on at clock time and polls them from the clock's advance hook.
  /// Returns false when the clock has no free hook slot.
  bool attach(hal::SimClock& clock);
  /// Detaches from the SimClock.
  void stop();

  /// Polls every bus once (single-threaded hosting by hand).
  void poll(hal::TimeNs now_ns);
  /// The drive with `node` on any bus (first match), or nullptr.
  [[nodiscard]] EmulatedDrive* drive(hal::canopen::NodeId node) noexcept;
  /// The simulators, one per bus.
  [[nodiscard]] std::vector<std::unique_ptr<DriveSimulator>>& buses() noexcept { return sims_; }

 private:
  static void hook(void* self, hal::TimeNs now_ns);

  std::vector<std::unique_ptr<DriveSimulator>> sims_;
  hal::SimClock* sim_clock_{nullptr};
};

}  // namespace teleop::hal::sim
