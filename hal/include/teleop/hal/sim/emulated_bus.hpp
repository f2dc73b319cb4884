#pragma once
// An emulated CAN bus as a CanChannel: an in-memory bus with emulated CiA 402 drives on it, seen
// from the master's side. To its user it is just a channel; the drives answer on their own.
//
// Who runs the drives depends on the Clock the bus is given:
// - a clock that takes advance hooks (SimClock): its hook polls the drives after every time step,
//   single-threaded and deterministic (the same instants as any other simulation on that clock);
// - a clock that takes none (MonotonicClock; or a SimClock with every hook slot used): the
//   channel itself does, whenever the master reads it (receive, receive_batch, and every
//   kWaitSliceNs in wait_readable). The master reads its bus
//   at the start of every cycle and while it waits in its services, so the drives answer each
//   SYNC in the next cycle whatever the machine load, on the master's thread, with no other thread
//   and no lock; polling allocates nothing (buffers are sized at construction).
//
// The drives are powered on at construction as if long before (booted, pre-operational, their
// boot-up message long gone), as real drives are when the master starts: the master's NMT reset
// then gets the only boot-up.
//
// Threads: as InMemoryEndpoint (send from any thread; receive and wait_readable from one thread at
// a time), which on a real clock is also the thread the drives run on. The drives' fault-injection
// setters are thread-safe.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/hal/can/can_bit_timing.hpp"
#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"
#include "teleop/hal/canopen/protocol.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/sim/drive_simulator.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop::hal::sim {

/// Configuration of an EmulatedBus.
struct EmulatedBusConfig {
  std::string name{"mem0"};         ///< the master's endpoint name (CanChannel::name)
  CanBitrates bitrates{};           ///< bit rates of the bus timing model (nominal 0 = instant)
  bool fd{false};                   ///< CAN FD bus
  std::vector<DriveParams> drives;  ///< the drives on the bus
};

/// The master's channel onto an in-memory bus with emulated drives.
class EmulatedBus final : public CanChannel {
 public:
  /// Longest time wait_readable() waits between two polls of the drives on a real clock [ns].
  static constexpr TimeNs kWaitSliceNs = 50'000;

  /// Builds the bus timed by `clock` (which must outlive it) and powers the drives on.
  EmulatedBus(const EmulatedBusConfig& config, Clock& clock);
  ~EmulatedBus() override;
  EmulatedBus(const EmulatedBus&) = delete;
  EmulatedBus& operator=(const EmulatedBus&) = delete;
  EmulatedBus(EmulatedBus&&) = delete;
  EmulatedBus& operator=(EmulatedBus&&) = delete;

  SendStatus send(const CanFrame& frame) noexcept override { return master_.send(frame); }
  std::size_t send_batch(std::span<const CanFrame> frames, SendStatus& status) noexcept override {
    return master_.send_batch(frames, status);
  }
  bool receive(CanFrame& frame) noexcept override;
  std::size_t receive_batch(std::span<CanFrame> frames) noexcept override;
  bool wait_readable(std::chrono::nanoseconds timeout) noexcept override;
  [[nodiscard]] BusState bus_state() const noexcept override { return master_.bus_state(); }
  std::uint32_t take_errors() noexcept override { return master_.take_errors(); }
  [[nodiscard]] CanCounters counters() const noexcept override { return master_.counters(); }
  [[nodiscard]] bool fd_enabled() const noexcept override { return master_.fd_enabled(); }
  [[nodiscard]] std::string_view name() const noexcept override { return master_.name(); }

  /// The drive with `node`, or nullptr (tests: fault injection, inspection).
  [[nodiscard]] EmulatedDrive* drive(canopen::NodeId node) noexcept { return sim_.drive(node); }
  /// The drives' simulator.
  [[nodiscard]] DriveSimulator& simulator() noexcept { return sim_; }
  /// The in-memory bus (statistics: load).
  [[nodiscard]] const InMemoryBus& bus() const noexcept { return bus_; }
  /// The master's endpoint (tests: bus-off, a pulled cable).
  [[nodiscard]] InMemoryEndpoint& master_endpoint() noexcept { return master_; }
  /// True when the clock's hook runs the drives, false when this channel does.
  [[nodiscard]] bool clock_hosted() const noexcept { return clock_hosted_; }

 private:
  static void hook(void* self, TimeNs now_ns);
  /// Polls the drives unless the clock's hook does.
  void host() noexcept;

  Clock& clock_;
  InMemoryBus bus_;
  InMemoryEndpoint& master_;
  InMemoryEndpoint& drives_end_;
  DriveSimulator sim_;
  bool clock_hosted_{false};
};

}  // namespace teleop::hal::sim
