#pragma once
// A simulated CAN bus with several endpoints, each a CanChannel, for unit tests and the in-process
// embedded simulation.
//
// Semantics (the same as SocketCAN on one bus): a frame sent on one endpoint reaches every OTHER
// endpoint (no loopback of own frames) whose acceptance filters pass it; FD frames only reach FD
// endpoints and only FD endpoints may send them; a bus-off endpoint neither sends nor receives.
//
// Threads: send() may be called from any number of threads at once, on any endpoints; receive()
// of one endpoint from one thread at a time. send/receive are lock-free and allocation-free: each
// endpoint owns a bounded multi-producer single-consumer queue (allocated at add_endpoint); a full
// queue drops the frame and counts it in that endpoint's `dropped` counter — never a block.
//
// Timing model: with a bit rate and a stuffing mode other than kNone, every frame occupies the bus
// for its bit time (can_bit_timing.hpp) starting when it is sent or, if the bus is still busy, when
// the previous frame ends (FIFO in send order; ID arbitration is not modelled). A frame becomes
// receivable only when the clock reaches the end of its bit time, which is also its timestamp_ns.
// An overloaded schedule therefore shows up as late delivery, measured in the clock's time. Without
// timing, frames are receivable at once and stamped with the send time. With several threads
// sending at once and timing on, frames of different senders can enter a receiver's queue in an
// order other than their bus slots (each sender's own order is always kept); a frame whose time
// has come then waits for the one ahead of it.
//
// Single-threaded simulation: with a SimClock, everything can be stepped from one thread; time
// only moves when the caller sleeps on the clock. wait_readable() then sleeps on the clock too
// (WaitMode::kSleepOnClock), which advances simulated time and runs the clock's advance hooks.
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "teleop/hal/can/can_bit_timing.hpp"
#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/can/can_channel_status.hpp"
#include "teleop/hal/core/clock.hpp"

namespace teleop::hal {

/// How InMemoryBus endpoints wait in wait_readable().
enum class InMemoryWaitMode : std::uint8_t {
  kSleepOnClock,  ///< sleep on the bus Clock in slices (with a SimClock this advances sim time)
  kRealTimePoll   ///< poll with short real-time sleeps; timeout measured in real time
};

/// Configuration of an InMemoryBus.
struct InMemoryBusConfig {
  CanBitrates bitrates{};                       ///< bit rates; nominal 0 = instant delivery
  CanStuffing stuffing{CanStuffing::kNominal};  ///< stuff-bit assumption (kNone = instant)
  /// Refuse a send (kTxQueueFull) when the bus is already busy this far ahead of now [ns]; 0 = no
  /// limit. Models a controller's finite TX queue.
  TimeNs max_backlog_ns{0};
  InMemoryWaitMode wait_mode{InMemoryWaitMode::kSleepOnClock};  ///< see InMemoryWaitMode
  TimeNs poll_slice_ns{50'000};  ///< longest single sleep inside wait_readable() [ns]
};

/// Configuration of one endpoint.
struct InMemoryEndpointConfig {
  std::string name{"mem"};         ///< name for messages (CanChannel::name)
  std::vector<CanFilter> filters;  ///< acceptance filters (OR); empty = accept all
  bool fd{false};                  ///< endpoint may send and receive CAN FD frames
  std::size_t rx_capacity{1024};   ///< receive queue slots (rounded up to a power of two)
};

/// Bus-wide statistics (for load checks).
struct InMemoryBusStats {
  std::uint64_t frames{0};           ///< frames put on the bus
  TimeNs busy_ns{0};                 ///< total bus time occupied [ns]
  TimeNs max_queue_delay_ns{0};      ///< longest wait of a frame for the bus to become free [ns]
  std::uint64_t backlog_refused{0};  ///< sends refused because of max_backlog_ns
};

class InMemoryBus;

/// One endpoint of an InMemoryBus; a CanChannel. Created by InMemoryBus::add_endpoint, owned by
/// the bus.
class InMemoryEndpoint final : public CanChannel {
 public:
  /// Use InMemoryBus::add_endpoint.
  InMemoryEndpoint(InMemoryBus& bus, InMemoryEndpointConfig config);
  ~InMemoryEndpoint() override;
  InMemoryEndpoint(const InMemoryEndpoint&) = delete;
  InMemoryEndpoint& operator=(const InMemoryEndpoint&) = delete;
  InMemoryEndpoint(InMemoryEndpoint&&) = delete;
  InMemoryEndpoint& operator=(InMemoryEndpoint&&) = delete;

