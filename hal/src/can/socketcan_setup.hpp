#pragma once
// The steps of opening a SocketCanChannel (socketcan_channel.cpp): checking the configuration,
// opening the raw socket, looking the interface up and checking it, setting the socket options and
// binding. Each throws CanError naming the interface and what to do. Not real-time (set-up only).
#include <string>

#include "teleop/hal/can/socketcan_channel.hpp"

namespace teleop::hal::socketcan_setup {

/// Throws kInvalidArgument for an interface name that is not 1..15 characters or more than 512
/// filters (CAN_RAW_FILTER_MAX), before any system call.
void check_config(const SocketCanConfig& config);

/// A non-blocking, close-on-exec PF_CAN / CAN_RAW socket; kNoKernelSupport when the kernel has no
/// CAN (or no CAN_RAW), kSystem otherwise.
[[nodiscard]] int open_raw_socket(const std::string& ifname);

/// The interface's index (SIOCGIFINDEX); kNoSuchInterface naming how to create it.
[[nodiscard]] int interface_index(int fd, const std::string& ifname);

/// Throws kNotCanInterface for another link type (SIOCGIFHWADDR), kInterfaceDown when
/// `config.require_up` and the interface is down (SIOCGIFFLAGS).
void check_link(int fd, const SocketCanConfig& config);

/// The interface's MTU (SIOCGIFMTU): CAN_MTU (16) or CANFD_MTU (72) [bytes].
[[nodiscard]] int interface_mtu(int fd, const std::string& ifname);

/// Whether to send and receive CAN FD frames: `config.fd` allows it and the interface takes them
/// (`mtu` 72); kFdNotSupported when CAN FD is required and the interface does not take it.
[[nodiscard]] bool use_fd_frames(const SocketCanConfig& config, int mtu);

/// Acceptance filters, the error frame mask, CAN FD frames when `fd_frames`, receive time stamps,
/// the queue overflow counter and the buffer sizes of `config`.
void set_options(int fd, const SocketCanConfig& config, bool fd_frames);

/// Binds the socket to the interface `ifindex`.
void bind_to(int fd, int ifindex, const std::string& ifname);

}  // namespace teleop::hal::socketcan_setup
