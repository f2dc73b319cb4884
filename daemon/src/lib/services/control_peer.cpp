// Peer credentials and the operator role of the control socket (see control_peer.hpp).
#include "control_peer.hpp"

#include <grp.h>
#include <pwd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <utility>

namespace teleop::daemon::detail {
namespace {

constexpr std::size_t kMaxPeerGroups = 256;
constexpr auto kMembershipLifetime = std::chrono::minutes(1);

/// A buffer size for the reentrant passwd/group lookups.
std::size_t lookup_buffer_bytes() {
  const long n = ::sysconf(_SC_GETPW_R_SIZE_MAX);
  return n > 0 ? static_cast<std::size_t>(n) * 4 : std::size_t{16384};
}

}  // namespace

PeerIdentity read_peer_identity(int fd) {
  PeerIdentity id;
  ucred cred{};
  socklen_t len = sizeof(cred);
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERCRED, &cred, &len) == 0 && len == sizeof(cred)) {
    id.known = true;
    id.pid = cred.pid;
    id.uid = cred.uid;
    id.gid = cred.gid;
  }
#ifdef SO_PEERGROUPS
  std::array<gid_t, kMaxPeerGroups> groups{};
  socklen_t glen = sizeof(groups);
  if (::getsockopt(fd, SOL_SOCKET, SO_PEERGROUPS, groups.data(), &glen) == 0) {
    id.groups.assign(groups.begin(), groups.begin() + glen / sizeof(gid_t));
  }
#endif
  return id;
}

OperatorPolicy::OperatorPolicy(std::string group_name, uid_t daemon_uid)
    : group_(std::move(group_name)), daemon_uid_(daemon_uid) {
  if (group_.empty()) {
    return;
  }
  std::vector<char> buf(lookup_buffer_bytes());
  struct group grp {};
  struct group* found = nullptr;
  const int rc = ::getgrnam_r(group_.c_str(), &grp, buf.data(), buf.size(), &found);
  if (rc == 0 && found != nullptr) {
    group_gid_ = found->gr_gid;
  } else {
    problem_ = "control_socket.operator_group '" + group_ +
               "' is not a group on this system: only uid 0 and the daemon's user may command";
  }
}

const std::string& OperatorPolicy::user_name(uid_t uid) {
  const auto it = names_.find(uid);
  if (it != names_.end()) {
    return it->second;
  }
  std::vector<char> buf(lookup_buffer_bytes());
  passwd pw{};
  passwd* found = nullptr;
  std::string name;
  if (::getpwuid_r(uid, &pw, buf.data(), buf.size(), &found) == 0 && found != nullptr &&
      found->pw_name != nullptr) {
    name = found->pw_name;
  }
  return names_.emplace(uid, std::move(name)).first->second;
}

bool OperatorPolicy::in_group_database(const PeerIdentity& peer) {
  const auto now = std::chrono::steady_clock::now();
  const auto it = members_.find(peer.uid);
  if (it != members_.end() && now - it->second.looked_up < kMembershipLifetime) {
    return it->second.member;
  }
  bool member = false;
  const std::string& name = user_name(peer.uid);
  if (!name.empty()) {
    std::vector<gid_t> groups(kMaxPeerGroups);
    int count = static_cast<int>(groups.size());
    if (::getgrouplist(name.c_str(), peer.gid, groups.data(), &count) >= 0) {
      groups.resize(static_cast<std::size_t>(count));
      member = std::find(groups.begin(), groups.end(), *group_gid_) != groups.end();
    }
  }
  members_[peer.uid] = {member, now};
  return member;
}

bool OperatorPolicy::is_operator(const PeerIdentity& peer) {
  if (!peer.known) {
    return false;
  }
  if (peer.uid == 0 || peer.uid == daemon_uid_) {
    return true;
  }
  if (!group_gid_) {
    return false;
  }
  if (peer.gid == *group_gid_ ||
      std::find(peer.groups.begin(), peer.groups.end(), *group_gid_) != peer.groups.end()) {
    return true;
  }
  return in_group_database(peer);
}

std::string OperatorPolicy::describe(const PeerIdentity& peer) {
  if (!peer.known) {
    return "unknown peer";
  }
  std::string out = "pid " + std::to_string(peer.pid) + " uid " + std::to_string(peer.uid);
  const std::string& name = user_name(peer.uid);
  if (!name.empty()) {
    out += " (" + name + ")";
  }
  return out;
}

std::string OperatorPolicy::requirement() {
  std::string daemon_user = user_name(daemon_uid_);
  if (daemon_user.empty()) {
    daemon_user = "uid " + std::to_string(daemon_uid_);
  }
  std::string out = "the operator role (uid 0, the daemon's user " + daemon_user;
  if (group_.empty()) {
    out += "; no control_socket.operator_group is set)";
  } else {
    out += ", or a member of group '" + group_ + "', control_socket.operator_group)";
  }
  return out;
}

}  // namespace teleop::daemon::detail
