#pragma once
// The control socket server: a non-real-time thread serving line-delimited JSON on a Unix stream
// socket (poll-based, non-blocking; docs/control-interface.md). Loop commands go to the loop
// through a CommandChannel, one at a time, and are answered when the loop acknowledges them in its
// StatusSnapshot (command_ack_id); one the loop did not take in time is withdrawn and reported as
// not applied. `disengage` takes the channel's stop lane, which no queue or client can block.
// `status` reads the snapshot from the loop's seqlock; recording is handled by the Recorder
// directly. Every peer is identified (SO_PEERCRED); commanding needs the operator role; what
// commands motion or a fixture, and every refusal, eviction and timeout, goes to the journal with
// the peer's pid, uid and user name. Bad requests get an error reply and never reach the loop.
#include <poll.h>
#include <sys/types.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "teleop/core/error.hpp"
#include "teleop/daemon/exchange/command_channel.hpp"
#include "teleop/daemon/exchange/control_command.hpp"
#include "teleop/daemon/exchange/event_record.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"
#include "teleop/daemon/services/control_protocol.hpp"
#include "teleop/hal/core/seqlock.hpp"

namespace teleop::daemon {

class Recorder;
namespace detail {
class OperatorPolicy;
}  // namespace detail

/// The socket could not be set up (path too long, in use, permission ...).
class ControlServerError : public Error {
 public:
  using Error::Error;
};

/// Control socket settings (the `control:` section of the config).
struct ControlServerConfig {
  std::string socket_path{"/run/teleopd/teleopd.sock"};  ///< Unix socket path
  mode_t mode{0660};                                     ///< socket file permissions
  std::size_t max_request_bytes{4096};                   ///< longest accepted request line
  /// Concurrent connections; a new one beyond it evicts the longest-idle connection without
  /// pending work (of the peer holding the most), so a stop request always gets in.
  std::size_t max_clients{16};
  /// Connections of one uid; a new one beyond it evicts that uid's longest-idle connection.
  std::size_t max_clients_per_peer{8};
  /// A loop command the loop has not taken within this is withdrawn (never applied); also the
  /// bound for the loop's acknowledgement of a taken command, and for a disengage.
  std::chrono::milliseconds ack_timeout{1000};
  /// The bound for the outcome of a fault-reset the loop took (drive services take seconds).
  std::chrono::milliseconds reset_timeout{15000};
  /// A connection with no complete request and nothing pending for this long is closed.
  std::chrono::milliseconds idle_timeout{30000};
  /// Members of this group (primary or supplementary) hold the operator role besides uid 0 and
  /// the daemon's own uid; "" = nobody else.
  std::string operator_group;
  /// The daemon's uid for the operator role (unset: geteuid()).
  std::optional<uid_t> daemon_uid;
  /// record-start is refused while the loop is following unless this is set.
  bool record_while_following{false};
  /// No bound on the workspace box.
  static constexpr double kUnbounded = std::numeric_limits<double>::infinity();
  /// The slave's workspace box, base frame [m] (`slave.workspace`): fixture-axis and
  /// fixture-region are checked against it (control::validate of fixtures.hpp) before they go to
  /// the loop. Unbounded by default (then only the loop's own checks apply).
  std::array<double, 3> workspace_min_m{-kUnbounded, -kUnbounded, -kUnbounded};
  std::array<double, 3> workspace_max_m{kUnbounded, kUnbounded, kUnbounded};  ///< [m]
};

/// Counters of the server.
struct ControlServerStats {
  std::uint64_t connections{0};       ///< accepted connections
  std::uint64_t requests{0};          ///< complete request lines
  std::uint64_t errors{0};            ///< error replies
  std::uint64_t commands_sent{0};     ///< commands pushed to the loop
  std::uint64_t rejected_clients{0};  ///< connections refused (nothing evictable)
  std::uint64_t evicted{0};           ///< idle connections closed to make room
  std::uint64_t idle_closed{0};       ///< connections closed after idle_timeout
  std::uint64_t refused{0};           ///< requests refused (role, loop state, configuration)
  std::uint64_t withdrawn{0};         ///< commands withdrawn unapplied (not taken in time)
  std::uint64_t dropped{0};           ///< commands the loop dropped unapplied
  std::uint64_t stops_requested{0};   ///< disengage requests put on the stop lane
  std::uint64_t poll_iterations{0};   ///< times the thread woke from poll()
};

/// Serves the control socket on its own thread.
class ControlServer {
 public:
  /// Extra members merged into the status reply (e.g. log and watchdog counters); optional.
  using StatusExtra = std::function<nlohmann::json()>;
  /// Journal lines ("control: engage from pid 4242 uid 1000 (alice): ok, state following");
  /// called on the server's thread.
  using LogFn = std::function<void(Severity, std::string)>;

