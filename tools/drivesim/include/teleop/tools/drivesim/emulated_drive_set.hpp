#pragma once
// In-process embedding of emulated drives for the daemon's simulated configuration: one
// DriveSimulator per bus endpoint, hosted either by a SimClock advance hook (sim time, one thread,
// deterministic) or by a background thread on a real clock.
#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "teleop/hal/can_channel.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/clock.hpp"
#include "teleop/tools/drivesim/drive_simulator.hpp"

namespace teleop::tools::drivesim {

/// A set of emulated drives, one DriveSimulator per bus.
class EmulatedDriveSet {
 public:
  EmulatedDriveSet() = default;
  ~EmulatedDriveSet();
  EmulatedDriveSet(const EmulatedDriveSet&) = delete;
  EmulatedDriveSet& operator=(const EmulatedDriveSet&) = delete;

  /// Adds the drives of one bus on `endpoint` (the emulator's endpoint of that bus).
  DriveSimulator& add_bus(hal::CanChannel& endpoint, const std::vector<DriveParams>& drives);
  /// Adds every drive of `config` that sits on bus `bus_name`, on `endpoint`, with `motor`.
  DriveSimulator& add_bus_from_config(hal::CanChannel& endpoint,
                                      const hal::canopen::DriveSystemConfig& config,
                                      const std::string& bus_name, const MotorParams& motor = {});

  /// Sim time: powers the drives on at clock time and polls them from the clock's advance hook.
  /// Returns false when the clock has no free hook slot.
  bool attach(hal::SimClock& clock);
  /// Real time: powers the drives on and polls them every `period_ns` from a thread on `clock`.
  void start_thread(hal::Clock& clock, hal::TimeNs period_ns = 100'000);
  /// Stops the thread or detaches from the SimClock.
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
  std::thread thread_;
  std::atomic<bool> running_{false};
};

}  // namespace teleop::tools::drivesim
