// TeleopApp: the operator's commands in the cycle (step 4). The stop lane first (a disengage
// cannot wait behind anything), then the command in flight; each command is answered with what it
// really became: an engage after this cycle's clutch step, a fault reset once the reset has run
// (teleop_app.cpp). RT-safe: no allocation, no lock, no log (events go to the EventQueue).
#include "teleop/daemon/app/teleop_app.hpp"
#include "teleop/daemon/services/control_protocol.hpp"

namespace teleop::daemon {
namespace {

/// `a` followed by `b` into `out` (cut to its size), without allocating.
template <std::size_t N>
void join_text(std::array<char, N>& out, std::string_view a, std::string_view b) noexcept {
  std::size_t n = 0;
  for (std::string_view part : {a, b}) {
    for (char c : part) {
      if (n + 1 < N) {
        out[n++] = c;
      }
    }
  }
  out[n] = '\0';
}

}  // namespace

void TeleopApp::ack(std::uint64_t id, CommandType type, CommandResult result,
                    std::string_view message, hal::TimeNs now_ns) noexcept {
  snapshot_.command_ack_id = id;
  snapshot_.command_ack_result = result;
  copy_fixed_text(snapshot_.command_ack_message, message);
  counters_.refused_commands += result == CommandResult::kOk ? 0U : 1U;
  events_.emit(EventCode::kCommand,
               result == CommandResult::kOk ? Severity::kInfo : Severity::kWarning, now_ns,
               to_string(type), static_cast<double>(id), static_cast<double>(result));
}

void TeleopApp::handle_stop_requests(hal::TimeNs now_ns) noexcept {
  const std::uint64_t stops = commands_.stop_requests();
  if (stops == stop_seen_) {
    return;
  }
  stop_seen_ = stops;
  clutch_.disengage(sm_.following());  // a held button must be pressed again
  snapshot_.stop_ack = stops;
  events_.emit(EventCode::kCommand, Severity::kInfo, now_ns, "disengage (stop lane)",
               static_cast<double>(stops), 0.0);
}

void TeleopApp::handle_commands(hal::TimeNs now_ns) noexcept {
  handle_stop_requests(now_ns);
  ControlCommand cmd;
  while (commands_.take(cmd)) {
    CommandResult result = CommandResult::kOk;
    const char* message = "";
    switch (cmd.type) {
      case CommandType::kEngage:
        if (sm_.state() != DaemonState::kReady && sm_.state() != DaemonState::kFollowing) {
          result = CommandResult::kRejected;
          message = "engage needs state ready";
        } else if (sm_.following()) {
          message = "already following";
        } else if (const char* why = clutch_.engage_remote(); why != nullptr) {
          result = CommandResult::kRejected;
          message = why;
        } else {
          engage_ack_id_ = cmd.id;  // answered after this cycle's clutch step
          continue;
        }
        break;
      case CommandType::kDisengage:
        clutch_.disengage(sm_.following());  // a held button must be pressed again
        break;
      case CommandType::kFaultReset:
        if (sm_.state() != DaemonState::kFault) {
          result = CommandResult::kRejected;
          message = "fault-reset needs state fault";
        } else {
          pending_reset_ = true;   // carried out between cycles (non-RT drive services)
          reset_ack_id_ = cmd.id;  // answered with the reset's real outcome
          events_.emit(EventCode::kCommand, Severity::kInfo, now_ns, "fault-reset",
                       static_cast<double>(cmd.id), -1.0);
          continue;
        }
        break;
      case CommandType::kForceReset:
        if (sm_.following()) {
          result = CommandResult::kRejected;
          message = "force-reset needs the clutch out";
        } else if (!master_->clear_force_fault()) {
          result = CommandResult::kRejected;
          message = "no force fault to reset";
        }
        break;
      case CommandType::kFixture:
        message = change_fixtures(cmd.fixture, now_ns, result);
        break;
      case CommandType::kSetScale:
        if (sm_.following()) {
          // A new k re-anchors and amplifies (k = 0.01: 100 x the hand) mid-motion.
          result = CommandResult::kRejected;
          message = "set-scale needs the clutch out (state following)";
        } else if (!(cmd.value >= kMinScale && cmd.value <= kMaxScale) ||
                   !controller_->set_scale(cmd.value)) {
          result = CommandResult::kInvalidValue;
          message = scale_refusal_.c_str();
        } else {
          scale_k_ = {cmd.value, cmd.value, cmd.value};  // set-scale sets a uniform k
          snapshot_.scale_k = scale_k_;
        }
        break;
    }
    ack(cmd.id, cmd.type, result, message, now_ns);
  }
}

void TeleopApp::finish_engage_request(const Transition& t, const hal::MasterSample& sample,
                                      hal::TimeNs now_ns) noexcept {
  if (engage_ack_id_ == 0) {
    return;
  }
  const std::uint64_t id = engage_ack_id_;
  engage_ack_id_ = 0;
  if (sm_.following()) {
    ack(id, CommandType::kEngage, CommandResult::kOk, "", now_ns);
    return;
  }
  std::array<char, kStatusTextBytes> why{};
  if (t.refused_engage) {
    join_text(why, "engage refused: the master sample is not valid: ",
              hal::master_status_name(sample.status));
  } else if (sm_.state() != DaemonState::kReady) {
    join_text(why, "engage refused: state ", to_string(sm_.state()));
  } else {
    // Held at start-up or across a fault reset, or pressed while refused: the rule of
    // docs/operation.md (release the button and press it again) is not the socket's to lift.
    join_text(why, "engage refused: release the clutch button and press it again", "");
  }
  ack(id, CommandType::kEngage, CommandResult::kRejected, std::string_view(why.data()), now_ns);
}

}  // namespace teleop::daemon
