// Control socket server (see control_server.hpp).
#include "teleop/daemon/control_server.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "control_server_connection.hpp"

namespace teleop::daemon {
namespace {

constexpr std::size_t kMaxOutputBytes = 1U << 20U;  // a client that does not read is dropped
constexpr std::size_t kMaxDeferredLines = 64;       // requests queued behind a pending command

std::string errno_text(int err) {
  return std::strerror(err);  // NOLINT(concurrency-mt-unsafe)
}

sockaddr_un make_address(const std::string& path) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.empty() || path.size() >= sizeof(addr.sun_path)) {
    throw ControlServerError("control socket path '" + path + "' must be 1.." +
                             std::to_string(sizeof(addr.sun_path) - 1) + " characters");
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  return addr;
}

}  // namespace

ControlServer::ControlServer(ControlServerConfig config, ControlCommandRing& commands,
                             const hal::Seqlock<StatusSnapshot>& status, Recorder* recorder,
                             StatusExtra extra)
    : config_(std::move(config)),
      commands_(commands),
      status_(status),
      recorder_(recorder),
      extra_(std::move(extra)) {}

ControlServer::~ControlServer() {
  stop();
}

void ControlServer::start() {
  if (running_.load()) {
    return;
  }
  const sockaddr_un addr = make_address(config_.socket_path);
  const std::filesystem::path dir = std::filesystem::path(config_.socket_path).parent_path();
  std::error_code ec;
  if (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
    throw ControlServerError("control socket directory " + dir.string() +
                             " does not exist (under systemd, RuntimeDirectory=teleopd creates "
                             "/run/teleopd)");
  }
  struct stat st {};
  if (::lstat(config_.socket_path.c_str(), &st) == 0) {
    if (!S_ISSOCK(st.st_mode)) {
      throw ControlServerError("control socket path " + config_.socket_path +
                               " exists and is not a socket; remove it or choose another path");
    }
    const int probe = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (probe >= 0) {
      const int rc = ::connect(probe, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr));
      ::close(probe);
      if (rc == 0) {
        throw ControlServerError("another process is serving " + config_.socket_path +
                                 " (is teleopd already running?)");
      }
    }
    if (::unlink(config_.socket_path.c_str()) != 0) {
      throw ControlServerError("cannot remove stale socket " + config_.socket_path + ": " +
                               errno_text(errno));
    }
  }
  listen_fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (listen_fd_ < 0) {
    throw ControlServerError("control socket: socket(AF_UNIX): " + errno_text(errno));
  }
  if (::bind(listen_fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    throw ControlServerError("control socket: bind " + config_.socket_path + ": " +
                             errno_text(err));
  }
  // Nobody can connect before listen(), so setting the mode here has no race.
  if (::chmod(config_.socket_path.c_str(), config_.mode) != 0 || ::listen(listen_fd_, 16) != 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    ::unlink(config_.socket_path.c_str());
    throw ControlServerError("control socket " + config_.socket_path + ": " + errno_text(err));
  }
  wake_fd_ = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (wake_fd_ < 0) {
    const int err = errno;
    ::close(listen_fd_);
    listen_fd_ = -1;
    ::unlink(config_.socket_path.c_str());
    throw ControlServerError("control socket: eventfd: " + errno_text(err));
  }
  running_.store(true);
  thread_ = std::thread([this] { run(); });
}

void ControlServer::stop() {
  if (running_.exchange(false)) {
    const std::uint64_t one = 1;
    if (::write(wake_fd_, &one, sizeof(one)) < 0) {
      // The thread also wakes every 200 ms on its own; nothing else to do.
    }
    thread_.join();
  }
  for (auto& c : clients_) {
    ::close(c->fd);
  }
  clients_.clear();
  if (listen_fd_ >= 0) {
    ::close(listen_fd_);
    listen_fd_ = -1;
    ::unlink(config_.socket_path.c_str());
  }
  if (wake_fd_ >= 0) {
    ::close(wake_fd_);
    wake_fd_ = -1;
  }
}

ControlServerStats ControlServer::stats() const noexcept {
  return {connections_.load(), requests_.load(), errors_.load(), commands_sent_.load(),
          rejected_clients_.load()};
}

