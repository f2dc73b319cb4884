#pragma once
// CanChannel on a Linux SocketCAN interface (CAN_RAW).
//
// - Non-blocking socket: send() never blocks; ENOBUFS/EAGAIN -> SendStatus::kTxQueueFull, counted.
// - Acceptance filters via CAN_RAW_FILTER (same semantics as can_filter_matches).
// - Error frames on (CAN_RAW_ERR_FILTER), decoded into bus_state() and take_errors().
// - CAN FD (CAN_RAW_FD_FRAMES) when asked and the interface MTU is CANFD_MTU (72).
// - Receive drops from SO_RXQ_OVFL (counters().dropped, kCanErrRxOverflow).
// - Timestamps: the kernel's software receive stamp (SO_TIMESTAMPING, SOF_TIMESTAMPING_RX_SOFTWARE)
//   is on CLOCK_REALTIME. receive() converts it to CLOCK_MONOTONIC with the realtime-monotonic
//   offset measured at that moment (monotonic read on both sides of a realtime read), then clamps
//   it to [previous stamp, now]: stamps are monotonic even when the wall clock is stepped, and
//   never in the future. Frames without a kernel stamp are stamped with CLOCK_MONOTONIC at receive.
//
// Threads: send() from one thread and receive()/wait_readable()/take_errors() from one (possibly
// other) thread; bus_state() and counters() from anywhere.
#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "teleop/hal/can_channel.hpp"
#include "teleop/hal/can_error.hpp"

namespace teleop::hal {

/// Whether a SocketCanChannel uses CAN FD.
enum class CanFdMode : std::uint8_t {
  kOff,          ///< classical frames only
  kIfAvailable,  ///< FD when the interface MTU is 72, classical otherwise (see fd_enabled())
  kRequired      ///< FD or open() fails with CanErrorCode::kFdNotSupported
};

/// Configuration of a SocketCanChannel.
struct SocketCanConfig {
  std::string interface { "vcan0" };  ///< interface name, e.g. "can0", "vcan0"
  std::vector<CanFilter> filters;     ///< acceptance filters (OR); empty = accept all
  CanFdMode fd{CanFdMode::kOff};      ///< CAN FD use
  int send_buffer_bytes{0};     ///< SO_SNDBUF (0 = kernel default); small values give EAGAIN early
  int receive_buffer_bytes{0};  ///< SO_RCVBUF (0 = kernel default)
  bool require_up{true};        ///< fail open() with kInterfaceDown when the interface is not up
};

/// A CAN_RAW socket bound to one interface.
class SocketCanChannel final : public CanChannel {
 public:
  /// Opens and configures the socket; throws CanError naming the interface and what to do.
  explicit SocketCanChannel(SocketCanConfig config);
  ~SocketCanChannel() override;
  SocketCanChannel(const SocketCanChannel&) = delete;
  SocketCanChannel& operator=(const SocketCanChannel&) = delete;
  SocketCanChannel(SocketCanChannel&&) = delete;
  SocketCanChannel& operator=(SocketCanChannel&&) = delete;

  SendStatus send(const CanFrame& frame) noexcept override;
  bool receive(CanFrame& frame) noexcept override;
  bool wait_readable(std::chrono::nanoseconds timeout) noexcept override;
  [[nodiscard]] BusState bus_state() const noexcept override;
  std::uint32_t take_errors() noexcept override;
  [[nodiscard]] CanCounters counters() const noexcept override;
  [[nodiscard]] bool fd_enabled() const noexcept override { return fd_; }
  [[nodiscard]] std::string_view name() const noexcept override { return config_.interface; }
  [[nodiscard]] int last_errno() const noexcept override {
    return last_errno_.load(std::memory_order_relaxed);
  }

  /// Interface MTU [bytes] found at open (16 classical, 72 CAN FD).
  [[nodiscard]] int interface_mtu() const noexcept { return mtu_; }
  /// The socket file descriptor (for poll/epoll in a non-real-time thread).
  [[nodiscard]] int fd() const noexcept { return fd_socket_; }

 private:
  void apply_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;

  SocketCanConfig config_;
  int fd_socket_{-1};
  int mtu_{0};
  bool fd_{false};
  TimeNs last_stamp_ns_{0};
  // Realtime - monotonic offset used to convert kernel stamps, re-measured every
  // kStampOffsetRefreshNs of stamp time (three clock reads), not per frame: inside user-mode Linux
  // each clock read is a ~42 us syscall.
  TimeNs stamp_offset_ns_{0};
  TimeNs stamp_offset_taken_real_ns_{0};
  bool stamp_offset_valid_{false};
  std::uint32_t last_overflow_{0};
  std::atomic<BusState> state_{BusState::kErrorActive};
  std::atomic<std::uint32_t> errors_{0};
  std::atomic<int> last_errno_{0};
  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> received_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> tx_queue_full_{0};
  std::atomic<std::uint64_t> error_frames_{0};
};

}  // namespace teleop::hal
