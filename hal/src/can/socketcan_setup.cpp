// The steps of opening a SocketCanChannel (see socketcan_setup.hpp).
#include "socketcan_setup.hpp"

#include <linux/can.h>
#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <net/if_arp.h>
#include <sys/ioctl.h>
#include <sys/socket.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace teleop::hal::socketcan_setup {
namespace {

constexpr std::size_t kMaxFilters = 512;  // CAN_RAW_FILTER_MAX

constexpr can_err_mask_t kErrorMask = CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_PROT |
                                      CAN_ERR_TRX | CAN_ERR_ACK | CAN_ERR_BUSOFF |
                                      CAN_ERR_BUSERROR | CAN_ERR_RESTARTED | CAN_ERR_CNT;

std::string errno_text(int err) {
  return std::string(std::strerror(err)) + " (errno " + std::to_string(err) + ")";
}

[[noreturn]] void fail(CanErrorCode code, const std::string& ifname, int err,
                       const std::string& what) {
  throw CanError(code, ifname, err, "CAN interface '" + ifname + "': " + what);
}

void set_option(int fd, int level, int option, const void* value, socklen_t size,
                const std::string& ifname, const char* option_name) {
  if (setsockopt(fd, level, option, value, size) != 0) {
    const int err = errno;
    fail(CanErrorCode::kSystem, ifname, err,
         std::string("setsockopt(") + option_name + ") failed: " + errno_text(err));
  }
}

ifreq make_ifreq(const std::string& ifname) noexcept {
  ifreq ifr{};
  std::memcpy(ifr.ifr_name, ifname.c_str(), ifname.size() + 1);
  return ifr;
}

/// Acceptance filters (same semantics as can_filter_matches).
void set_filters(int fd, const SocketCanConfig& config) {
  if (config.filters.empty()) {
    return;
  }
  std::vector<can_filter> kf;
  kf.reserve(config.filters.size());
  for (const CanFilter& f : config.filters) {
    can_filter k{};
    if (f.mask != 0) {
      k.can_id = (f.id & CAN_EFF_MASK) | (f.extended ? CAN_EFF_FLAG : 0U);
      k.can_mask = (f.mask & CAN_EFF_MASK) | CAN_EFF_FLAG;
    }
    kf.push_back(k);
  }
  set_option(fd, SOL_CAN_RAW, CAN_RAW_FILTER, kf.data(),
             static_cast<socklen_t>(kf.size() * sizeof(can_filter)), config.interface,
             "CAN_RAW_FILTER");
}

}  // namespace

void check_config(const SocketCanConfig& config) {
  const std::string& ifname = config.interface;
  if (ifname.empty() || ifname.size() >= IFNAMSIZ) {
    fail(CanErrorCode::kInvalidArgument, ifname, 0, "interface names are 1 to 15 characters long");
  }
  if (config.filters.size() > kMaxFilters) {
    fail(CanErrorCode::kInvalidArgument, ifname, 0,
         std::to_string(config.filters.size()) + " filters given, the kernel takes at most 512");
  }
}

int open_raw_socket(const std::string& ifname) {
  const int fd = socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd >= 0) {
    return fd;
  }
  const int err = errno;
  if (err == EAFNOSUPPORT) {
    throw CanError(CanErrorCode::kNoKernelSupport, ifname, err,
                   "cannot open CAN interface '" + ifname +
                       "': this kernel has no CAN support (PF_CAN, EAFNOSUPPORT): load the can "
                       "and can_raw modules (`modprobe can_raw`) or run the HIL tests in "
                       "user-mode Linux (tests/hil/uml-run)");
  }
  if (err == EPROTONOSUPPORT) {
    throw CanError(CanErrorCode::kNoKernelSupport, ifname, err,
                   "cannot open CAN interface '" + ifname +
                       "': the kernel has PF_CAN but no CAN_RAW protocol: `modprobe can_raw`");
  }
  fail(CanErrorCode::kSystem, ifname, err, "socket(PF_CAN, CAN_RAW) failed: " + errno_text(err));
}

