// teleopctl: command-line client of teleopd's control socket (docs/control-interface.md).
//   teleopctl [--socket PATH] [--json] [--timeout MS]
//             status | engage | disengage | fault-reset | force-reset | set-scale K |
//             record start FILE | record stop | fixture axis|region|clear|list ...
// Exit status: 0 done, 1 the daemon refused (error reply), 2 cannot talk to the daemon (no
// connection, no or unreadable reply) or cannot write the output (e.g. a closed pipe).
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <ios>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "teleop/core/error.hpp"
#include "teleop/daemon/exchange/control_wire.hpp"
#include "teleopctl_fixture.hpp"
#include "teleopctl_status.hpp"

namespace teleop::tools {
namespace {

using nlohmann::json;
namespace wire = teleop::daemon::command_name;

constexpr const char* kDefaultSocket = "/run/teleopd/teleopd.sock";
/// The reply timeout of fault-reset [ms]: above the daemon's default reset_timeout_ms (15000).
constexpr int kResetTimeoutMs = 20000;
constexpr std::size_t kMaxReplyBytes = 1U << 20U;  // the daemon's own output bound

/// Failure to reach the daemon (exit status 2).
class ConnectionError : public Error {
 public:
  using Error::Error;
};

/// Sends one request line and returns the reply line.
std::string exchange(const std::string& path, const std::string& request, int timeout_ms) {
  const int fd = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    throw ConnectionError{std::string("socket: ") + std::strerror(errno)};
  }
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  if (path.size() >= sizeof(addr.sun_path)) {
    ::close(fd);
    throw ConnectionError{"socket path too long: " + path};
  }
  std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) != 0) {
    const int err = errno;
    ::close(fd);
    std::string hint;
    if (err == ENOENT || err == ECONNREFUSED) {
      hint = " (is teleopd running? check: systemctl status teleopd)";
    } else if (err == EACCES) {
      hint = " (permission denied: run as root or as a member of the teleopd group)";
    }
    throw ConnectionError{"cannot connect to " + path + ": " + std::strerror(err) + hint};
  }
  const std::string line = request + "\n";
  std::size_t off = 0;
  while (off < line.size()) {
    const ssize_t n = ::send(fd, line.data() + off, line.size() - off, MSG_NOSIGNAL);
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw ConnectionError{std::string("send: ") + std::strerror(err)};
    }
    off += static_cast<std::size_t>(n);
  }
  std::string reply;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    if (const auto pos = reply.find('\n'); pos != std::string::npos) {
      reply.resize(pos);
      break;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                          deadline - std::chrono::steady_clock::now())
                          .count();
    pollfd p{fd, POLLIN, 0};
    const int rc = left > 0 ? ::poll(&p, 1, static_cast<int>(left)) : 0;
    if (rc <= 0) {
      ::close(fd);
      throw ConnectionError{"no reply from teleopd within " + std::to_string(timeout_ms) + " ms"};
    }
    char buf[4096];
    const ssize_t n = ::recv(fd, buf, sizeof(buf), 0);
    if (n <= 0) {
      ::close(fd);
      throw ConnectionError{"teleopd closed the connection without a reply"};
    }
    reply.append(buf, static_cast<std::size_t>(n));
    if (reply.size() > kMaxReplyBytes) {
      ::close(fd);
      throw ConnectionError{"reply from teleopd longer than " + std::to_string(kMaxReplyBytes) +
                            " bytes"};
    }
  }
  ::close(fd);
  return reply;
}

/// Writes all of `text` to standard output; false (errno set) when it cannot (a closed pipe:
/// SIGPIPE is ignored, so that is EPIPE here, not death by signal).
bool write_stdout(const std::string& text) {
  std::size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(STDOUT_FILENO, text.data() + off, text.size() - off);
    if (n < 0) {
      if (errno == EINTR) {
        continue;
      }
      return false;
    }
    off += static_cast<std::size_t>(n);
  }
  return true;
}

