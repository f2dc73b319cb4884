// Control socket server: the loop commands and the stop lane (see control_server.hpp,
// command_channel.hpp). A command is sent to the loop one at a time and carries a deadline: one
// the loop has not taken by then is withdrawn and reported as not applied (it never will be); one
// the loop took is always waited for and answered with the loop's outcome; one the loop dropped
// (it restarted) is reported as such. A disengage takes the stop lane and is answered when the
// loop has acted on it.
#include <chrono>
#include <optional>
#include <string>
#include <utility>

#include "control_server_connection.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;

/// The loop command a request becomes, or none for the requests the server answers itself
/// (status, fixture-list, recording). No default: a new RequestKind must be placed here (-Wswitch).
std::optional<CommandType> loop_command_type(RequestKind kind) noexcept {
  switch (kind) {
    case RequestKind::kEngage:
      return CommandType::kEngage;
    case RequestKind::kDisengage:
      return CommandType::kDisengage;
    case RequestKind::kFaultReset:
      return CommandType::kFaultReset;
    case RequestKind::kSetScale:
      return CommandType::kSetScale;
    case RequestKind::kForceReset:
      return CommandType::kForceReset;
    case RequestKind::kFixtureAxis:
    case RequestKind::kFixtureRegion:
    case RequestKind::kFixtureClear:
      return CommandType::kFixture;
    case RequestKind::kStatus:
    case RequestKind::kRecordStart:
    case RequestKind::kRecordStop:
    case RequestKind::kFixtureList:
      return std::nullopt;
  }
  return std::nullopt;  // not a RequestKind
}

std::string dump_line(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

std::string ms_text(std::chrono::milliseconds ms) {
  return std::to_string(ms.count()) + " ms";
}

}  // namespace

void ControlServer::queue_command(Connection& c, const ControlRequest& req) {
  const std::optional<CommandType> type = loop_command_type(req.kind);
  if (!type) {
    // serve_request() answers these itself; one reaching here is a bug, never sent to the loop.
    errors_.fetch_add(1);
    reply(c, error_reply(std::string("internal error: ") + std::string(to_string(req.kind)) +
                             " is not a loop command; nothing was queued",
                         req.id));
    return;
  }
  if (!commands_.accepting()) {
    refuse(c, req,
           "the loop does not take commands during " +
               std::string(to_string(status_.load().state)) + "; nothing was queued, try again");
    return;
  }
  PendingCommand p;
  p.connection = c.id;
  p.command.id = next_command_id_++;
  p.command.type = *type;
  p.command.value = req.k;
  p.command.fixture = req.fixture;
  p.id = req.id;
  p.peer = who(c);
  p.deadline = Clock::now() + config_.ack_timeout;
  ++c.pending;
  queued_.push_back(std::move(p));
}

void ControlServer::queue_stop(Connection& c, const ControlRequest& req, std::uint64_t seq) {
  PendingStop s;
  s.connection = c.id;
  s.seq = seq;
  s.id = req.id;
  s.peer = who(c);
  s.deadline = Clock::now() + config_.ack_timeout;
  ++c.pending;
  stops_.push_back(std::move(s));
}

void ControlServer::finish(std::uint64_t connection, const std::string& line) {
  Connection* c = find(connection);
  if (c == nullptr) {
    return;  // the client went away
  }
  reply(*c, line);
  --c->pending;
  c->last_active = Clock::now();
  while (c->pending == 0 && !c->deferred.empty()) {
    const Connection::Deferred next = std::move(c->deferred.front());
    c->deferred.pop_front();
    if (!next.reply.empty()) {
      reply(*c, next.reply);  // the reason the connection closes, after the earlier replies
    } else {
      handle_line(*c, next.line, next.stop_seq);
    }
  }
}

void ControlServer::finish_command(const PendingCommand& p, const std::string& line) {
  finish(p.connection, line);
}

void ControlServer::serve_stops(const StatusSnapshot& s, Clock::time_point now) {
  const std::string state(to_string(s.state));
  while (!stops_.empty()) {
    const PendingStop& p = stops_.front();
    json out = {{"cmd", "disengage"}, {"state", state}};
    if (!p.id.is_null()) {
      out["id"] = p.id;
    }
    std::string line;
    if (s.stop_ack >= p.seq) {
      out["ok"] = true;
      out["result"] = "ok";
      log(Severity::kInfo, "control: disengage from " + p.peer + ": ok, state " + state);
      line = dump_line(out);
    } else if (!commands_.accepting()) {
      // The loop stopped taking requests (fault reset, shutdown): nothing follows then.
      out["ok"] = true;
      out["result"] = "ok";
      out["message"] = "not following (state " + state + ")";
      log(Severity::kInfo,
          "control: disengage from " + p.peer + ": ok, not following (state " + state + ")");
      line = dump_line(out);
    } else if (now > p.deadline) {
      errors_.fetch_add(1);
      const std::string why = "the control loop did not act on 'disengage' within " +
                              ms_text(config_.ack_timeout) + " (state " + state + ")";
      log(Severity::kError, "control: disengage from " + p.peer + ": " + why);
      line = error_reply(why, p.id);
    } else {
      return;  // stops are acted on in order: the later ones are not done either
    }
    const std::uint64_t connection = p.connection;
    stops_.pop_front();
    finish(connection, line);
  }
}

