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
#include <array>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iomanip>
#include <ios>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "teleop/core/error.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/daemon/exchange/control_wire.hpp"
#include "teleopctl_fixture.hpp"
#include "teleopctl_losses.hpp"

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

/// `v` with `digits` decimals (digits < 0: the shortest general form of every message).
std::string num(double v, int digits) {
  return digits >= 0 ? teleop::format_fixed(v, digits) : teleop::format_number(v);
}

std::string timing(const json& t) {
  return num(t.value("p50_us", 0.0), 1) + " / " + num(t.value("p99_us", 0.0), 1) + " / " +
         num(t.value("max_us", 0.0), 1) + " us";
}

void print_status(const json& reply, std::ostream& out) {
  const json& s = reply.at("status");
  out << "state:        " << s.value("state", "?");
  if (const std::string reason = s.value("reason", ""); !reason.empty()) {
    out << " (" << reason << ")";
  }
  out << "\n";
  out << "scale k:      " << num(s.value("scale_k", 0.0), -1)
      << "    clutch: " << (s.value("clutch_engaged", false) ? "engaged" : "out")
      << "    master: " << (s.value("master_valid", false) ? "valid" : "not valid");
  if (s.contains("master")) {
    const json& m = s.at("master");
    const std::string st = m.value("status", "");
    if (!st.empty() && st != "ok") {
      out << " (" << st << ")";
    }
    if (const std::string msg = m.value("message", ""); !msg.empty()) {
      out << "\n  master:     " << msg;
    }
  }
  out << "\n";
  const json& loop = s.at("loop");
  out << "loop:         " << loop.value("cycles", 0ULL) << " cycles, "
      << loop.value("overruns", 0ULL) << " overruns, period "
      << num(loop.value("period_us", 0.0), 0) << " us, " << loop.value("stalls", 0ULL)
      << " stalls (longest " << num(loop.value("longest_stall_ms", 0.0), 1) << " ms)\n";
  out << "  wake-up     p50 / p99 / max " << timing(loop.at("wake_latency")) << "\n";
  out << "  compute     p50 / p99 / max " << timing(loop.at("compute")) << "\n";
  if (loop.contains("sample_age")) {
    out << "  sample age  p50 / p99 / max " << timing(loop.at("sample_age"))
        << " (master sample to the targets on the bus)\n";
  }
  const json& e = s.at("tracking_error");
  if (e.contains("hand")) {
    const json& h = e.at("hand");
    out << "vs the hand:  measured rms " << num(h.value("measured_rms_m", 0.0) * 1e3, 3)
        << " mm, max " << num(h.value("measured_max_m", 0.0) * 1e3, 3) << " mm (settled "
        << num(h.value("measured_settled_max_m", 0.0) * 1e3, 3) << " mm); commanded rms "
        << num(h.value("command_rms_m", 0.0) * 1e3, 3) << " mm, max "
        << num(h.value("command_max_m", 0.0) * 1e3, 3) << " mm\n";
  }
  out << "tracking:     now " << num(e.value("current_m", 0.0) * 1e3, 3) << " mm, rms "
      << num(e.value("rms_m", 0.0) * 1e3, 3) << " mm, max " << num(e.value("max_m", 0.0) * 1e3, 3)
      << " mm (measured vs the filtered master)\n";
  if (e.contains("command_rms_m")) {
    out << "              commanded rms " << num(e.value("command_rms_m", 0.0) * 1e3, 4)
        << " mm, max " << num(e.value("command_max_m", 0.0) * 1e3, 4)
        << " mm (commanded vs the filtered master, predicted)\n";
  }
  if (s.contains("latency")) {
    const json& l = s.at("latency");
    out << "latency:      identified " << num(l.value("identified_s", 0.0) * 1e3, 2) << " ms"
        << (l.value("identified_valid", false) ? "" : " (not yet valid)") << ", compensated "
        << num(l.value("compensated_s", 0.0) * 1e3, 2) << " ms (mode " << l.value("mode", "?")
        << ", configured " << num(l.value("configured_s", 0.0) * 1e3, 2) << " ms)\n";
  }
  if (s.contains("ik")) {
    // What kept the tool tip / the orientation from its demand (tip-first IK).
    const json& ik = s.at("ik");
    auto task = [&](const char* name) {
      const json& t = ik.value(name, json::object());
      std::string text = t.value("limited", false) ? "LIMITED: " + t.value("cause", std::string{})
                                                   : std::string("free");
      const std::string last = t.value("cause", std::string{});
      if (!t.value("limited", false) && !last.empty()) {
        text += " (last: " + last + ")";
      }
      return text + ", " + std::to_string(t.value("cycles", 0ULL)) + " cycles limited";
    };
    out << "ik:           tip " << task("tip") << "; orientation " << task("orientation") << "\n";
  }
  if (s.contains("guard")) {
    const json& g = s.at("guard");
    out << "guard:        master " << num(g.value("master_speed_m_s", 0.0), 3)
        << " m/s, tip speed limited in " << g.value("tip_speed_limited_cycles", 0ULL)
        << " cycles\n";
  }
  print_fixture_status(s, out);
  out << "buses:       ";
  for (const auto& b : s.at("buses")) {
    out << " " << b.value("name", "?") << " " << num(b.value("load_percent", 0.0), 1) << " %"
        << (b.value("bus_off", false) ? " BUS-OFF" : "");
  }
  out << "\n";
  out << "drives:\n";
  std::array<char, 256> row{};
  (void)std::snprintf(row.data(), row.size(), "  %-4s %-3s %-24s %-6s %12s %12s\n", "node", "bus",
                      "state", "fault", "position", "command");
  out << row.data();
  for (const auto& d : s.at("drives")) {
    // snprintf truncates a long state name to the row buffer; the row stays terminated.
    (void)std::snprintf(row.data(), row.size(), "  %-4d %-3d %-24s %-6s %12.6f %12.6f\n",
                        d.value("node_id", 0), d.value("bus", 0), d.value("state", "?").c_str(),
                        d.value("fault", false) ? "FAULT" : "-", d.value("position", 0.0),
                        d.value("command", 0.0));
    out << row.data();
  }
  if (reply.contains("recording")) {
    print_recording_status(reply.at("recording"), out);
  }
  if (reply.contains("log")) {
    print_log_status(reply.at("log"), out);
  }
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
  cli.require_subcommand(1);
  auto* status = cli.add_subcommand(std::string(wire::kStatus),
                                    "state, loop statistics, drives, tracking, buses");
  auto* engage = cli.add_subcommand(std::string(wire::kEngage),
                                    "ready -> following (needs a valid master sample)");
  auto* disengage =
      cli.add_subcommand(std::string(wire::kDisengage), "following -> ready (slave holds)");
  auto* reset = cli.add_subcommand(std::string(wire::kFaultReset), "fault -> ready (re-anchors)");
  auto* force_reset =
      cli.add_subcommand(std::string(wire::kForceReset),
                         "re-enable the master's force output after a force fault (clutch out)");
  double k = 0.0;
  auto* scale =
      cli.add_subcommand(std::string(wire::kSetScale), "set the motion scale k (slave moves 1/k)");
  scale->add_option("K", k, "scale, " + teleop::daemon::scale_range_text(" .. "))->required();
  auto* record = cli.add_subcommand("record", "start or stop recording telemetry to CSV");
  record->require_subcommand(1);
  std::string file;
  auto* rec_start = record->add_subcommand("start", "start recording to FILE");
  rec_start
      ->add_option("FILE", file,
                   "file name in the daemon's recording directory (A-Z a-z 0-9 . _ -)")
      ->required();
  auto* rec_stop = record->add_subcommand("stop", "stop recording");
  FixtureCommand fixture;
  add_fixture_command(cli, fixture);
  CLI11_PARSE(cli, argc, argv);

  if (*reset && timeout_option->count() == 0) {
    timeout_ms = kResetTimeoutMs;  // the drive services run before the reset's outcome is known
  }
  json request;
  if (*status) {
    request = {{"cmd", wire::kStatus}};
  } else if (*engage) {
    request = {{"cmd", wire::kEngage}};
  } else if (*disengage) {
    request = {{"cmd", wire::kDisengage}};
  } else if (*reset) {
    request = {{"cmd", wire::kFaultReset}};
  } else if (*force_reset) {
    request = {{"cmd", wire::kForceReset}};
  } else if (*scale) {
    request = {{"cmd", wire::kSetScale}, {"k", k}};
  } else if (*rec_start) {
    request = {{"cmd", wire::kRecordStart}, {"file", file}};
  } else if (*rec_stop) {
    request = {{"cmd", wire::kRecordStop}};
  } else if (*fixture.command) {
    try {
      request = fixture_request(fixture);
    } catch (const CLI::ParseError& e) {
      return cli.exit(e);  // a usage error naming the argument, as CLI11's own
    }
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
    const json reply = json::parse(reply_text);
    const bool ok = reply.at("ok").get<bool>();
    const std::string cmd = request["cmd"].get<std::string>();
    if (as_json) {
      out << reply.dump(-1, ' ', false, json::error_handler_t::replace) << "\n";
      code = ok ? 0 : 1;
    } else if (!ok) {
      err << "teleopctl: " << cmd << " failed: " << reply.value("error", "unknown error");
      if (reply.contains("state")) {
        err << " (state " << reply.value("state", "?") << ")";
      }
      err << "\n";
      code = 1;
    } else if (*status) {
      print_status(reply, out);
    } else if (*rec_start) {
      out << "recording to " << reply.value("path", "") << "\n";
    } else if (*fixture.list) {
      print_fixtures(reply.at("fixtures"), out);
    } else if (*rec_stop) {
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