/// teleopctl's subcommands and their arguments, as CLI11 parses them.
struct CtlCommands {
  CLI::App* status{nullptr};
  CLI::App* engage{nullptr};
  CLI::App* disengage{nullptr};
  CLI::App* reset{nullptr};
  CLI::App* force_reset{nullptr};
  CLI::App* scale{nullptr};
  CLI::App* rec_start{nullptr};
  CLI::App* rec_stop{nullptr};
  double k{0.0};     ///< set-scale K
  std::string file;  ///< record start FILE
  FixtureCommand fixture;
};

/// Adds the subcommands to `cli`; `c` receives which one was given and its arguments.
void add_commands(CLI::App& cli, CtlCommands& c) {
  cli.require_subcommand(1);
  c.status = cli.add_subcommand(std::string(wire::kStatus),
                                "state, loop statistics, drives, tracking, buses");
  c.engage = cli.add_subcommand(std::string(wire::kEngage),
                                "ready -> following (needs a valid master sample)");
  c.disengage =
      cli.add_subcommand(std::string(wire::kDisengage), "following -> ready (slave holds)");
  c.reset = cli.add_subcommand(std::string(wire::kFaultReset), "fault -> ready (re-anchors)");
  c.force_reset =
      cli.add_subcommand(std::string(wire::kForceReset),
                         "re-enable the master's force output after a force fault (clutch out)");
  c.scale = cli.add_subcommand(std::string(wire::kSetScale),
                               "set the motion scale k of every axis (slave moves 1/k)");
  c.scale->add_option("K", c.k, "scale, " + teleop::daemon::scale_range_text(" .. "))->required();
  auto* record = cli.add_subcommand("record", "start or stop recording telemetry to CSV");
  record->require_subcommand(1);
  c.rec_start = record->add_subcommand("start", "start recording to FILE");
  c.rec_start
      ->add_option("FILE", c.file,
                   "file name in the daemon's recording directory (A-Z a-z 0-9 . _ -)")
      ->required();
  c.rec_stop = record->add_subcommand("stop", "stop recording");
  add_fixture_command(cli, c.fixture);
}

/// The request line's JSON for the parsed subcommand. Throws CLI::ParseError for fixture
/// arguments that are not numbers or too few or many (fixture_request()).
json make_request(const CtlCommands& c) {
  if (*c.status) {
    return {{"cmd", wire::kStatus}};
  }
  if (*c.engage) {
    return {{"cmd", wire::kEngage}};
  }
  if (*c.disengage) {
    return {{"cmd", wire::kDisengage}};
  }
  if (*c.reset) {
    return {{"cmd", wire::kFaultReset}};
  }
  if (*c.force_reset) {
    return {{"cmd", wire::kForceReset}};
  }
  if (*c.scale) {
    return {{"cmd", wire::kSetScale}, {"k", c.k}};
  }
  if (*c.rec_start) {
    return {{"cmd", wire::kRecordStart}, {"file", c.file}};
  }
  if (*c.rec_stop) {
    return {{"cmd", wire::kRecordStop}};
  }
  if (*c.fixture.command) {
    return fixture_request(c.fixture);
  }
  return json();
}

