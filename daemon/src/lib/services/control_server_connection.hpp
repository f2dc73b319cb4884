#pragma once
// One client connection of the control socket server, shared by its I/O (control_server.cpp) and
// its request handling (control_server_requests.cpp).
#include <cstdint>
#include <deque>
#include <string>

#include "teleop/daemon/control_server.hpp"

namespace teleop::daemon {

struct ControlServer::Connection {
  int fd{-1};
  std::uint64_t id{0};
  std::string in;
  std::string out;
  std::deque<std::string> deferred;  // lines received while a command of ours is pending
  int pending{0};                    // commands of this connection queued or in flight
  bool close_after_flush{false};
  bool dead{false};
};

}  // namespace teleop::daemon
