#pragma once
// CanChannel on a Linux SocketCAN interface (CAN_RAW).
//
// - Non-blocking socket: send() never blocks; ENOBUFS/EAGAIN -> SendStatus::kTxQueueFull, counted.
// - Acceptance filters via CAN_RAW_FILTER (same semantics as can_filter_matches).
// - Error frames on (CAN_RAW_ERR_FILTER), decoded into bus_state() and take_errors().
// - CAN FD (CAN_RAW_FD_FRAMES) when asked and the interface MTU is CANFD_MTU (72).
// - Receive drops from SO_RXQ_OVFL (counters().dropped, kCanErrRxOverflow).
// - Timestamps: the kernel's software receive stamp (SO_TIMESTAMPNS, CLOCK_REALTIME) converted to
//   CLOCK_MONOTONIC by a ReceiveStampConverter (receive_stamp_converter.hpp): monotonic even when
//   the wall clock is stepped, and never in the future. Frames without a kernel stamp are stamped
//   with CLOCK_MONOTONIC at receive.
// - Batches: send_batch() is one sendmmsg(2) and receive_batch() one recvmmsg(2) per
//   kBatchFrames frames (send() and receive() are batches of one). Inside user-mode Linux a system
//   call costs ~42 us, so a cycle's frames go out and come in with one call per bus.
//
// Threads: send() from one thread and receive()/wait_readable()/take_errors() from one (possibly
// other) thread; bus_state() and counters() from anywhere.
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "teleop/hal/can/can_channel.hpp"
#include "teleop/hal/can/can_channel_status.hpp"
#include "teleop/hal/can/can_error.hpp"
#include "teleop/hal/can/receive_stamp_converter.hpp"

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

  /// Frames per sendmmsg/recvmmsg call.
  static constexpr std::size_t kBatchFrames = 32;

  SendStatus send(const CanFrame& frame) noexcept override;
  bool receive(CanFrame& frame) noexcept override;
  std::size_t send_batch(std::span<const CanFrame> frames, SendStatus& status) noexcept override;
  std::size_t receive_batch(std::span<CanFrame> frames) noexcept override;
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
  /// How often the realtime-monotonic stamp offset was measured (three clock reads each): once at
  /// the first frame, then every 100 ms of stamp time or after the wall clock went back
  /// (diagnostics; read from the receiving thread).
  [[nodiscard]] std::uint64_t stamp_offset_measurements() const noexcept {
    return stamps_.offset_measurements();
  }
  /// The socket file descriptor (for poll/epoll in a non-real-time thread).
  [[nodiscard]] int fd() const noexcept { return fd_socket_; }

 private:
  struct TxBuffers;  // sendmmsg headers and kernel frames, allocated at open
  struct RxBuffers;  // recvmmsg headers, kernel frames and control buffers, allocated at open

  void apply_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept;
  /// Accounts the SO_RXQ_OVFL total drop count reported with a frame.
  void account_overflow(std::uint32_t total) noexcept;

  SocketCanConfig config_;
  int fd_socket_{-1};
  int mtu_{0};
  bool fd_{false};
  ReceiveStampConverter stamps_;  ///< kernel receive stamps to CLOCK_MONOTONIC
  std::uint32_t last_overflow_{0};
  std::unique_ptr<TxBuffers> tx_;
  std::unique_ptr<RxBuffers> rx_;
  CanChannelStatus status_;
  std::atomic<int> last_errno_{0};
};

}  // namespace teleop::hal
