// TeleopApp: the real-time cycle. Nothing here allocates, locks, logs or blocks: events go to the
// EventQueue, the status to a seqlock, telemetry to the sink's ring (tests count operator new).
#include <cmath>

#include "teleop/daemon/control_protocol.hpp"
#include "teleop/daemon/teleop_app.hpp"

namespace teleop::daemon {
namespace {

/// The daemon's reaction to a drive-layer fault: a fault reason, or kNone for warnings that the
/// next cycle recovers from (one refused frame: the next frame carries the full absolute target).
FaultReason reason_of(const hal::canopen::DriveFault& f) noexcept {
  using hal::canopen::FaultKind;
  switch (f.kind) {
    case FaultKind::kTxQueueFull:
    case FaultKind::kErrorPassive:
      return FaultReason::kNone;
    case FaultKind::kSendFailed:
    case FaultKind::kBusError:
      return FaultReason::kBusError;
    case FaultKind::kMissedTpdo:
      return FaultReason::kFeedbackLost;
    case FaultKind::kHeartbeatTimeout:
    case FaultKind::kNodeStateChanged:
      return FaultReason::kHeartbeatLost;
    case FaultKind::kEmcy:
      return f.code == 0 ? FaultReason::kNone : FaultReason::kDriveFault;  // 0x0000 = error reset
    case FaultKind::kDriveFault:
    case FaultKind::kLeftOperationEnabled:
    case FaultKind::kPdoLength:
      return FaultReason::kDriveFault;
    case FaultKind::kFollowingError:
      return FaultReason::kFollowingError;
    case FaultKind::kBusOff:
      return FaultReason::kBusOff;
    case FaultKind::kInvalidCommand:
    case FaultKind::kCommandLimited:
      return FaultReason::kCommandInvalid;
  }
  return FaultReason::kDriveFault;
}

EventCode event_of(const hal::canopen::DriveFault& f) noexcept {
  using hal::canopen::FaultKind;
  switch (f.kind) {
    case FaultKind::kHeartbeatTimeout:
    case FaultKind::kNodeStateChanged:
      return EventCode::kHeartbeatLost;
    case FaultKind::kEmcy:
      return EventCode::kDriveEmcy;
    case FaultKind::kBusOff:
      return EventCode::kBusOff;
    case FaultKind::kTxQueueFull:
    case FaultKind::kSendFailed:
    case FaultKind::kBusError:
    case FaultKind::kErrorPassive:
      return EventCode::kCanTxError;
    default:
      break;
  }
  return EventCode::kDriveFault;
}

bool finite(const control::JointVector& v) noexcept {
  return v.allFinite();
}

}  // namespace

void TeleopApp::enter_fault(FaultReason reason, hal::TimeNs now_ns, const char* detail) noexcept {
  const Transition t = sm_.fault(reason);
  if (!t.changed) {
    return;
  }
  rt_drives().request_quick_stop();
  ++counters_.faults;
  counters_.last_fault_ns = now_ns;
  counters_.last_fault_cycle = cycle_;
  counters_.last_fault_reason = reason;
  remote_engage_ = false;
  toggle_state_ = false;
  log_transition(t, now_ns);
  if (detail != nullptr && detail[0] != '\0') {
    copy_fixed_text(snapshot_.reason, detail);
  }
}

void TeleopApp::tracking_fault(hal::TimeNs now_ns, const char* which, double error_m) noexcept {
  events_.emit(EventCode::kTrackingError, Severity::kError, now_ns, which, error_m * 1e3,
               cfg_.safety.max_tracking_error_m * 1e3);
  enter_fault(FaultReason::kTrackingError, now_ns, "cartesian tracking error beyond safety limit");
}

void TeleopApp::check_drive_faults(const hal::canopen::CycleFeedback& fb) noexcept {
  for (int i = 0; i < fb.faults.count; ++i) {
    const hal::canopen::DriveFault& f = fb.faults.items[static_cast<std::size_t>(i)];
    const FaultReason reason = reason_of(f);
    const Severity sev = reason == FaultReason::kNone ? Severity::kWarning : Severity::kError;
    const EventCode code = event_of(f);
    if (code == EventCode::kHeartbeatLost && f.drive >= 0) {
      // {1} ms since the drive's last heartbeat, {2} the consumer timeout, {3} the NMT state
      // code a state change reported.
      const auto& st = fb.drives[static_cast<std::size_t>(f.drive)];
      events_.emit(code, sev, fb.time_ns, f.name, static_cast<double>(f.node),
                   static_cast<double>(fb.time_ns - st.last_heartbeat_ns) * 1e-6,
                   static_cast<double>(cfg_.can.system.heartbeat_timeout_ms),
                   static_cast<double>(f.code));
    } else {
      events_.emit(code, sev, fb.time_ns, f.name, static_cast<double>(f.node),
                   static_cast<double>(f.code), static_cast<double>(f.error_register),
                   static_cast<double>(f.drive));
    }
    if (reason != FaultReason::kNone) {
      enter_fault(reason, fb.time_ns, f.name);
    }
  }
}

bool TeleopApp::evaluate_master(const hal::MasterSample& sample, hal::TimeNs now_ns) noexcept {
  pending_master_reason_ = FaultReason::kNone;
  const control::Vector3 p = sample.position();
  const bool finite_sample = p.allFinite() && sample.orientation().coeffs().allFinite();
  switch (sample.status) {
    case hal::MasterStatus::kError:
      pending_master_reason_ = FaultReason::kMasterError;
      return false;
    case hal::MasterStatus::kNotStarted:
      return false;
    case hal::MasterStatus::kStale: {
      const auto limit_ns = static_cast<hal::TimeNs>(cfg_.master.stale_fault_ms * 1e6);
      if (now_ns - master_fresh_ns_ > limit_ns) {
        pending_master_reason_ = FaultReason::kMasterStale;
      }
      return false;
    }
    case hal::MasterStatus::kOk:
      break;
  }
  if (!finite_sample) {
    pending_master_reason_ = FaultReason::kMasterInvalid;
    have_last_master_ = false;
    master_speed_.reset();
    return false;
  }
  master_fresh_ns_ = now_ns;
  if (sample.sequence != last_master_sequence_) {
    if (have_last_master_ && (p - last_master_position_).norm() > cfg_.master.jump_threshold_m) {
      pending_master_reason_ = FaultReason::kMasterJump;
      last_master_position_ = p;
      last_master_sequence_ = sample.sequence;
      return false;
    }
    last_master_position_ = p;
    last_master_sequence_ = sample.sequence;
    have_last_master_ = true;
    if (master_speed_.update(sample.timestamp_ns, p) > cfg_.safety.max_master_speed_m_s) {
      pending_master_reason_ = FaultReason::kMasterSpeed;
      if (sm_.following()) {
        events_.emit(EventCode::kMasterSpeed, Severity::kError, now_ns, {},
                     master_speed_.speed_m_s(), static_cast<double>(master_speed_.span_ns()) * 1e-6,
                     cfg_.safety.max_master_speed_m_s);
      }
      return false;
    }
  }
  return true;
}

bool TeleopApp::clutch_level(const hal::MasterSample& sample) noexcept {
  const std::uint32_t bit =
      cfg_.mapping.clutch_button == 2 ? hal::kMasterButton2 : hal::kMasterButton1;
  // A stale sample keeps the last button level (a short gap is not a clutch release); a device
  // error or a sample that has not started reads as released.
  bool pressed = button_prev_;
  if (sample.status == hal::MasterStatus::kOk) {
    pressed = (sample.buttons & bit) != 0U;
  } else if (sample.status != hal::MasterStatus::kStale) {
    pressed = false;
  }
  const bool rising = pressed && !button_prev_;
  button_prev_ = pressed;
  // A disengage command wins over the button until it is released: the press that was held
  // (or that starts in the cycle of the command) does not engage; the next one does.
  if (!pressed) {
    button_latched_out_ = false;
  }
  if (cfg_.mapping.clutch_mode == ClutchMode::kToggle) {
    if (rising && !button_latched_out_) {
      toggle_state_ = !toggle_state_;
    }
    return toggle_state_ || remote_engage_;
  }
  return (pressed && !button_latched_out_) || remote_engage_;
}

void TeleopApp::handle_commands(hal::TimeNs now_ns) noexcept {
  ControlCommand cmd;
  while (commands_.try_pop(cmd)) {
    CommandResult result = CommandResult::kOk;
    const char* message = "";
    switch (cmd.type) {
      case CommandType::kEngage:
        if (sm_.state() != DaemonState::kReady && sm_.state() != DaemonState::kFollowing) {
          result = CommandResult::kRejected;
          message = "engage needs state ready";
        } else {
          remote_engage_ = true;
        }
        break;
      case CommandType::kDisengage:
        remote_engage_ = false;
        toggle_state_ = false;
        button_latched_out_ = sm_.following();  // a held button must be pressed again
        break;
      case CommandType::kFaultReset:
        if (sm_.state() != DaemonState::kFault) {
          result = CommandResult::kRejected;
          message = "fault-reset needs state fault";
        } else {
          pending_reset_ = true;  // carried out between cycles (non-RT drive services)
        }
        break;
      case CommandType::kSetScale:
        if (!(cmd.value >= kMinScale && cmd.value <= kMaxScale) ||
            !controller_->set_scale(cmd.value)) {
          result = CommandResult::kInvalidValue;
          message = scale_refusal_.c_str();
        } else {
          scale_k_ = cmd.value;
          snapshot_.scale_k = cmd.value;
        }
        break;
    }
    snapshot_.command_ack_id = cmd.id;
    snapshot_.command_ack_result = result;
    copy_fixed_text(snapshot_.command_ack_message, message);
    events_.emit(EventCode::kCommand, Severity::kInfo, now_ns, to_string(cmd.type),
                 static_cast<double>(cmd.id), static_cast<double>(result));
  }
}

bool TeleopApp::on_cycle(const CycleInfo& info) noexcept {
  cycle_ = info.cycle;
  const hal::TimeNs now = info.wake_ns;
  master_->poll(now);  // a stepped mock/replay produces here; other backends ignore it
  const hal::MasterSample sample = master_->latest(now);
  const hal::canopen::CycleFeedback& fb = rt_drives().read_feedback();
  measured_ = fb.joint_vector();
  check_drive_faults(fb);
  if (cfg_.loop.overrun_fault_after > 0 &&
      info.consecutive_overruns >= cfg_.loop.overrun_fault_after) {
    events_.emit(EventCode::kOverrun, Severity::kError, now, {}, static_cast<double>(info.cycle),
                 0.0, static_cast<double>(loop_.timing().period_ns) / 1000.0,
                 static_cast<double>(info.consecutive_overruns));
    enter_fault(FaultReason::kOverrun, now, "loop overruns");
  }
  handle_commands(now);
  const bool master_ok = evaluate_master(sample, now);
  const bool clutch = clutch_level(sample);
  if (sm_.following() && pending_master_reason_ != FaultReason::kNone) {
    enter_fault(pending_master_reason_, now, nullptr);
  }
  const Transition t = sm_.update_clutch(clutch, master_ok);
  if (t.refused_engage) {
    ++counters_.refused_engagements;
    events_.emit(EventCode::kDisengaged, Severity::kWarning, now, "engage refused: master invalid");
  }
  if (t.changed) {
    if (t.to == DaemonState::kFollowing) {
      ++counters_.engagements;
      events_.emit(EventCode::kEngaged, Severity::kInfo, now, {}, scale_k_);
    } else {
      remote_engage_ = false;
      events_.emit(EventCode::kDisengaged, Severity::kInfo, now, "clutch released");
    }
    log_transition(t, now);
  }

  stepped_this_cycle_ = false;
  if (sm_.operational()) {
    // A short stale gap while following holds the command (the controller keeps its anchors).
    const bool hold = sm_.following() && !master_ok;
    if (!hold) {
      control::StepInput in;
      in.master_position = sample.position();
      in.master_orientation = sample.orientation();
      in.master_velocity = sample.velocity();
      in.has_master_velocity = false;
      in.engaged = sm_.following();
      in.measured_joints = measured_;
      in.dt_s = static_cast<double>(info.dt_ns) * 1e-9;
      last_output_ = controller_->step(in);
      stepped_this_cycle_ = true;
      const control::JointVector& candidate = last_output_.joint_command;
      const auto& lim = controller_->limits();
      const bool in_limits = (candidate.array() >= lim.position_min.array() - 1e-9).all() &&
                             (candidate.array() <= lim.position_max.array() + 1e-9).all();
      if (!finite(candidate) || !in_limits) {
        enter_fault(FaultReason::kCommandInvalid, now, "joint command not finite or past a limit");
      } else if (((candidate - measured_).cwiseAbs().array() > cfg_.safety.max_joint_error_rad)
                     .any()) {
        enter_fault(FaultReason::kJointError, now, "joint tracking error beyond safety limit");
      } else if (sm_.following() &&
                 last_output_.error_slave.head<3>().norm() > cfg_.safety.max_tracking_error_m) {
        tracking_fault(now, "commanded", last_output_.error_slave.head<3>().norm());
      } else {
        command_ = candidate;
      }
    }
  }
  rt_drives().write_commands(command_);

  // Tracking: reference = commanded tip + slave-space error (the master motion mapped by 1/k).
  // The feedback read this cycle is the position each drive sampled at the previous SYNC (CiA 301
  // synchronous TPDO), so it is compared with the previous cycle's reference.
  measured_tip_ = controller_->chain().forward(measured_).translation();
  if (sm_.following()) {
    const control::Vector3 reference =
        last_output_.commanded_pose.position + last_output_.error_slave.head<3>();
    const double ec = last_output_.error_slave.head<3>().norm();
    ++tracking_.samples;
    tracking_.command_sum_sq += ec * ec;
    tracking_.command_max = std::max(tracking_.command_max, ec);
    if (have_reference_) {
      const double em = (measured_tip_ - reference_).norm();
      ++tracking_.measured_samples;
      tracking_.measured_sum_sq += em * em;
      tracking_.measured_max = std::max(tracking_.measured_max, em);
      if (em > cfg_.safety.max_tracking_error_m) {
        tracking_fault(now, "measured", em);
      }
    }
    reference_ = reference;
    have_reference_ = true;
    counters_.limited_cycles += last_output_.flags.limited() ? 1U : 0U;
    counters_.near_singular_cycles += last_output_.flags.near_singular ? 1U : 0U;
  } else {
    have_reference_ = false;
  }
  const bool tip_clamped = sm_.operational() && last_output_.flags.tip_speed_limited;
  counters_.tip_speed_limited_cycles += tip_clamped ? 1U : 0U;
  if (tip_clamped && !tip_clamped_prev_) {
    events_.emit(EventCode::kTipSpeedClamp, Severity::kWarning, now, {},
                 cfg_.safety.max_tip_speed_m_s);
  }
  tip_clamped_prev_ = tip_clamped;
  publish(info, sample, fb);
  record(info, sample, fb);
  cycle_counter_.fetch_add(1, std::memory_order_release);
  if (end_ns_ != 0 && now >= end_ns_) {
    return false;
  }
  return !pending_reset_;
}

}  // namespace teleop::daemon
