// Control socket server: answering one request line, and who may ask what (the roles, see
// control_server.hpp and docs/control-interface.md, "Roles").
#include <string>
#include <utility>

#include "control_peer.hpp"
#include "control_server_connection.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;

std::string dump_line(const json& j) {
  return j.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

json recorder_json(const Recorder* recorder) {
  if (recorder == nullptr) {
    return {{"available", false}};
  }
  const RecorderStatus r = recorder->status();  // never waits for the writer's I/O
  return {{"available", true},
          {"active", r.active},
          {"state", r.state_text},
          {"path", r.path},
          {"rows_written", r.rows_written},
          {"bytes", r.bytes},
          {"dropped", r.dropped},
          {"writer_blocked_s", r.writer_blocked_s},
          {"error", r.error}};
}

/// Whether a request needs the operator role: everything but reading and the stop.
bool needs_operator(RequestKind kind) {
  return kind != RequestKind::kStatus && kind != RequestKind::kFixtureList &&
         kind != RequestKind::kDisengage;
}

}  // namespace

void ControlServer::handle_line(Connection& c, const std::string& line,
                                std::uint64_t stop_seq) noexcept {
  try {
    serve_request(c, line, stop_seq);
  } catch (const std::exception& e) {
    // A bug or memory exhaustion while answering: this request fails, the server goes on.
    errors_.fetch_add(1);
    try {
      reply(c, error_reply(std::string("internal error serving the request: ") + e.what()));
    } catch (const std::exception&) {
      c.dead = true;
    }
  }
}

void ControlServer::refuse(Connection& c, const ControlRequest& req, const std::string& why) {
  refused_.fetch_add(1);
  errors_.fetch_add(1);
  const std::string cmd(to_string(req.kind));
  log(Severity::kWarning, "control: " + cmd + " from " + who(c) + ": refused: " + why);
  reply(c, error_reply(why, req.id));
}

bool ControlServer::refuse_by_role(Connection& c, const ControlRequest& req) {
  if (!needs_operator(req.kind)) {
    return false;
  }
  if (!c.is_operator) {
    c.is_operator = roles_->is_operator(c.peer);
  }
  if (*c.is_operator) {
    return false;
  }
  refuse(c, req,
         std::string(to_string(req.kind)) + " needs " + roles_->requirement() + "; " + who(c) +
             " has none of these (reading status and fixture-list, and disengage, need only the "
             "socket)");
  return true;
}

void ControlServer::serve_request(Connection& c, const std::string& line, std::uint64_t stop_seq) {
  requests_.fetch_add(1);
  ControlRequest req;
  try {
    req = parse_control_request(line);
  } catch (const std::exception& e) {  // ControlProtocolError; anything else is a bug, not fatal
    errors_.fetch_add(1);
    reply(c, error_reply(e.what()));
    return;
  }
  const std::string cmd(to_string(req.kind));
  json out = {{"ok", true}, {"cmd", cmd}};
  if (!req.id.is_null()) {
    out["id"] = req.id;
  }
  if (refuse_by_role(c, req)) {
    return;
  }
  switch (req.kind) {
    case RequestKind::kStatus: {
      out["status"] = status_to_json(status_.load());
      out["recording"] = recorder_json(recorder_);
      out["control"] = {{"clients", clients_.size()}, {"requests", requests_.load()}};
      if (extra_) {
        const json extra = extra_();  // keep it alive: items() only refers to it
        for (const auto& [key, value] : extra.items()) {
          out[key] = value;
        }
      }
      reply(c, dump_line(out));
      return;
    }
    case RequestKind::kFixtureList: {
      // What the loop uses now, from its snapshot: nothing goes to the loop.
      out["fixtures"] = fixtures_to_json(status_.load().fixtures);
      reply(c, dump_line(out));
      return;
    }
    case RequestKind::kDisengage: {
      if (stop_seq == 0 && !commands_.accepting()) {
        // Nothing follows while the loop takes no commands (start-up, fault reset, shutdown).
        const std::string state(to_string(status_.load().state));
        out["result"] = "ok";
        out["state"] = state;
        out["message"] = "not following (state " + state + ")";
        log(Severity::kInfo,
            "control: disengage from " + who(c) + ": ok, not following (state " + state + ")");
        reply(c, dump_line(out));
        return;
      }
      if (stop_seq == 0) {
        stop_seq = commands_.request_stop();
        stops_requested_.fetch_add(1);
      }
      queue_stop(c, req, stop_seq);
      return;
    }
    case RequestKind::kFixtureAxis:
    case RequestKind::kFixtureRegion: {
      // The workspace is the server's to check (the loop checks what only it knows: the tip).
      const std::string problem =
          fixture_change_problem(req.fixture, config_.workspace_min_m, config_.workspace_max_m);
      if (!problem.empty()) {
        errors_.fetch_add(1);
        log(Severity::kWarning, "control: " + cmd + " from " + who(c) + ": rejected: " + problem);
        reply(c, error_reply(problem, req.id));
        return;
      }
      break;
    }
    case RequestKind::kRecordStart:
    case RequestKind::kRecordStop:
      serve_recording(c, req, std::move(out));
      return;
    case RequestKind::kEngage:
    case RequestKind::kFaultReset:
    case RequestKind::kSetScale:
    case RequestKind::kForceReset:
    case RequestKind::kFixtureClear:
      break;  // loop commands (no default: a new RequestKind must be placed, -Wswitch)
  }
  queue_command(c, req);
}

void ControlServer::serve_recording(Connection& c, const ControlRequest& req, json out) {
  const std::string cmd(to_string(req.kind));
  if (recorder_ == nullptr) {
    errors_.fetch_add(1);
    reply(c, error_reply("recording is not available in this configuration", req.id));
    return;
  }
  if (req.kind == RequestKind::kRecordStart && !config_.record_while_following &&
      status_.load().state == DaemonState::kFollowing) {
    refuse(c, req,
           "record-start is refused while following (the clutch is in); disengage first, or set "
           "control_socket.record_while_following: true");
    return;
  }
  try {
    if (req.kind == RequestKind::kRecordStart) {
      out["path"] = recorder_->start_named(req.file);
      log(Severity::kInfo, "control: record-start from " + who(c) + ": ok, recording to " +
                               out["path"].get<std::string>());
    } else {
      // Bounded (5 ms): this thread must answer a disengage within 10 ms, also when the disk stalls
      // (the writer closes the file on its own; the state says "stopping" until then).
      const RecorderStatus r =
          recorder_->stop(std::chrono::milliseconds(5));  // < the 10 ms stop bound
      out["path"] = r.path;
      out["rows_written"] = r.rows_written;
      out["dropped"] = r.dropped;
      out["state"] = r.state_text;
      out["error"] = r.error;
      log(Severity::kInfo, "control: record-stop from " + who(c) + ": ok, " + r.path + " (" +
                               std::to_string(r.rows_written) + " rows, " +
                               std::to_string(r.dropped) + " dropped)");
    }
  } catch (const RecorderError& e) {
    errors_.fetch_add(1);
    log(Severity::kWarning, "control: " + cmd + " from " + who(c) + ": failed: " + e.what());
    reply(c, error_reply(e.what(), req.id));
    return;
  }
  reply(c, dump_line(out));
}

}  // namespace teleop::daemon
