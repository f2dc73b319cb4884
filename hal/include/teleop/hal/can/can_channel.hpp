#pragma once
// The CAN channel interface: one endpoint on one bus. Implemented by SocketCanChannel (CAN_RAW on a
// kernel interface) and by the endpoints of InMemoryBus (simulation and unit tests).
//
// send() and receive() never block and never allocate: they are called from the 1 kHz loop.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "teleop/hal/can/can_frame.hpp"

namespace teleop::hal {

/// Outcome of CanChannel::send.
enum class SendStatus : std::uint8_t {
  kOk,           ///< queued for transmission
  kTxQueueFull,  ///< ENOBUFS/EAGAIN: the frame was NOT sent (never a silent drop, never a block)
  kBusOff,       ///< the controller is bus-off; nothing is sent
  kInvalid,      ///< frame not valid for this channel (e.g. FD frame on a classical channel)
  kError,        ///< other system error (see CanChannel::last_errno)
};

/// Controller error state, from error frames (SocketCAN) or the bus model (in-memory).
enum class BusState : std::uint8_t {
  kErrorActive,   ///< normal
  kErrorWarning,  ///< an error counter reached 96
  kErrorPassive,  ///< an error counter reached 128
  kBusOff,        ///< transmit error counter reached 256; controller stopped
};

/// Error events decoded from error frames, as bit flags (accumulated until taken).
enum CanErrorFlags : std::uint32_t {
  kCanErrNone = 0,
  kCanErrBusOff = 1U << 0,      ///< CAN_ERR_BUSOFF
  kCanErrWarning = 1U << 1,     ///< CAN_ERR_CRTL warning (rx or tx)
  kCanErrPassive = 1U << 2,     ///< CAN_ERR_CRTL passive (rx or tx)
  kCanErrRxOverflow = 1U << 3,  ///< CAN_ERR_CRTL rx overflow, or receive queue drops
  kCanErrTxOverflow = 1U << 4,  ///< CAN_ERR_CRTL tx overflow
  kCanErrAck = 1U << 5,         ///< CAN_ERR_ACK: no node acknowledged
  kCanErrTxTimeout = 1U << 6,   ///< CAN_ERR_TX_TIMEOUT
  kCanErrRestarted = 1U << 7,   ///< CAN_ERR_RESTARTED: controller restarted after bus-off
  kCanErrBusError = 1U << 8,    ///< protocol/transceiver/other bus errors
};

/// Monotonic counters of a channel.
struct CanCounters {
  std::uint64_t sent{0};           ///< frames handed to the bus
  std::uint64_t received{0};       ///< data frames delivered by receive()
  std::uint64_t dropped{0};        ///< frames lost on receive (queue overflow, SO_RXQ_OVFL)
  std::uint64_t tx_queue_full{0};  ///< send() calls refused with kTxQueueFull (ENOBUFS/EAGAIN)
  std::uint64_t error_frames{0};   ///< error frames seen
};

/// One id/mask acceptance filter: a frame passes when (frame.id & mask) == (id & mask).
struct CanFilter {
  std::uint32_t id{0};    ///< identifier to match
  std::uint32_t mask{0};  ///< bits that must match (0 = accept all)
  bool extended{false};   ///< match 29-bit frames instead of 11-bit
};

/// One endpoint on a CAN bus.
class CanChannel {
 public:
  virtual ~CanChannel() = default;

  /// Queues one frame; never blocks, never allocates.
  virtual SendStatus send(const CanFrame& frame) noexcept = 0;

  /// Takes the next received data frame that passes the filters; false when none is pending.
  /// Error frames are not returned here: they update bus_state() and take_errors().
  virtual bool receive(CanFrame& frame) noexcept = 0;

  /// Queues `frames` in order and stops at the first one refused: returns how many were queued
  /// and sets `status` to why the next one was refused (kOk when all were queued). Never blocks,
  /// never allocates. SocketCanChannel hands the whole batch to the kernel in one sendmmsg(2), so a
  /// cycle's PDOs and SYNC cost one system call per bus instead of one per frame.
  virtual std::size_t send_batch(std::span<const CanFrame> frames, SendStatus& status) noexcept {
    status = SendStatus::kOk;
    std::size_t n = 0;
    for (; n < frames.size(); ++n) {
      status = send(frames[n]);
      if (status != SendStatus::kOk) {
        break;
      }
    }
    return n;
  }

  /// Takes up to frames.size() received data frames (as receive() does); returns how many. When
  /// it returns fewer than frames.size(), nothing more was pending at that moment. SocketCanChannel
  /// takes them with one recvmmsg(2) per batch.
  virtual std::size_t receive_batch(std::span<CanFrame> frames) noexcept {
    std::size_t n = 0;
    while (n < frames.size() && receive(frames[n])) {
      ++n;
    }
    return n;
  }

  /// Blocks up to `timeout` until a frame may be available (for non-real-time threads such as the
  /// drive emulator and the SDO client); true when receive() is worth calling.
  virtual bool wait_readable(std::chrono::nanoseconds timeout) noexcept = 0;

  /// Current controller state.
  [[nodiscard]] virtual BusState bus_state() const noexcept = 0;

  /// Returns the error flags seen since the last call and clears them.
  virtual std::uint32_t take_errors() noexcept = 0;

  /// Counters since the channel was opened.
  [[nodiscard]] virtual CanCounters counters() const noexcept = 0;

  /// True when CAN FD frames can be sent and received on this channel.
  [[nodiscard]] virtual bool fd_enabled() const noexcept = 0;

  /// Interface or endpoint name (e.g. "vcan0"), for messages.
  [[nodiscard]] virtual std::string_view name() const noexcept = 0;

  /// errno of the last send/receive that failed with a system error (0 when none; kError detail).
  [[nodiscard]] virtual int last_errno() const noexcept { return 0; }
};

}  // namespace teleop::hal
