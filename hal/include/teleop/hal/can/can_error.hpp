#pragma once
// Typed exception for CAN channel set-up failures (opening an interface), with an errno and a
// message a field engineer can act on.
#include <cstdint>
#include <string>
#include <utility>

#include "teleop/core/error.hpp"

namespace teleop::hal {

/// What went wrong when opening a CAN channel.
enum class CanErrorCode : std::uint8_t {
  kNoKernelSupport,  ///< socket(PF_CAN) failed with EAFNOSUPPORT / CAN_RAW missing
  kNoSuchInterface,  ///< no network interface of that name
  kNotCanInterface,  ///< the interface exists but is not a CAN interface
  kInterfaceDown,    ///< the interface exists but is not up
  kFdNotSupported,   ///< CAN FD required but the interface MTU is not CANFD_MTU (72)
  kInvalidArgument,  ///< bad configuration (name too long, too many filters, ...)
  kSystem            ///< another system call failed (see sys_errno)
};

/// Error opening or configuring a CAN channel.
class CanError : public Error {
 public:
  /// `message` is the full text; `interface` the interface concerned; `sys_errno` 0 when none.
  CanError(CanErrorCode code, std::string interface, int sys_errno, const std::string& message)
      : Error(message), code_(code), interface_(std::move(interface)), sys_errno_(sys_errno) {}

  /// The kind of failure.
  [[nodiscard]] CanErrorCode code() const noexcept { return code_; }
  /// The interface name the error is about.
  [[nodiscard]] const std::string& interface() const noexcept { return interface_; }
  /// errno of the failing system call (0 when not a system-call failure).
  [[nodiscard]] int sys_errno() const noexcept { return sys_errno_; }

 private:
  CanErrorCode code_;
  std::string interface_;
  int sys_errno_;
};

}  // namespace teleop::hal
