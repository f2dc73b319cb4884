#pragma once
// Who is on the other end of a control connection (SO_PEERCRED, SO_PEERGROUPS) and whether they
// hold the operator role (docs/control-interface.md, "Roles"). Private to the control server.
#include <sys/types.h>

#include <chrono>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace teleop::daemon::detail {

/// The credentials of a connected peer, read once at accept.
struct PeerIdentity {
  bool known{false};          ///< SO_PEERCRED answered
  pid_t pid{0};               ///< the connecting process
  uid_t uid{0};               ///< its effective uid
  gid_t gid{0};               ///< its effective gid
  std::vector<gid_t> groups;  ///< its supplementary groups (SO_PEERGROUPS; empty if unsupported)
};

/// Reads SO_PEERCRED (and SO_PEERGROUPS where the kernel has it) of a connected Unix socket.
[[nodiscard]] PeerIdentity read_peer_identity(int fd);

/// The operator role: uid 0, the daemon's own uid, or a member (the peer's primary or
/// supplementary group, or the group database through getgrouplist) of the operator group. Caches
/// user names and group lists per uid (looked up on first use, never on the loop's path).
class OperatorPolicy {
 public:
  /// `group_name`: the group name of control_socket.operator_group ("" = none); `daemon_uid` the
  /// daemon's effective uid.
  OperatorPolicy(std::string group_name, uid_t daemon_uid);

  /// Whether `peer` holds the operator role.
  [[nodiscard]] bool is_operator(const PeerIdentity& peer);
  /// "pid 4242 uid 1000 (alice)" ("unknown peer" without credentials).
  [[nodiscard]] std::string describe(const PeerIdentity& peer);
  /// What the role needs, for a refusal: "the operator role (uid 0, the daemon's user root, or a
  /// member of group 'teleop-operators', control_socket.operator_group)".
  [[nodiscard]] std::string requirement();
  /// Set when the configured group does not exist (then nobody qualifies through it).
  [[nodiscard]] const std::string& problem() const noexcept { return problem_; }

 private:
  const std::string& user_name(uid_t uid);
  bool in_group_database(const PeerIdentity& peer);

  std::string group_;
  std::optional<gid_t> group_gid_;
  uid_t daemon_uid_;
  std::string problem_;
  std::map<uid_t, std::string> names_;
  struct Membership {
    bool member{false};
    std::chrono::steady_clock::time_point looked_up;
  };
  std::map<uid_t, Membership> members_;  // group database answers, renewed after a minute
};

}  // namespace teleop::daemon::detail