int interface_index(int fd, const std::string& ifname) {
  ifreq ifr = make_ifreq(ifname);
  if (ioctl(fd, SIOCGIFINDEX, &ifr) != 0) {
    const int err = errno;
    if (err == ENODEV) {
      fail(CanErrorCode::kNoSuchInterface, ifname, err,
           "interface '" + ifname + "' not found: create it with `ip link add dev " + ifname +
               " type vcan && ip link set up " + ifname +
               "` (virtual CAN), or for a real controller load its driver and bring it up with "
               "`ip link set " +
               ifname + " up type can bitrate 1000000` (check `ip link show`)");
    }
    fail(CanErrorCode::kSystem, ifname, err, "SIOCGIFINDEX failed: " + errno_text(err));
  }
  return ifr.ifr_ifindex;
}

void check_link(int fd, const SocketCanConfig& config) {
  const std::string& ifname = config.interface;
  ifreq ifr = make_ifreq(ifname);
  if (ioctl(fd, SIOCGIFHWADDR, &ifr) == 0 && ifr.ifr_hwaddr.sa_family != ARPHRD_CAN) {
    fail(CanErrorCode::kNotCanInterface, ifname, 0,
         "'" + ifname + "' is not a CAN interface (link type " +
             std::to_string(ifr.ifr_hwaddr.sa_family) + "); see `ip -details link show " + ifname +
             "`");
  }
  ifr = make_ifreq(ifname);
  if (ioctl(fd, SIOCGIFFLAGS, &ifr) != 0) {
    const int err = errno;
    fail(CanErrorCode::kSystem, ifname, err, "SIOCGIFFLAGS failed: " + errno_text(err));
  }
  if (config.require_up && (ifr.ifr_flags & IFF_UP) == 0) {
    fail(CanErrorCode::kInterfaceDown, ifname, 0,
         "interface is down: bring it up with `ip link set up " + ifname +
             "` (real CAN: `ip link set " + ifname + " up type can bitrate <bit/s>`)");
  }
}

int interface_mtu(int fd, const std::string& ifname) {
  ifreq ifr = make_ifreq(ifname);
  if (ioctl(fd, SIOCGIFMTU, &ifr) != 0) {
    const int err = errno;
    fail(CanErrorCode::kSystem, ifname, err, "SIOCGIFMTU failed: " + errno_text(err));
  }
  return ifr.ifr_mtu;
}

bool use_fd_frames(const SocketCanConfig& config, int mtu) {
  const bool fd_capable = mtu == static_cast<int>(CANFD_MTU);
  if (config.fd == CanFdMode::kRequired && !fd_capable) {
    const std::string& ifname = config.interface;
    fail(CanErrorCode::kFdNotSupported, ifname, 0,
         "CAN FD required but the interface MTU is " + std::to_string(mtu) +
             " (CAN FD needs 72): `ip link set " + ifname + " mtu 72` (vcan) or `ip link set " +
             ifname + " type can bitrate <b> dbitrate <b> fd on` (real CAN)");
  }
  return config.fd != CanFdMode::kOff && fd_capable;
}

void set_options(int fd, const SocketCanConfig& config, bool fd_frames) {
  const std::string& ifname = config.interface;
  set_filters(fd, config);
  const can_err_mask_t err_mask = kErrorMask;
  set_option(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &err_mask, sizeof(err_mask), ifname,
             "CAN_RAW_ERR_FILTER");
  const int on = 1;
  if (fd_frames) {
    set_option(fd, SOL_CAN_RAW, CAN_RAW_FD_FRAMES, &on, sizeof(on), ifname, "CAN_RAW_FD_FRAMES");
  }
  set_option(fd, SOL_SOCKET, SO_TIMESTAMPNS, &on, sizeof(on), ifname, "SO_TIMESTAMPNS");
  set_option(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof(on), ifname, "SO_RXQ_OVFL");
  if (config.send_buffer_bytes > 0) {
    set_option(fd, SOL_SOCKET, SO_SNDBUF, &config.send_buffer_bytes, sizeof(int), ifname,
               "SO_SNDBUF");
  }
  if (config.receive_buffer_bytes > 0) {
    set_option(fd, SOL_SOCKET, SO_RCVBUF, &config.receive_buffer_bytes, sizeof(int), ifname,
               "SO_RCVBUF");
  }
}

void bind_to(int fd, int ifindex, const std::string& ifname) {
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = ifindex;
  if (bind(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    fail(err == ENODEV ? CanErrorCode::kNoSuchInterface : CanErrorCode::kSystem, ifname, err,
         "bind failed: " + errno_text(err));
  }
}

}  // namespace teleop::hal::socketcan_setup