  /// `commands` (this server is its only producer), `status` (the loop's seqlock) and `recorder`
  /// (may be null: record-* then replies an error) must outlive the server.
  ControlServer(ControlServerConfig config, CommandChannel& commands,
                const hal::Seqlock<StatusSnapshot>& status, Recorder* recorder,
                StatusExtra extra = {}, LogFn log = {});
  /// Stops the thread and removes the socket file.
  ~ControlServer();
  ControlServer(const ControlServer&) = delete;
  ControlServer& operator=(const ControlServer&) = delete;

  /// Creates the socket (removing a stale one; throws ControlServerError if another process is
  /// listening on it) and starts the thread.
  void start();
  /// Stops the thread, closes every connection, unlinks the socket. Idempotent.
  void stop();
  /// Counters.
  [[nodiscard]] ControlServerStats stats() const noexcept;
  /// The socket path.
  [[nodiscard]] const std::string& socket_path() const noexcept { return config_.socket_path; }

 private:
  struct Connection;
  using Clock = std::chrono::steady_clock;
  /// A loop command waiting for its turn, in flight or taken.
  struct PendingCommand {
    std::uint64_t connection{0};  // Connection::id
    ControlCommand command{};
    nlohmann::json id;
    std::string peer;              // the client, for the journal
    Clock::time_point deadline{};  // to be taken by (then: to be acknowledged by)
    bool taken{false};             // the loop took it: wait for its outcome
  };
  /// A disengage on the stop lane, answered once the loop acted on `seq`.
  struct PendingStop {
    std::uint64_t connection{0};
    std::uint64_t seq{0};
    nlohmann::json id;
    std::string peer;
    Clock::time_point deadline{};
  };
  // control_server.cpp: the thread and its poll loop
  void run();
  void serve_once(std::vector<pollfd>& fds);
  [[nodiscard]] int poll_timeout_ms(Clock::time_point now) const;
  [[nodiscard]] bool busy() const noexcept;
  // control_server_clients.cpp: connections
  void serve_client(Connection& c, short revents) noexcept;
  void accept_clients();
  bool admit(Connection& fresh);
  Connection* eviction_candidate(const Connection* fresh, std::optional<uid_t> uid);
  void close_idle(Clock::time_point now);
  void read_client(Connection& c);
  void take_line(Connection& c, std::string line);
  void close_with(Connection& c, const std::string& reason);
  Connection* find(std::uint64_t id);
  void close_client(Connection& c);
  void reply(Connection& c, const std::string& line);
  void flush_client(Connection& c);
  void log(Severity severity, const std::string& text) const;
  const std::string& who(Connection& c);
  // control_server_requests.cpp: one request line
  void handle_line(Connection& c, const std::string& line, std::uint64_t stop_seq = 0) noexcept;
  void serve_request(Connection& c, const std::string& line, std::uint64_t stop_seq);
  bool refuse_by_role(Connection& c, const ControlRequest& req);
  void serve_recording(Connection& c, const ControlRequest& req, nlohmann::json out);
  void refuse(Connection& c, const ControlRequest& req, const std::string& why);
  // control_server_commands.cpp: the loop's commands and the stop lane
  void queue_command(Connection& c, const ControlRequest& req);
  void queue_stop(Connection& c, const ControlRequest& req, std::uint64_t seq);
  void serve_queued_commands();
  void serve_in_flight(const StatusSnapshot& s, Clock::time_point now);
  void serve_stops(const StatusSnapshot& s, Clock::time_point now);
  void finish(std::uint64_t connection, const std::string& line);
  void finish_command(const PendingCommand& p, const std::string& line);

  ControlServerConfig config_;
  CommandChannel& commands_;
  const hal::Seqlock<StatusSnapshot>& status_;
  Recorder* recorder_;
  StatusExtra extra_;
  LogFn log_;
  std::unique_ptr<detail::OperatorPolicy> roles_;  // who may command (control_peer.hpp)
  int listen_fd_{-1};
  int wake_fd_{-1};  // eventfd: wakes poll() on stop
  std::vector<std::unique_ptr<Connection>> clients_;
  std::deque<PendingCommand> queued_;
  std::optional<PendingCommand> in_flight_;
  std::deque<PendingStop> stops_;
  std::uint64_t next_command_id_{1};
  std::uint64_t next_connection_id_{1};
  std::thread thread_;
  std::atomic<bool> running_{false};
  std::atomic<std::uint64_t> connections_{0};
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> errors_{0};
  std::atomic<std::uint64_t> commands_sent_{0};
  std::atomic<std::uint64_t> rejected_clients_{0};
  std::atomic<std::uint64_t> evicted_{0};
  std::atomic<std::uint64_t> idle_closed_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> withdrawn_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> stops_requested_{0};
  std::atomic<std::uint64_t> poll_iterations_{0};
};

}  // namespace teleop::daemon
