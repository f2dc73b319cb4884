#include "teleop/hal/can/socketcan_channel.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>

#include "socketcan_setup.hpp"
#include "teleop/hal/can/can_codec.hpp"
#include "teleop/hal/can/can_error_frame.hpp"

namespace teleop::hal {
namespace {
constexpr TimeNs kNsPerSecond = 1'000'000'000;

TimeNs to_ns(const timespec& ts) noexcept {
  return static_cast<TimeNs>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

/// Closes the socket if construction fails part-way.
struct FdGuard {
  int fd;
  ~FdGuard() {
    if (fd >= 0) {
      (void)close(fd);
    }
  }
  int release() noexcept {
    const int f = fd;
    fd = -1;
    return f;
  }
};

}  // namespace

struct SocketCanChannel::TxBuffers {
  std::array<mmsghdr, kBatchFrames> headers{};
  std::array<iovec, kBatchFrames> iov{};
  std::array<canfd_frame, kBatchFrames> frames{};
};

struct SocketCanChannel::RxBuffers {
  /// Room for the SCM_TIMESTAMPNS and SO_RXQ_OVFL control messages of one frame.
  using Control =
      std::array<char, CMSG_SPACE(sizeof(timespec)) + CMSG_SPACE(sizeof(std::uint32_t))>;
  std::array<mmsghdr, kBatchFrames> headers{};
  std::array<iovec, kBatchFrames> iov{};
  std::array<canfd_frame, kBatchFrames> frames{};
  static_assert(sizeof(Control) % alignof(cmsghdr) == 0,
                "every control buffer of the batch must stay aligned for cmsghdr");
  alignas(cmsghdr) std::array<Control, kBatchFrames> control{};
};

SocketCanChannel::SocketCanChannel(SocketCanConfig config)
    : config_(std::move(config)),
      tx_(std::make_unique<TxBuffers>()),
      rx_(std::make_unique<RxBuffers>()) {
  namespace setup = socketcan_setup;
  const std::string& ifname = config_.interface;
  setup::check_config(config_);
  FdGuard guard{setup::open_raw_socket(ifname)};
  const int ifindex = setup::interface_index(guard.fd, ifname);
  setup::check_link(guard.fd, config_);
  mtu_ = setup::interface_mtu(guard.fd, ifname);
  fd_ = setup::use_fd_frames(config_, mtu_);
  setup::set_options(guard.fd, config_, fd_);
  setup::bind_to(guard.fd, ifindex, ifname);
  fd_socket_ = guard.release();
}

SocketCanChannel::~SocketCanChannel() {
  if (fd_socket_ >= 0) {
    (void)close(fd_socket_);  // nothing useful to do on failure in a destructor
  }
}

SendStatus SocketCanChannel::send(const CanFrame& frame) noexcept {
  SendStatus status = SendStatus::kOk;
  (void)send_batch(std::span<const CanFrame>(&frame, 1), status);
  return status;
}

bool SocketCanChannel::receive(CanFrame& frame) noexcept {
  return receive_batch(std::span<CanFrame>(&frame, 1)) == 1;
}

std::size_t SocketCanChannel::send_batch(std::span<const CanFrame> frames,
                                         SendStatus& status) noexcept {
  status = SendStatus::kOk;
  if (status_.bus_off()) {
    status = frames.empty() ? SendStatus::kOk : SendStatus::kBusOff;
    return 0;
  }
  TxBuffers& tx = *tx_;
  std::size_t done = 0;
  while (done < frames.size()) {
    // Encode up to kBatchFrames frames, stopping before the first invalid one.
    std::size_t chunk = 0;
    for (; chunk < kBatchFrames && done + chunk < frames.size(); ++chunk) {
      const CanFrame& frame = frames[done + chunk];
      if (!can_frame_valid(frame) || (frame.fd && !fd_)) {
        break;
      }
      canfd_frame& kf = tx.frames[chunk];
      kf = canfd_frame{};
      kf.can_id = frame.id | (frame.extended ? CAN_EFF_FLAG : 0U) | (frame.rtr ? CAN_RTR_FLAG : 0U);
      kf.len = frame.len;
      if (frame.fd) {
        kf.flags = frame.brs ? CANFD_BRS : 0;
      }
      std::memcpy(kf.data, frame.data.data(), frame.len);
      tx.iov[chunk] = iovec{&kf, frame.fd ? CANFD_MTU : CAN_MTU};
      tx.headers[chunk] = mmsghdr{};
      tx.headers[chunk].msg_hdr.msg_iov = &tx.iov[chunk];
      tx.headers[chunk].msg_hdr.msg_iovlen = 1;
    }
    std::size_t sent = 0;
    while (sent < chunk) {
      // After a partial batch the kernel drops the error: the next call reports it.
      const int r = sendmmsg(fd_socket_, &tx.headers[sent], static_cast<unsigned>(chunk - sent),
                             MSG_DONTWAIT);
      if (r < 0) {
        const int err = errno;
        if (err == EINTR) {
          continue;
        }
        last_errno_.store(err, std::memory_order_relaxed);
        status = send_status_from_errno(err);
        if (status == SendStatus::kTxQueueFull) {
          status_.count_tx_queue_full();
        }
        break;
      }
      sent += static_cast<std::size_t>(r);
    }
    done += sent;
    status_.count_sent(sent);
    if (status != SendStatus::kOk) {
      return done;
    }
    if (chunk < kBatchFrames && done < frames.size()) {
      status = SendStatus::kInvalid;  // frames[done] is not valid for this channel
      return done;
    }
  }
  return done;
}

void SocketCanChannel::apply_error_frame(std::uint32_t can_id, const std::uint8_t* data) noexcept {
  std::array<std::uint8_t, 8> bytes{};
  std::memcpy(bytes.data(), data, bytes.size());
  const CanErrorFrameInfo info = decode_can_error_frame(can_id, bytes, status_.state());
  (void)status_.exchange_state(info.state);
  status_.raise(info.flags);
  status_.count_error_frame();
}

void SocketCanChannel::account_overflow(std::uint32_t total) noexcept {
  if (total != last_overflow_) {
    status_.count_dropped(static_cast<std::uint32_t>(total - last_overflow_));
    status_.raise(kCanErrRxOverflow);
    last_overflow_ = total;
  }
}

std::size_t SocketCanChannel::receive_batch(std::span<CanFrame> frames) noexcept {
  RxBuffers& rx = *rx_;
  std::size_t out = 0;
  while (out < frames.size()) {
    const std::size_t want = std::min(frames.size() - out, kBatchFrames);
    for (std::size_t i = 0; i < want; ++i) {
      rx.iov[i] = iovec{&rx.frames[i], sizeof(canfd_frame)};
      msghdr& h = rx.headers[i].msg_hdr;
      h = msghdr{};
      h.msg_iov = &rx.iov[i];
      h.msg_iovlen = 1;
      h.msg_control = rx.control[i].data();
      h.msg_controllen = rx.control[i].size();
    }
    const int r =
        recvmmsg(fd_socket_, rx.headers.data(), static_cast<unsigned>(want), MSG_DONTWAIT, nullptr);
    if (r < 0) {
      const int err = errno;
      if (err != EAGAIN && err != EINTR) {
        last_errno_.store(err, std::memory_order_relaxed);
      }
      break;
    }
    for (std::size_t i = 0; i < static_cast<std::size_t>(r); ++i) {
      msghdr& msg = rx.headers[i].msg_hdr;
      const std::size_t n = rx.headers[i].msg_len;
      TimeNs real_stamp = 0;
      bool have_stamp = false;
      for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c != nullptr; c = CMSG_NXTHDR(&msg, c)) {
        if (c->cmsg_level != SOL_SOCKET) {
          continue;
        }
        if (c->cmsg_type == SCM_TIMESTAMPNS) {
          timespec ts{};
          std::memcpy(&ts, CMSG_DATA(c), sizeof(ts));
          real_stamp = to_ns(ts);
          have_stamp = true;
        } else if (c->cmsg_type == SO_RXQ_OVFL) {
          std::uint32_t total = 0;
          std::memcpy(&total, CMSG_DATA(c), sizeof(total));
          account_overflow(total);
        }
      }
      const TimeNs stamp = stamps_.convert(have_stamp, real_stamp);
      if (n != CAN_MTU && n != CANFD_MTU) {
        continue;  // not a frame (CAN XL is not enabled); ignore
      }
      const canfd_frame& kf = rx.frames[i];
      if ((kf.can_id & CAN_ERR_FLAG) != 0) {
        apply_error_frame(kf.can_id, kf.data);
        continue;
      }
      CanFrame& frame = frames[out++];
      frame = CanFrame{};
      frame.extended = (kf.can_id & CAN_EFF_FLAG) != 0;
      frame.rtr = (kf.can_id & CAN_RTR_FLAG) != 0;
      frame.id = kf.can_id & (frame.extended ? CAN_EFF_MASK : CAN_SFF_MASK);
      frame.fd = n == CANFD_MTU;
      frame.brs = frame.fd && (kf.flags & CANFD_BRS) != 0;
      frame.len = std::min<std::uint8_t>(kf.len, frame.fd ? kCanFdMaxLen : kCanMaxLen);
      if (!frame.rtr) {
        std::memcpy(frame.data.data(), kf.data, frame.len);
      }
      frame.timestamp_ns = stamp;
    }
    if (static_cast<std::size_t>(r) < want) {
      break;  // the queue is empty
    }
  }
  status_.count_received(out);
  return out;
}

bool SocketCanChannel::wait_readable(std::chrono::nanoseconds timeout) noexcept {
  pollfd p{fd_socket_, POLLIN, 0};
  const auto ns = std::max<std::int64_t>(timeout.count(), 0);
  const timespec ts{static_cast<time_t>(ns / kNsPerSecond), static_cast<long>(ns % kNsPerSecond)};
  const int r = ppoll(&p, 1, &ts, nullptr);
  if (r < 0) {
    const int err = errno;
    if (err != EINTR) {
      last_errno_.store(err, std::memory_order_relaxed);
    }
    return err == EINTR;  // interrupted: let the caller look
  }
  return r > 0;
}

BusState SocketCanChannel::bus_state() const noexcept {
  return status_.state();
}

std::uint32_t SocketCanChannel::take_errors() noexcept {
  return status_.take_errors();
}

CanCounters SocketCanChannel::counters() const noexcept {
  return status_.counters();
}

}  // namespace teleop::hal
