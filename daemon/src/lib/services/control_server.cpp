// Control socket server (see control_server.hpp).
#include "teleop/daemon/services/control_server.hpp"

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

#include "control_peer.hpp"
#include "control_server_connection.hpp"

namespace teleop::daemon {
namespace {

/// Poll timeout while a command or a stop waits for the loop [ms]: a stop is answered within
/// about this of the loop acting on it.
constexpr int kBusyPollMs = 1;
/// Poll timeout otherwise [ms] (idle deadlines may shorten it).
constexpr int kIdlePollMs = 200;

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

ControlServer::ControlServer(ControlServerConfig config, CommandChannel& commands,
                             const hal::Seqlock<StatusSnapshot>& status, Recorder* recorder,
                             StatusExtra extra, LogFn log)
    : config_(std::move(config)),
      commands_(commands),
      status_(status),
      recorder_(recorder),
      extra_(std::move(extra)),
      log_(std::move(log)),
      roles_(std::make_unique<detail::OperatorPolicy>(config_.operator_group,
                                                      config_.daemon_uid.value_or(::geteuid()))) {}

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
  if (!roles_->problem().empty()) {
    log(Severity::kWarning, "control: " + roles_->problem());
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
  ControlServerStats s;
  s.connections = connections_.load();
  s.requests = requests_.load();
  s.errors = errors_.load();
  s.commands_sent = commands_sent_.load();
  s.rejected_clients = rejected_clients_.load();
  s.evicted = evicted_.load();
  s.idle_closed = idle_closed_.load();
  s.refused = refused_.load();
  s.withdrawn = withdrawn_.load();
  s.dropped = dropped_.load();
  s.stops_requested = stops_requested_.load();
  s.poll_iterations = poll_iterations_.load();
  return s;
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

bool ControlServer::busy() const noexcept {
  return in_flight_.has_value() || !queued_.empty() || !stops_.empty();
}

int ControlServer::poll_timeout_ms(Clock::time_point now) const {
  if (busy()) {
    return kBusyPollMs;
  }
  auto timeout = std::chrono::milliseconds(kIdlePollMs);
  for (const auto& c : clients_) {
    if (c->pending == 0) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
          c->last_active + config_.idle_timeout - now);
      timeout = std::min(
          timeout, std::max(left + std::chrono::milliseconds(1), std::chrono::milliseconds(1)));
    }
  }
  return static_cast<int>(timeout.count());
}

void ControlServer::serve_once(std::vector<pollfd>& fds) {
  fds.clear();
  fds.push_back({listen_fd_, POLLIN, 0});
  fds.push_back({wake_fd_, POLLIN, 0});
  for (const auto& c : clients_) {
    // A half-closed peer is not polled for input: its EOF would be readable forever.
    const short in = c->read_closed ? short{0} : short{POLLIN};
    const short events = static_cast<short>(in | (c->out.empty() ? 0 : POLLOUT));
    fds.push_back({c->fd, events, 0});
  }
  const int rc = ::poll(fds.data(), fds.size(), poll_timeout_ms(Clock::now()));
  poll_iterations_.fetch_add(1, std::memory_order_relaxed);
  if (rc < 0 && errno != EINTR) {
    // poll on our own descriptors cannot fail otherwise; do not spin if it ever does.
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return;
  }
  if (rc > 0) {
    // Clients first: their replies and stop requests do not wait behind new connections.
    const std::size_t polled = fds.size() - 2;
    for (std::size_t i = 0; i < polled; ++i) {
      serve_client(*clients_[i], fds[i + 2].revents);
    }
    if ((fds[0].revents & POLLIN) != 0) {
      accept_clients();
    }
  }
  serve_queued_commands();
  close_idle(Clock::now());
  for (auto& c : clients_) {
    const bool drained = c->pending == 0 && c->deferred.empty() && c->out.empty();
    if (c->dead || (drained && (c->close_after_flush || c->read_closed))) {
      close_client(*c);
    }
  }
  std::erase_if(clients_, [](const auto& c) { return c->fd < 0; });
}

}  // namespace teleop::daemon