void ControlServer::run() {
  std::vector<pollfd> fds;
  while (running_.load()) {
    try {
      serve_once(fds);
    } catch (const std::exception&) {
      // Not from one client (those are caught in serve_client), e.g. memory exhausted while
      // building the poll set: count it and keep serving; the thread must not end.
      errors_.fetch_add(1);
    }
  }
}

void ControlServer::serve_once(std::vector<pollfd>& fds) {
  fds.clear();
  fds.push_back({listen_fd_, POLLIN, 0});
  fds.push_back({wake_fd_, POLLIN, 0});
  for (const auto& c : clients_) {
    const short events = static_cast<short>(POLLIN | (c->out.empty() ? 0 : POLLOUT));
    fds.push_back({c->fd, events, 0});
  }
  const bool busy = in_flight_.has_value() || !queued_.empty();
  const int rc = ::poll(fds.data(), fds.size(), busy ? 2 : 200);
  if (rc < 0 && errno != EINTR) {
    // poll on our own descriptors cannot fail otherwise; do not spin if it ever does.
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return;
  }
  if (rc > 0) {
    if ((fds[0].revents & POLLIN) != 0) {
      accept_clients();
    }
    for (std::size_t i = 2; i < fds.size(); ++i) {
      serve_client(*clients_[i - 2], fds[i].revents);
    }
  }
  serve_queued_commands();
  for (auto& c : clients_) {
    if (c->dead || (c->close_after_flush && c->out.empty())) {
      close_client(*c);
    }
  }
  std::erase_if(clients_, [](const auto& c) { return c->fd < 0; });
}

void ControlServer::serve_client(Connection& c, short revents) noexcept {
  try {
    if ((revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
      read_client(c);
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
  for (;;) {
    const int fd = ::accept4(listen_fd_, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      return;  // EAGAIN (no more), or a transient error such as ECONNABORTED / EMFILE
    }
    if (clients_.size() >= config_.max_clients) {
      rejected_clients_.fetch_add(1);
      const std::string msg =
          error_reply("too many clients (max " + std::to_string(config_.max_clients) + ")");
      (void)::send(fd, msg.data(), msg.size(), MSG_NOSIGNAL | MSG_DONTWAIT);
      ::close(fd);
      continue;
    }
    connections_.fetch_add(1);
    auto c = std::make_unique<Connection>();
    c->fd = fd;
    c->id = next_connection_id_++;
    clients_.push_back(std::move(c));
  }
}

void ControlServer::read_client(Connection& c) {
  std::array<char, 4096> buf{};
  for (;;) {
    const ssize_t n = ::recv(c.fd, buf.data(), buf.size(), 0);
    if (n == 0) {
      c.close_after_flush = true;  // peer closed its side; answer what we have
      if (c.pending == 0) {
        c.dead = c.out.empty();
      }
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
    while ((pos = c.in.find('\n')) != std::string::npos) {
      std::string line = c.in.substr(0, pos);
      c.in.erase(0, pos + 1);
      if (!line.empty() && line.back() == '\r') {
        line.pop_back();
      }
      if (line.size() > config_.max_request_bytes) {
        errors_.fetch_add(1);
        reply(c, error_reply("request longer than " + std::to_string(config_.max_request_bytes) +
                             " bytes"));
        c.close_after_flush = true;
        c.in.clear();
        return;
      }
      if (line.empty()) {
        continue;
      }
      if (c.pending > 0) {
        if (c.deferred.size() >= kMaxDeferredLines) {
          errors_.fetch_add(1);
          reply(c, error_reply("more than " + std::to_string(kMaxDeferredLines) +
                               " requests sent while a command is pending; wait for replies"));
          c.close_after_flush = true;
          c.in.clear();
          return;
        }
        c.deferred.push_back(std::move(line));
      } else {
        handle_line(c, line);
      }
    }
    if (c.in.size() > config_.max_request_bytes) {
      errors_.fetch_add(1);
      reply(c, error_reply("request longer than " + std::to_string(config_.max_request_bytes) +
                           " bytes"));
      c.close_after_flush = true;
      c.in.clear();
    }
  }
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
