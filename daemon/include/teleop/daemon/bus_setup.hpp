#pragma once
// The CAN side of the daemon: one channel per configured bus (SocketCAN interface, or an in-memory
// bus with the drives emulated in-process for the embedded default), and the drive system on top.
#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "teleop/daemon/config.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/clock.hpp"
#include "teleop/hal/in_memory_bus.hpp"
#include "teleop/tools/drivesim/emulated_drive_set.hpp"

namespace teleop::daemon {

/// Channels of every bus, and the in-process emulation when configured.
class BusSet {
 public:
  /// Opens every bus of `cfg` (SocketCAN channels throw hal::CanError naming the interface).
  BusSet(const DaemonConfig& cfg, hal::Clock& clock);
  ~BusSet();
  BusSet(const BusSet&) = delete;
  BusSet& operator=(const BusSet&) = delete;

  /// Channel of each bus by name, for the DriveSystem.
  [[nodiscard]] const hal::canopen::ChannelMap& channels() const noexcept { return channels_; }

  /// Starts the emulated drives (no-op without emulation): at `home` joint positions, converted
  /// to counts by `drives`; stepped by the SimClock's advance hook when `clock` is a SimClock,
  /// else on a background thread. Throws std::runtime_error when no hook slot is free.
  void start_emulation(const hal::canopen::DriveSystem& drives, const control::JointVector& home);
  /// Waits until the emulated drives have booted (power-on boot-up sent and delivered). Needed
  /// because the emulation powers on just before DriveSystem::configure(): without the wait the
  /// NMT reset can go out while the power-on boot-up (boot delay 2 ms) is still on its way, the
  /// two cross, no receive stamp can tell that boot-up from the answer to the reset, and
  /// configure()'s first SDO reaches a drive that is rebooting and times out. Real drives are
  /// powered long before teleopd starts.
  void settle_emulation();
  /// Stops the emulation thread or hook.
  void stop_emulation() noexcept;
  /// Real clock: hands the emulation over to the loop (joins the poller thread); the loop then
  /// calls poll_emulation() after each write_commands(), so the emulated drives answer every SYNC
  /// in the same cycle whatever the machine load. No-op on a SimClock (its hook keeps polling).
  void enter_loop_hosting();
  /// Real clock: back to the poller thread (for the blocking drive services between cycles).
  void leave_loop_hosting();
  /// RT: polls the emulated drives once when the loop hosts them (no-op otherwise).
  void poll_emulation(hal::TimeNs now_ns) noexcept;
  /// The emulated drives (nullptr without emulation).
  [[nodiscard]] tools::drivesim::EmulatedDriveSet* emulation() noexcept { return emulation_.get(); }
  /// The in-memory bus of bus `index` (nullptr for SocketCAN buses).
  [[nodiscard]] hal::InMemoryBus* memory_bus(std::size_t index) noexcept;

 private:
  const DaemonConfig& cfg_;
  hal::Clock& clock_;
  std::vector<std::unique_ptr<hal::InMemoryBus>> memory_buses_;   // by bus index (null: socketcan)
  std::vector<std::unique_ptr<hal::CanChannel>> owned_channels_;  // SocketCAN channels
  std::vector<hal::CanChannel*> emulator_endpoints_;              // by bus index (null: socketcan)
  hal::canopen::ChannelMap channels_;
  std::unique_ptr<tools::drivesim::EmulatedDriveSet> emulation_;
  bool sim_clock_{false};     // the emulation is stepped by the SimClock hook
  bool loop_hosting_{false};  // the loop polls (real clock)
  std::atomic<bool> poller_running_{false};
  std::thread poller_;
  void start_poller();
  void stop_poller() noexcept;
};

}  // namespace teleop::daemon
