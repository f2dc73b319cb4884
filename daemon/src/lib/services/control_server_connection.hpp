#pragma once
// One client connection of the control socket server, shared by its I/O
// (control_server_clients.cpp), its request handling (control_server_requests.cpp) and the loop
// commands (control_server_commands.cpp).
#include <chrono>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>

#include "control_peer.hpp"
#include "teleop/daemon/services/control_server.hpp"

namespace teleop::daemon {

struct ControlServer::Connection {
  /// A request line received while an earlier one of this connection is pending, or (`reply`
  /// set) an error reply that must follow the replies to the earlier requests.
  struct Deferred {
    std::string line;
    std::uint64_t stop_seq{0};  // a disengage already put on the stop lane (its sequence number)
    std::string reply;
  };
  int fd{-1};
  std::uint64_t id{0};
  detail::PeerIdentity peer;        // SO_PEERCRED at accept
  std::string who;                  // "pid 4242 uid 1000 (alice)" (resolved on first use)
  std::optional<bool> is_operator;  // resolved on the first commanding request
  std::string in;
  std::string out;
  std::deque<Deferred> deferred;    // lines received while a command of ours is pending
  int pending{0};                   // commands and stops of this connection not yet answered
  Clock::time_point last_active{};  // accept, or the last complete request line or reply
  bool read_closed{false};          // the peer half-closed (EOF): no more polling for input
  bool close_after_flush{false};    // close once `out` is sent (discarding further input)
  bool dead{false};
};

}  // namespace teleop::daemon