  SendStatus send(const CanFrame& frame) noexcept override;
  bool receive(CanFrame& frame) noexcept override;
  bool wait_readable(std::chrono::nanoseconds timeout) noexcept override;
  [[nodiscard]] BusState bus_state() const noexcept override;
  std::uint32_t take_errors() noexcept override;
  [[nodiscard]] CanCounters counters() const noexcept override;
  [[nodiscard]] bool fd_enabled() const noexcept override { return fd_; }
  [[nodiscard]] std::string_view name() const noexcept override { return name_; }

  // ---- fault hooks for tests ----
  /// Forces the controller state, raising the flags an error frame would carry (kBusOff ->
  /// kCanErrBusOff, kErrorPassive -> kCanErrPassive, kErrorWarning -> kCanErrWarning, back to
  /// kErrorActive from bus-off -> kCanErrRestarted) and counting one error frame.
  void force_bus_state(BusState state) noexcept;
  /// Adds error flags (CanErrorFlags) as if an error frame had carried them; counts one error
  /// frame.
  void inject_errors(std::uint32_t flags) noexcept;
  /// Simulates a pulled cable (false) or its reconnection (true). While disconnected the endpoint
  /// receives nothing and its frames reach nobody; send() still returns kOk (the controller took
  /// the frame) but raises kCanErrAck, as a controller that gets no acknowledgement does.
  void set_connected(bool connected) noexcept;
  /// False while disconnected by set_connected(false).
  [[nodiscard]] bool connected() const noexcept {
    return connected_.load(std::memory_order_acquire);
  }

  /// True when a frame is queued whose delivery time has been reached.
  [[nodiscard]] bool readable() const noexcept;

 private:
  friend class InMemoryBus;
  struct Slot {
    std::atomic<std::uint64_t> seq{0};
    CanFrame frame{};
  };
  /// Producer side (any thread): queues a frame already stamped with its delivery time.
  void deliver(const CanFrame& frame) noexcept;
  /// Consumer side: delivery time of the head frame, or -1 when the queue is empty.
  [[nodiscard]] TimeNs head_delivery_ns() const noexcept;
  [[nodiscard]] bool accepts(const CanFrame& frame) const noexcept;

  InMemoryBus& bus_;
  std::string name_;
  std::vector<CanFilter> filters_;
  bool fd_;
  std::size_t mask_;
  std::unique_ptr<Slot[]> slots_;
  alignas(64) std::atomic<std::uint64_t> tail_{0};  // producers
  alignas(64) std::uint64_t head_{0};               // the consumer
  alignas(64) CanChannelStatus status_;
  std::atomic<bool> connected_{true};
};

/// The simulated bus. Endpoints are created with add_endpoint (not real-time; safe while traffic
/// runs) and live as long as the bus.
class InMemoryBus {
 public:
  /// Most endpoints one bus holds.
  static constexpr std::size_t kMaxEndpoints = 32;

  /// A bus timed by `clock` (which must outlive the bus).
  explicit InMemoryBus(Clock& clock, InMemoryBusConfig config = {});
  ~InMemoryBus();
  InMemoryBus(const InMemoryBus&) = delete;
  InMemoryBus& operator=(const InMemoryBus&) = delete;
  InMemoryBus(InMemoryBus&&) = delete;
  InMemoryBus& operator=(InMemoryBus&&) = delete;

  /// Adds an endpoint; throws CanError (kInvalidArgument) past kMaxEndpoints or on a zero
  /// rx_capacity.
  InMemoryEndpoint& add_endpoint(InMemoryEndpointConfig config);

  /// Time [ns] a frame occupies this bus under its configuration (0 without timing).
  [[nodiscard]] TimeNs frame_time_ns(const CanFrame& frame) const noexcept;
  /// Time [ns] at which the bus becomes free (the end of the last scheduled frame).
  [[nodiscard]] TimeNs busy_until_ns() const noexcept {
    return busy_until_.load(std::memory_order_acquire);
  }
  /// Bus-wide statistics.
  [[nodiscard]] InMemoryBusStats stats() const noexcept;
  /// The clock the bus is timed by.
  [[nodiscard]] Clock& clock() const noexcept { return clock_; }
  /// The configuration.
  [[nodiscard]] const InMemoryBusConfig& config() const noexcept { return config_; }

 private:
  friend class InMemoryEndpoint;
  /// Schedules `frame` from `sender` on the bus and hands it to every other accepting endpoint.
  SendStatus transmit(const InMemoryEndpoint& sender, const CanFrame& frame) noexcept;

  Clock& clock_;
  InMemoryBusConfig config_;
  std::array<std::unique_ptr<InMemoryEndpoint>, kMaxEndpoints> endpoints_{};
  std::atomic<std::size_t> endpoint_count_{0};
  alignas(64) std::atomic<TimeNs> busy_until_{0};
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<TimeNs> busy_ns_{0};
  std::atomic<TimeNs> max_queue_delay_ns_{0};
  std::atomic<std::uint64_t> backlog_refused_{0};
};

}  // namespace teleop::hal
