#pragma once
// Test helper: a blocking line-oriented client of the control socket.
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstring>
#include <optional>
#include <stdexcept>
#include <string>

namespace teleop::test {

/// Connects to a Unix stream socket; sends lines and reads reply lines.
class ControlClient {
 public:
  explicit ControlClient(const std::string& path) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
    if (fd_ < 0 || ::connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
      throw std::runtime_error("connect " + path + ": " + std::strerror(errno));
    }
  }
  ~ControlClient() { ::close(fd_); }
  ControlClient(const ControlClient&) = delete;
  ControlClient& operator=(const ControlClient&) = delete;

  /// Sends `data` as is.
  void send_raw(const std::string& data) const {
    std::size_t off = 0;
    while (off < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + off, data.size() - off, MSG_NOSIGNAL);
      if (n <= 0) {
        return;  // the server may have closed on us (oversized request)
      }
      off += static_cast<std::size_t>(n);
    }
  }
  /// Reads one line (without '\n') within `timeout_ms`; nullopt on timeout or EOF.
  std::optional<std::string> read_line(int timeout_ms = 2000) {
    for (;;) {
      if (const auto pos = buf_.find('\n'); pos != std::string::npos) {
        std::string line = buf_.substr(0, pos);
        buf_.erase(0, pos + 1);
        return line;
      }
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, timeout_ms) <= 0) {
        return std::nullopt;
      }
      char tmp[4096];
      const ssize_t n = ::recv(fd_, tmp, sizeof(tmp), 0);
      if (n <= 0) {
        return std::nullopt;
      }
      buf_.append(tmp, static_cast<std::size_t>(n));
    }
  }
  /// Half-closes: the server sees EOF on its side, replies can still come.
  void shutdown_write() const { (void)::shutdown(fd_, SHUT_WR); }
  /// send_raw(line + '\n') then read_line().
  std::optional<std::string> request(const std::string& line, int timeout_ms = 2000) {
    send_raw(line + "\n");
    return read_line(timeout_ms);
  }

 private:
  int fd_{-1};
  std::string buf_;
};

}  // namespace teleop::test