/// Writes the reply to request `cmd` for people (or as is with `as_json`) to `out`, a refusal to
/// `err`. Returns the exit status: 0 done, 1 the daemon refused. Throws json::exception for a
/// reply without the expected members.
int print_reply(const json& reply, const std::string& cmd, bool as_json, const CtlCommands& c,
                std::ostream& out, std::ostream& err) {
  const bool ok = reply.at("ok").get<bool>();
  if (as_json) {
    out << reply.dump(-1, ' ', false, json::error_handler_t::replace) << "\n";
    return ok ? 0 : 1;
  }
  if (!ok) {
    err << "teleopctl: " << cmd << " failed: " << reply.value("error", "unknown error");
    if (reply.contains("state")) {
      err << " (state " << reply.value("state", "?") << ")";
    }
    err << "\n";
    return 1;
  }
  if (*c.status) {
    print_status(reply, out);
  } else if (*c.rec_start) {
    out << "recording to " << reply.value("path", "") << "\n";
  } else if (*c.fixture.list) {
    print_fixtures(reply.at("fixtures"), out);
  } else if (*c.rec_stop) {
    out << "recording stopped: " << reply.value("path", "") << ", "
        << reply.value("rows_written", 0ULL) << " rows, " << reply.value("dropped", 0ULL)
        << " dropped\n";
  } else if (reply.contains("message")) {
    out << cmd << ": " << reply.value("result", "ok") << ", "
        << reply.value("message", std::string()) << "\n";  // "not following (state enabling)"
  } else {
    out << cmd << ": " << reply.value("result", "ok") << ", state " << reply.value("state", "?")
        << "\n";
  }
  return 0;
}

int run(int argc, char** argv) {
  CLI::App cli{"teleopctl - control a running teleopd"};
  const char* env_socket = std::getenv("TELEOPD_SOCKET");  // NOLINT(concurrency-mt-unsafe)
  std::string socket = env_socket != nullptr ? env_socket : kDefaultSocket;
  bool as_json = false;
  int timeout_ms = 3000;
  cli.add_option(
      "-s,--socket", socket,
      "control socket (default: $TELEOPD_SOCKET or " + std::string(kDefaultSocket) + ")");
  cli.add_flag("--json", as_json, "print the daemon's JSON reply as is");
  auto* timeout_option =
      cli.add_option("--timeout", timeout_ms,
                     "reply timeout [ms] (default 3000; fault-reset: 20000, as the daemon waits "
                     "up to control_socket.reset_timeout_ms for the reset's outcome)")
          ->check(CLI::PositiveNumber);
  CtlCommands commands;
  add_commands(cli, commands);
  CLI11_PARSE(cli, argc, argv);

  if (*commands.reset && timeout_option->count() == 0) {
    timeout_ms = kResetTimeoutMs;  // the drive services run before the reset's outcome is known
  }
  json request;
  try {
    request = make_request(commands);
  } catch (const CLI::ParseError& e) {
    return cli.exit(e);  // a usage error naming the argument, as CLI11's own
  }

  std::string reply_text;
  try {
    // `replace`: a FILE argument that is not UTF-8 must not throw; the daemon refuses the name.
    reply_text =
        exchange(socket, request.dump(-1, ' ', false, json::error_handler_t::replace), timeout_ms);
  } catch (const ConnectionError& e) {
    std::cerr << "teleopctl: " << e.what() << "\n";
    return 2;
  }
  std::ostringstream out;
  std::ostringstream err;
  int code = 0;
  try {
    code = print_reply(json::parse(reply_text), request["cmd"].get<std::string>(), as_json,
                       commands, out, err);
  } catch (const json::exception& e) {
    std::cerr << "teleopctl: unreadable reply from teleopd (" << e.what() << "): " << reply_text
              << "\n";
    return 2;
  }
  if (!write_stdout(out.str())) {
    const int e = errno;
    std::cerr << "teleopctl: cannot write the output: " << std::strerror(e) << "\n";
    return 2;
  }
  std::cerr << err.str();
  return code;
}

}  // namespace
}  // namespace teleop::tools

int main(int argc, char** argv) {
  // A reader that goes away (`teleopctl status | head -c 10`) must give exit status 2 with a
  // message, not death by SIGPIPE (141): writes then fail with EPIPE, which is checked.
  if (std::signal(SIGPIPE, SIG_IGN) == SIG_ERR) {
    std::cerr << "teleopctl: cannot ignore SIGPIPE: " << std::strerror(errno) << "\n";
    return 2;
  }
  return teleop::tools::run(argc, argv);
}
