// Roles (issue 25): reading needs only the socket, commanding the operator role (uid 0, the
// daemon's uid, or a member of control_socket.operator_group), disengage is everyone's. The
// clients here are child processes that drop to uid 65534 before they connect (the tests run as
// root); the journal names them by pid, uid and user name.
#include <grp.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <pwd.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "control_test_support.hpp"
#include "fake_loop.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr uid_t kNobody = 65534;
constexpr gid_t kNogroup = 65534;

/// The reply a process with these credentials gets to `request`, and its pid.
struct AsReply {
  json reply;
  pid_t pid{0};
};

/// Forks a child that takes uid/gid/groups, connects, sends `request` and hands back the reply
/// line. Everything the child needs is prepared before the fork (it calls no allocator).
AsReply ask_as(const std::string& path, uid_t uid, gid_t gid, const std::vector<gid_t>& groups,
               const std::string& request) {
  sockaddr_un addr{};
  addr.sun_family = AF_UNIX;
  std::strncpy(addr.sun_path, path.c_str(), sizeof(addr.sun_path) - 1);
  const std::string line = request + "\n";
  std::array<int, 2> pipe_fds{};
  EXPECT_EQ(::pipe(pipe_fds.data()), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::array<char, 8192> buf{};
    std::size_t got = 0;
    if (::setgroups(groups.size(), groups.data()) == 0 && ::setgid(gid) == 0 &&
        ::setuid(uid) == 0) {
      const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
      if (::connect(fd, reinterpret_cast<const sockaddr*>(&addr), sizeof(addr)) == 0 &&
          ::send(fd, line.data(), line.size(), MSG_NOSIGNAL) > 0) {
        pollfd p{fd, POLLIN, 0};
        while (got < buf.size() && ::poll(&p, 1, 3000) > 0) {
          const ssize_t n = ::recv(fd, buf.data() + got, buf.size() - got, 0);
          if (n <= 0) {
            break;
          }
          got += static_cast<std::size_t>(n);
          if (std::memchr(buf.data(), '\n', got) != nullptr) {
            break;
          }
        }
      }
    }
    (void)::write(pipe_fds[1], buf.data(), got);
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  std::string out;
  std::array<char, 4096> buf{};
  ssize_t n = 0;
  while ((n = ::read(pipe_fds[0], buf.data(), buf.size())) > 0) {
    out.append(buf.data(), static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  AsReply r;
  r.pid = pid;
  r.reply = out.empty() ? json::object() : json::parse(out.substr(0, out.find('\n')));
  return r;
}

ControlServerConfig open_config() {
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  cfg.mode = 0666;  // the children are not in root's group; the role is what is tested
  return cfg;
}

TEST(ControlServerRoles, ReadingNeedsTheSocketCommandingTheOperatorRoleDisengageNothing) {
  FakeLoop loop;
  const ControlServerConfig cfg = open_config();
  test::LogCapture journal;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr, {}, journal.fn());
  server.start();
  const std::string path = cfg.socket_path;
  EXPECT_EQ(ask_as(path, kNobody, kNogroup, {}, R"({"cmd":"status"})").reply["ok"], true);
  EXPECT_EQ(ask_as(path, kNobody, kNogroup, {}, R"({"cmd":"fixture-list"})").reply["ok"], true);
  for (const char* request :
       {R"({"cmd":"engage"})", R"({"cmd":"fault-reset"})", R"({"cmd":"set-scale","k":2})",
        R"({"cmd":"force-reset"})", R"({"cmd":"fixture-clear"})",
        R"({"cmd":"record-start","file":"x.csv"})", R"({"cmd":"record-stop"})"}) {
    SCOPED_TRACE(request);
    const AsReply r = ask_as(path, kNobody, kNogroup, {}, request);
    EXPECT_EQ(r.reply["ok"], false);
    const std::string error = r.reply.value("error", "");
    EXPECT_NE(error.find(" needs the operator role (uid 0, the daemon's user root; no "
                         "control_socket.operator_group is set); pid " +
                         std::to_string(r.pid) + " uid 65534 (nobody) has none of these"),
              std::string::npos)
        << error;
  }
  EXPECT_EQ(loop.received(), 0);
  loop.set_state(DaemonState::kFollowing);
  const AsReply stop = ask_as(path, kNobody, kNogroup, {}, R"({"cmd":"disengage"})");
  EXPECT_EQ(stop.reply["ok"], true) << stop.reply.dump();
  EXPECT_EQ(stop.reply["state"], "ready");
  EXPECT_NE(journal.wait_for("control: disengage from pid " + std::to_string(stop.pid) +
                             " uid 65534 (nobody): ok, state ready"),
            "");
  EXPECT_NE(journal.wait_for("uid 65534 (nobody): refused: engage needs the operator role"), "");
  EXPECT_EQ(server.stats().refused, 7U);
}

TEST(ControlServerRoles, TheOperatorGroupPrimaryOrSupplementaryAndTheDaemonsUidMayCommand) {
  const group* nogroup = ::getgrgid(kNogroup);
  ASSERT_NE(nogroup, nullptr) << "this test needs group 65534 in the group database";
  FakeLoop loop;
  ControlServerConfig cfg = open_config();
  cfg.operator_group = nogroup->gr_name;
  ControlServer server(cfg, loop.commands(), loop.status(), nullptr);
  server.start();
  // Primary group.
  EXPECT_EQ(
      ask_as(cfg.socket_path, kNobody, kNogroup, {}, R"({"cmd":"set-scale","k":2})").reply["ok"],
      true);
  // Supplementary group (SO_PEERGROUPS), primary another one.
  const AsReply supp =
      ask_as(cfg.socket_path, kNobody, 100, {kNogroup}, R"({"cmd":"set-scale","k":3})");
  EXPECT_EQ(supp.reply["ok"], true) << supp.reply.dump();
  // Neither.
  const AsReply none = ask_as(cfg.socket_path, kNobody, 100, {100}, R"({"cmd":"engage"})");
  EXPECT_EQ(none.reply["ok"], false);
  EXPECT_NE(none.reply.value("error", "")
                .find("or a member of group 'nogroup', "
                      "control_socket.operator_group"),
            std::string::npos)
      << none.reply.dump();
  EXPECT_EQ(loop.received(), 2);
  server.stop();
  // The daemon's own user.
  ControlServerConfig own = open_config();
  own.daemon_uid = kNobody;
  ControlServer as_daemon(own, loop.commands(), loop.status(), nullptr);
  as_daemon.start();
  EXPECT_EQ(ask_as(own.socket_path, kNobody, 100, {}, R"({"cmd":"set-scale","k":4})").reply["ok"],
            true);
}

TEST(ControlServerRoles, RecordStartWhileFollowingNeedsTheKey) {
  FakeLoop loop;
  const fs::path dir = fs::temp_directory_path() / ("teleop-ctl-roles-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  Recorder recorder({dir.string()});
  ControlServerConfig cfg;
  cfg.socket_path = test::test_socket_path();
  loop.set_state(DaemonState::kFollowing);
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  {
    ControlServer server(cfg, loop.commands(), loop.status(), &recorder);
    server.start();
    test::ControlClient c(cfg.socket_path);
    const json r = test::ask(c, R"({"cmd":"record-start","file":"a.csv"})");
    EXPECT_EQ(r["ok"], false);
    EXPECT_EQ(r["error"],
              "record-start is refused while following (the clutch is in); disengage first, or "
              "set control_socket.record_while_following: true");
    EXPECT_FALSE(recorder.active());
  }
  cfg.record_while_following = true;
  ControlServer server(cfg, loop.commands(), loop.status(), &recorder);
  server.start();
  test::ControlClient c(cfg.socket_path);
  EXPECT_EQ(test::ask(c, R"({"cmd":"record-start","file":"a.csv"})")["ok"], true);
  EXPECT_TRUE(recorder.active());
  (void)recorder.stop();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
