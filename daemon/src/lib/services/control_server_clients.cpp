// Control socket server: the connections. Accepting (every connection is accepted, then room is
// made by evicting the longest-idle one without pending work, so a stop request always gets in),
// per-peer limits, idle timeouts, half-closed peers, line framing and output (see
// control_server.hpp).
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <map>

#include "control_peer.hpp"
#include "control_server_connection.hpp"

namespace teleop::daemon {
namespace {

constexpr std::size_t kMaxOutputBytes = 1U << 20U;  // a client that does not read is dropped
constexpr std::size_t kMaxDeferredLines = 64;       // requests queued behind a pending command
constexpr int kMaxAcceptsPerWake = 64;              // then the clients are served again

}  // namespace

void ControlServer::log(Severity severity, const std::string& text) const {
  if (!log_) {
    return;
  }
  try {
    log_(severity, text);
  } catch (const std::exception&) {
    // The journal is not the server's to fix; the reply to the client still goes out.
  }
}

const std::string& ControlServer::who(Connection& c) {
  if (c.who.empty()) {
    c.who = roles_->describe(c.peer);
  }
  return c.who;
}

void ControlServer::serve_client(Connection& c, short revents) noexcept {
  try {
    if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0 && !c.read_closed) {
      read_client(c);
    }
    if ((revents & (POLLHUP | POLLERR)) != 0 && c.read_closed) {
      // Closed both ways (a half-close shows as EOF without POLLHUP): no reply can reach it, and
      // POLLHUP would wake every poll; what it left pending is withdrawn.
      c.dead = true;
    }
    if (!c.dead && (revents & POLLOUT) != 0) {
      flush_client(c);
    }
  } catch (const std::exception& e) {
    // Whatever this client sent, it ends only its own connection.
    errors_.fetch_add(1);
    try {
      c.out += error_reply(std::string("internal error serving this connection: ") + e.what());
      flush_client(c);
    } catch (const std::exception&) {
      // nothing more to tell it
    }
    c.dead = true;
  }
}

void ControlServer::accept_clients() {
  for (int i = 0; i < kMaxAcceptsPerWake; ++i) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      return;  // EAGAIN (no more), or a transient error such as ECONNABORTED / EMFILE
    }
    connections_.fetch_add(1);
    auto owned = std::make_unique<Connection>();
    Connection& c = *owned;
    c.fd = fd;
    c.id = next_connection_id_++;
    c.peer = detail::read_peer_identity(fd);
    c.last_active = Clock::now();
    clients_.push_back(std::move(owned));
    // What it sent already (a teleopctl writes its request right after connect()) is read
    // before room is made, so a disengage in it is on the stop lane and keeps it from eviction.
    serve_client(c, POLLIN);
    if (!admit(c)) {
      rejected_clients_.fetch_add(1);
      log(Severity::kWarning, "control: connection from " + who(c) + " refused: every one of the " +
                                  std::to_string(clients_.size() - 1) +
                                  " connections has pending work");
      const std::string msg =
          error_reply("too many clients (max " + std::to_string(config_.max_clients) + ")");
      (void)::send(fd, msg.data(), msg.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      c.dead = true;
    }
  }
}

ControlServer::Connection* ControlServer::eviction_candidate(const Connection* fresh,
                                                             std::optional<uid_t> uid) {
  std::map<uid_t, std::size_t> per_uid;
  for (const auto& c : clients_) {
    if (c->fd >= 0 && !c->dead) {
      ++per_uid[c->peer.uid];
    }
  }
  Connection* best = nullptr;
  for (const auto& c : clients_) {
    if (c.get() == fresh || c->fd < 0 || c->dead || c->pending > 0 || !c->deferred.empty() ||
        (uid && c->peer.uid != *uid)) {
      continue;
    }
    if (best == nullptr) {
      best = c.get();
      continue;
    }
    // The peer holding the most connections first, then the longest idle.
    const std::size_t mine = per_uid[c->peer.uid];
    const std::size_t theirs = per_uid[best->peer.uid];
    if (mine > theirs || (mine == theirs && c->last_active < best->last_active)) {
      best = c.get();
    }
  }
  return best;
}

bool ControlServer::admit(Connection& fresh) {
  const auto live = [this](std::optional<uid_t> uid) {
    return static_cast<std::size_t>(std::count_if(
        clients_.begin(), clients_.end(),
        [&](const auto& c) { return c->fd >= 0 && !c->dead && (!uid || c->peer.uid == *uid); }));
  };
  const auto evict = [this](Connection& victim, const std::string& why) {
    evicted_.fetch_add(1);
    const auto idle_ms =
        std::chrono::duration_cast<std::chrono::milliseconds>(Clock::now() - victim.last_active)
            .count();
    log(Severity::kWarning, "control: evicted the connection of " + who(victim) + " (idle " +
                                std::to_string(idle_ms) + " ms): " + why);
    reply(victim, error_reply("connection closed to make room: " + why));
    victim.dead = true;
  };
  if (fresh.peer.known && live(fresh.peer.uid) > config_.max_clients_per_peer) {
    Connection* victim = eviction_candidate(&fresh, fresh.peer.uid);
    if (victim == nullptr) {
      if (fresh.pending == 0) {
        return false;
      }
    } else {
      evict(*victim, "uid " + std::to_string(fresh.peer.uid) + " holds more than " +
                         std::to_string(config_.max_clients_per_peer) +
                         " connections (control_socket.max_clients_per_peer)");
    }
  }
  if (live(std::nullopt) > config_.max_clients) {
    Connection* victim = eviction_candidate(&fresh, std::nullopt);
    if (victim == nullptr) {
      return fresh.pending > 0;  // a stop in flight is answered even over the limit
    }
    evict(*victim, "more than " + std::to_string(config_.max_clients) +
                       " clients (control_socket.max_clients) and this one was the longest idle");
  }
  return true;
}

