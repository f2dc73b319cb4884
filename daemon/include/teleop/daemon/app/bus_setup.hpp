#pragma once
// The CAN side of the daemon: one channel per configured bus, opened by the factory of its
// backend (hal::CanBackend): a SocketCAN interface (hal/can/can_backend.hpp), or an emulated bus
// with the drives emulated in-process for the embedded default (hal/sim/can_backend.hpp). Either
// way the daemon sees CanChannels only; an emulated bus runs its drives itself.
#include <cstddef>
#include <memory>
#include <vector>

#include "teleop/daemon/config/config.hpp"
#include "teleop/hal/can/can_backend.hpp"
#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/can_backend.hpp"

namespace teleop::daemon {

/// The channel of every bus.
class BusSet {
 public:
  /// Opens every bus of `cfg` (SocketCAN channels throw hal::CanError naming the interface). The
  /// emulated drives stand at slave.home and run on `clock` (which must outlive the set).
  BusSet(const DaemonConfig& cfg, hal::Clock& clock);
  BusSet(const BusSet&) = delete;
  BusSet& operator=(const BusSet&) = delete;

  /// Channel of each bus by name, for the DriveSystem.
  [[nodiscard]] const hal::canopen::ChannelMap& channels() const noexcept { return channels_; }
  /// The emulated bus of bus `index` (nullptr for SocketCAN buses): its load, and for tests its
  /// drives.
  [[nodiscard]] hal::sim::EmulatedBus* emulated(std::size_t index) const noexcept;
  /// The emulated drive with `node` on any bus (first match), or nullptr (tests).
  [[nodiscard]] hal::sim::EmulatedDrive* emulated_drive(hal::canopen::NodeId node) const noexcept;

 private:
  std::vector<std::unique_ptr<hal::CanChannel>> opened_;  // by bus index
  std::vector<hal::sim::EmulatedBus*> emulated_;          // by bus index, nullptr: SocketCAN
  hal::canopen::ChannelMap channels_;
};

}  // namespace teleop::daemon