void ControlServer::serve_in_flight(const StatusSnapshot& s, Clock::time_point now) {
  PendingCommand& p = *in_flight_;
  const std::string cmd(reply_name(p.command));
  const std::string state(to_string(s.state));
  const std::string from = "control: " + cmd + " from " + p.peer + ": ";
  std::string line;
  if (s.command_ack_id >= p.command.id) {
    json out = {{"cmd", cmd}, {"state", state}};
    if (!p.id.is_null()) {
      out["id"] = p.id;
    }
    if (s.command_ack_id == p.command.id) {
      out["result"] = std::string(to_string(s.command_ack_result));
      out["ok"] = s.command_ack_result == CommandResult::kOk;
      if (s.command_ack_result != CommandResult::kOk) {
        const std::string why(fixed_text(s.command_ack_message));
        out["error"] = why;
        errors_.fetch_add(1);
        log(Severity::kWarning, from + std::string(to_string(s.command_ack_result)) + ": " + why +
                                    " (state " + state + ")");
      } else {
        log(Severity::kInfo, from + "ok, state " + state);
      }
    } else {
      out["ok"] = true;
      out["result"] = "acknowledged";
      log(Severity::kInfo, from + "acknowledged, state " + state);
    }
    line = dump_line(out);
  } else {
    const ClaimState claim = commands_.state_of(p.command.id);
    const bool client_gone = find(p.connection) == nullptr;
    if (claim == ClaimState::kTaken) {
      if (!p.taken) {
        // Taken: applied, its outcome will come. A fault reset runs the drive services first.
        p.taken = true;
        p.deadline = now + (p.command.type == CommandType::kFaultReset ? config_.reset_timeout
                                                                       : config_.ack_timeout);
        return;
      }
      if (now <= p.deadline) {
        return;
      }
      errors_.fetch_add(1);
      const std::string why =
          "the control loop took '" + cmd + "' but reported no outcome within " +
          ms_text(p.command.type == CommandType::kFaultReset ? config_.reset_timeout
                                                             : config_.ack_timeout) +
          " (state " + state + "); check the state with status";
      log(Severity::kError, from + why);
      line = error_reply(why, p.id);
    } else if (claim == ClaimState::kDropped) {
      dropped_.fetch_add(1);
      errors_.fetch_add(1);
      const std::string why =
          "'" + cmd + "' dropped unapplied: the loop restarted (state " + state + ")";
      log(Severity::kWarning, from + why);
      line = error_reply(why, p.id);
    } else if (client_gone || now > p.deadline) {
      if (!commands_.withdraw(p.command.id)) {
        return;  // the loop took it meanwhile: wait for its outcome
      }
      if (commands_.state_of(p.command.id) == ClaimState::kDropped) {
        return;  // reported as dropped next time round
      }
      withdrawn_.fetch_add(1);
      errors_.fetch_add(1);
      const std::string why =
          client_gone ? "'" + cmd + "' withdrawn, not applied: the client closed the connection"
                      : "'" + cmd + "' not applied: the control loop did not take it within " +
                            ms_text(config_.ack_timeout) + " (state " + state +
                            "); it was withdrawn and will never be applied";
      log(Severity::kWarning, from + why);
      line = error_reply(why, p.id);
    } else {
      return;
    }
  }
  const PendingCommand done = std::move(*in_flight_);
  in_flight_.reset();
  finish_command(done, line);
}

void ControlServer::serve_queued_commands() {
  const StatusSnapshot s = status_.load();
  const auto now = Clock::now();
  serve_stops(s, now);
  if (in_flight_) {
    serve_in_flight(s, now);
  }
  while (!in_flight_ && !queued_.empty()) {
    PendingCommand p = std::move(queued_.front());
    queued_.pop_front();
    const std::string cmd(reply_name(p.command));
    const std::string from = "control: " + cmd + " from " + p.peer + ": ";
    if (find(p.connection) == nullptr) {
      withdrawn_.fetch_add(1);
      log(Severity::kWarning, from + "not applied: the client closed the connection first");
      continue;
    }
    std::string why;
    if (now > p.deadline) {
      withdrawn_.fetch_add(1);
      why = "'" + cmd + "' not applied: it waited " + ms_text(config_.ack_timeout) +
            " behind other commands and was never sent to the loop";
    } else if (!commands_.accepting()) {
      refused_.fetch_add(1);
      why = "'" + cmd + "' not applied: the loop does not take commands during " +
            std::string(to_string(s.state));
    } else if (!commands_.submit(p.command)) {
      why = "command queue to the loop is full; try again";
    } else {
      commands_sent_.fetch_add(1);
      in_flight_ = std::move(p);
      continue;
    }
    errors_.fetch_add(1);
    log(Severity::kWarning, from + why);
    finish_command(p, error_reply(why, p.id));
  }
}

}  // namespace teleop::daemon