void ControlServer::close_idle(Clock::time_point now) {
  for (auto& c : clients_) {
    if (c->fd < 0 || c->dead || c->pending > 0 || !c->deferred.empty() ||
        now - c->last_active < config_.idle_timeout) {
      continue;
    }
    idle_closed_.fetch_add(1);
    const std::string ms = std::to_string(config_.idle_timeout.count());
    log(Severity::kInfo, "control: closed the connection of " + who(*c) +
                             ": no complete request for " + ms +
                             " ms (control_socket.idle_timeout_ms)");
    reply(*c, error_reply("connection closed: no complete request for " + ms +
                          " ms (control_socket.idle_timeout_ms)"));
    c->dead = true;
  }
}

void ControlServer::read_client(Connection& c) {
  std::array<char, 4096> buf{};
  for (;;) {
    const ssize_t n = ::recv(c.fd, buf.data(), buf.size(), 0);
    if (n == 0) {
      // The peer closed its side: answer what it asked (a partial last line is no request),
      // then close; its descriptor is not polled for input any more.
      c.read_closed = true;
      c.in.clear();
      return;
    }
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        c.dead = true;
      }
      return;
    }
    if (c.close_after_flush) {
      continue;  // discarding the rest of an oversized request
    }
    c.in.append(buf.data(), static_cast<std::size_t>(n));
    std::size_t pos = 0;
    while (!c.close_after_flush && (pos = c.in.find('\n')) != std::string::npos) {
      std::string line = c.in.substr(0, pos);
      c.in.erase(0, pos + 1);
      take_line(c, std::move(line));
    }
    if (!c.close_after_flush && c.in.size() > config_.max_request_bytes) {
      errors_.fetch_add(1);
      close_with(c, error_reply("request longer than " + std::to_string(config_.max_request_bytes) +
                                " bytes"));
    }
  }
}

void ControlServer::take_line(Connection& c, std::string line) {
  if (!line.empty() && line.back() == '\r') {
    line.pop_back();
  }
  if (line.size() > config_.max_request_bytes) {
    errors_.fetch_add(1);
    close_with(c, error_reply("request longer than " + std::to_string(config_.max_request_bytes) +
                              " bytes"));
    return;
  }
  if (line.empty()) {
    return;
  }
  c.last_active = Clock::now();
  if (c.pending == 0) {
    handle_line(c, line);
    return;
  }
  if (c.deferred.size() >= kMaxDeferredLines) {
    errors_.fetch_add(1);
    close_with(c, error_reply("more than " + std::to_string(kMaxDeferredLines) +
                              " requests sent while a command is pending; wait for replies"));
    return;
  }
  // A disengage behind a pending command acts now; only its reply keeps the request order.
  std::uint64_t stop_seq = 0;
  try {
    if (parse_control_request(line).kind == RequestKind::kDisengage && commands_.accepting()) {
      stop_seq = commands_.request_stop();
      stops_requested_.fetch_add(1);
    }
  } catch (const std::exception&) {
    // Answered (with the parse error) in its turn.
  }
  c.deferred.push_back({std::move(line), stop_seq, {}});
}

void ControlServer::close_with(Connection& c, const std::string& reason) {
  // In request order: after the replies to what it asked before.
  if (c.pending == 0 && c.deferred.empty()) {
    reply(c, reason);
  } else {
    c.deferred.push_back({"", 0, reason});
  }
  c.close_after_flush = true;  // the rest of its input is discarded
  c.in.clear();
}

ControlServer::Connection* ControlServer::find(std::uint64_t id) {
  for (auto& c : clients_) {
    if (c->id == id && c->fd >= 0) {
      return c.get();
    }
  }
  return nullptr;
}

void ControlServer::reply(Connection& c, const std::string& line) {
  if (c.out.size() + line.size() > kMaxOutputBytes) {
    c.dead = true;  // not reading its replies
    return;
  }
  c.out += line;
  flush_client(c);
}

void ControlServer::flush_client(Connection& c) {
  while (!c.out.empty()) {
    const ssize_t n = ::send(c.fd, c.out.data(), c.out.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n < 0) {
      if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        c.dead = true;
      }
      return;
    }
    c.out.erase(0, static_cast<std::size_t>(n));
  }
}

void ControlServer::close_client(Connection& c) {
  if (c.fd >= 0) {
    ::close(c.fd);
    c.fd = -1;
  }
}

}  // namespace teleop::daemon
