#include "teleop/hal/can/can_backend.hpp"

#include "teleop/hal/can/socketcan_channel.hpp"

namespace teleop::hal {

std::unique_ptr<CanChannel> make_socketcan_channel(const std::string& interface, bool fd) {
  SocketCanConfig config;
  config.interface = interface;
  config.fd = fd ? CanFdMode::kRequired : CanFdMode::kOff;  // fails naming the fix
  return std::make_unique<SocketCanChannel>(config);
}

}  // namespace teleop::hal
