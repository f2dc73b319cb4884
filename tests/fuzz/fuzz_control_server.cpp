// Fuzz target: the control server's line framing with several clients. The input is decoded into
// a sequence of operations on up to 8 client connections of one ControlServer (with the tests'
// FakeLoop on the loop's end, a socket in a temporary directory):
//   header byte h: client = h & 7; op = (h >> 3) & 3: 0, 1 send a chunk of the next byte's value
//   in bytes (as many as are left), 2 half-close (shutdown SHUT_WR), 3 close.
// Then every client still open half-closes and reads until the server closes it.
// Invariants: no crash; every reply is one whole line holding a JSON object with a boolean "ok";
// each complete request line of a client that did not close gets exactly one reply, unless the
// server closed the connection for a stated reason (its last reply says why), and then no more
// replies than lines plus that one; the server closes every half-closed connection once it has
// answered (no hang).
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fake_loop.hpp"
#include "fuzz_check.hpp"
#include "teleop/daemon/services/control_server.hpp"

namespace {

using nlohmann::json;
namespace td = teleop::daemon;

constexpr std::size_t kClients = 8;
constexpr std::size_t kMaxRequestBytes = 512;  // small, so that oversized lines are reachable
constexpr auto kDrainTimeout = std::chrono::seconds(10);

struct Rig {
  td::FakeLoop loop;
  std::string path;
  std::unique_ptr<td::ControlServer> server;
  Rig() {
    std::array<char, 64> dir{};
    std::strcpy(dir.data(), "/tmp/teleop-fuzz-ctl-XXXXXX");
    FUZZ_CHECK(::mkdtemp(dir.data()) != nullptr, "a temporary directory for the socket");
    path = std::string(dir.data()) + "/s.sock";
    td::ControlServerConfig cfg;
    cfg.socket_path = path;
    cfg.max_request_bytes = kMaxRequestBytes;
    cfg.max_clients = 64;  // connections of the previous input may still be closing
    cfg.max_clients_per_peer = 64;
    cfg.ack_timeout = std::chrono::milliseconds(200);
    cfg.idle_timeout = std::chrono::minutes(1);
    server = std::make_unique<td::ControlServer>(cfg, loop.commands(), loop.status(), nullptr);
    server->start();
  }
};

struct Client {
  int fd{-1};
  bool write_closed{false};
  bool closed{false};
  std::string sent;     // every byte sent
  std::string replies;  // every byte received
  bool eof{false};
};

int connect_to(const std::string& path) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  FUZZ_CHECK(fd >= 0, "a client socket");
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  FUZZ_CHECK(::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0,
             "the server accepts a connection");
  return fd;
}

/// Reads what is there (waiting up to `timeout_ms` for the first bytes); sets eof.
void receive(Client& c, int timeout_ms) {
  pollfd p{c.fd, POLLIN, 0};
  while (!c.eof && ::poll(&p, 1, timeout_ms) > 0) {
    std::array<char, 65536> buf{};
    const ssize_t n = ::recv(c.fd, buf.data(), buf.size(), MSG_DONTWAIT);
    if (n <= 0) {
      c.eof = n == 0 || (errno != EAGAIN && errno != EINTR);
      return;
    }
    c.replies.append(buf.data(), static_cast<std::size_t>(n));
    timeout_ms = 0;
  }
}

void send_chunk(Client& c, const std::uint8_t* data, std::size_t size) {
  std::size_t off = 0;
  while (off < size && !c.eof) {
    const ssize_t n = ::send(c.fd, data + off, size - off, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n > 0) {
      c.sent.append(reinterpret_cast<const char*>(data) + off, static_cast<std::size_t>(n));
      off += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EAGAIN) {
      receive(c, 5);  // the server is writing replies we have not read
    } else {
      return;  // the server closed on us (a stated reason, checked at the end)
    }
  }
}

/// Complete request lines the server answers (non-empty after one trailing '\r' is dropped).
std::size_t request_lines(const std::string& sent) {
  std::size_t lines = 0;
  std::size_t start = 0;
  std::size_t nl = 0;
  while ((nl = sent.find('\n', start)) != std::string::npos) {
    std::size_t len = nl - start;
    if (len > 0 && sent[nl - 1] == '\r') {
      --len;
    }
    lines += len > 0 ? 1 : 0;
    start = nl + 1;
  }
  return lines;
}

bool states_a_reason(const json& reply) {
  const std::string error = reply.value("error", "");
  return reply.value("ok", true) == false &&
         (error.find("request longer than") != std::string::npos ||
          error.find("requests sent while a command is pending") != std::string::npos ||
          error.find("connection closed") != std::string::npos);
}

void check_client(const Client& c) {
  std::vector<json> replies;
  std::size_t start = 0;
  std::size_t nl = 0;
  while ((nl = c.replies.find('\n', start)) != std::string::npos) {
    const std::string line = c.replies.substr(start, nl - start);
    json reply;
    try {
      reply = json::parse(line);
    } catch (const json::exception& e) {
      FUZZ_CHECK(false, "a reply is JSON (" + std::string(e.what()) + "): " + line);
    }
    FUZZ_CHECK(reply.is_object() && reply.contains("ok") && reply["ok"].is_boolean(),
               "a reply is an object with a boolean ok: " + line);
    replies.push_back(std::move(reply));
    start = nl + 1;
  }
  FUZZ_CHECK(start == c.replies.size(),
             "the server sent a partial line: " + c.replies.substr(start));
  const std::size_t expected = request_lines(c.sent);
  if (!replies.empty() && states_a_reason(replies.back())) {
    FUZZ_CHECK(replies.size() <= expected + 1, std::to_string(replies.size()) + " replies to " +
                                                   std::to_string(expected) +
                                                   " requests on a connection closed for a reason");
  } else {
    FUZZ_CHECK(replies.size() == expected, std::to_string(replies.size()) + " replies to " +
                                               std::to_string(expected) + " request lines");
  }
}

}  // namespace

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Rig* rig = new Rig();  // one server for the whole run (reachable: not a leak)
  std::array<Client, kClients> clients{};
  std::size_t i = 0;
  while (i < size) {
    const std::uint8_t h = data[i++];
    Client& c = clients.at(h & 7U);
    if (c.closed) {
      continue;
    }
    if (c.fd < 0) {
      c.fd = connect_to(rig->path);
    }
    const unsigned op = (h >> 3U) & 3U;
    if (op <= 1) {
      const std::size_t n = i < size ? std::min<std::size_t>(data[i], size - i - 1) : 0;
      if (i < size) {
        ++i;
      }
      if (!c.write_closed) {
        send_chunk(c, data + i, n);
      }
      i += n;
      receive(c, 0);
    } else if (op == 2) {
      (void)::shutdown(c.fd, SHUT_WR);
      c.write_closed = true;
    } else {
      ::close(c.fd);
      c.closed = true;
    }
  }
  const auto until = std::chrono::steady_clock::now() + kDrainTimeout;
  for (Client& c : clients) {
    if (c.fd < 0 || c.closed) {
      continue;
    }
    (void)::shutdown(c.fd, SHUT_WR);
    while (!c.eof) {
      FUZZ_CHECK(std::chrono::steady_clock::now() < until,
                 "the server closes a half-closed connection once it has answered it");
      receive(c, 50);
    }
    check_client(c);
    ::close(c.fd);
  }
  return 0;
}
