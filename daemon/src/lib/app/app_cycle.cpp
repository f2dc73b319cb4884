// TeleopApp: the real-time cycle. Nothing here allocates, locks, logs or blocks: events go to the
// EventQueue, the status to a seqlock, telemetry to the sink's ring (tests count operator new).
#include <algorithm>
#include <charconv>
#include <cmath>

#include "drive_fault_policy.hpp"
#include "teleop/daemon/app/teleop_app.hpp"
#include "teleop/daemon/services/control_protocol.hpp"

namespace teleop::daemon {
namespace {

/// "loop stalled N ms" into `out`, without allocating.
template <std::size_t N>
void format_stall(std::array<char, N>& out, double gap_ms) noexcept {
  std::array<char, 24> num{};
  const auto r = std::to_chars(num.data(), num.data() + num.size(), std::llround(gap_ms));
  std::size_t n = 0;
  for (std::string_view part :
       {std::string_view("loop stalled "),
        std::string_view(num.data(), static_cast<std::size_t>(r.ptr - num.data())),
        std::string_view(" ms")}) {
    for (char c : part) {
      if (n + 1 < N) {
        out[n++] = c;
      }
    }
  }
  out[n] = '\0';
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
  clutch_.release();
  zero_force();  // at once, not at the next cycle's force step
  log_transition(t, now_ns);
  if (detail != nullptr && detail[0] != '\0') {
    copy_fixed_text(snapshot_.reason, detail);
  }
}

void TeleopApp::tracking_fault(hal::TimeNs now_ns, const char* which, double error_m) noexcept {
  events_.emit(EventCode::kTrackingError, Severity::kError, now_ns, which, error_m * 1e3,
               guard_.max_tracking_error_m() * 1e3);
  enter_fault(FaultReason::kTrackingError, now_ns, kTrackingErrorDetail);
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
  if (fb.faults.overflow > 0) {
    // Faults that did not fit this cycle's list are not known: any of them may have been one
    // that stops the arm, so the overflow itself is a fault, with the count.
    events_.emit(EventCode::kGeneric, Severity::kError, fb.time_ns,
                 "drive fault list overflow: faults lost");
    enter_fault(FaultReason::kDriveFault, fb.time_ns,
                "more drive faults in one cycle than it holds");
  }
}

// Step 1 (after the wake-up): the gap since the previous cycle's wake-up. A loop that was blind
// (a stall: preempted, stopped, swapped) longer than the master may be silent is judged like a
// silent master: past master.stale_age_ms a following slave re-anchors (the controller restarts
// from the command it holds: no catch-up step, no jump), past master.stale_fault_ms it faults
// with that reason. Each bound is at least 2.5 periods (one whole cycle missed).
void TeleopApp::note_loop_gap(const CycleInfo& info) noexcept {
  const hal::TimeNs prev = prev_wake_ns_;
  prev_wake_ns_ = info.wake_ns;
  if (prev == 0) {
    return;
  }
  const hal::TimeNs gap = info.wake_ns - prev;
  if (gap <= stall_hold_ns_) {
    return;
  }
  ++counters_.loop_stalls;
  counters_.longest_stall_ns = std::max(counters_.longest_stall_ns, gap);
  const double gap_ms = static_cast<double>(gap) * 1e-6;
  const double missed =
      std::floor(static_cast<double>(gap) / static_cast<double>(loop_.timing().period_ns)) - 1.0;
  const double limit_ms = static_cast<double>(stall_fault_ns_) * 1e-6;
  if (!sm_.following()) {
    events_.emit(EventCode::kLoopStall, Severity::kWarning, info.wake_ns, "not following", gap_ms,
                 missed, limit_ms);
    return;
  }
  if (gap > stall_fault_ns_) {
    events_.emit(EventCode::kLoopStall, Severity::kError, info.wake_ns, "fault", gap_ms, missed,
                 limit_ms);
    std::array<char, kStatusTextBytes> detail{};
    format_stall(detail, gap_ms);
    enter_fault(FaultReason::kLoopStall, info.wake_ns, detail.data());
    return;
  }
  events_.emit(EventCode::kLoopStall, Severity::kWarning, info.wake_ns,
               "following: held and re-anchored", gap_ms, missed, limit_ms);
  controller_->reset(command_);  // the next step anchors afresh at the hand's position now
  tracking_.idle();
  zero_force();
}

// Step 3: the drives' feedback of the previous SYNC, their faults, and the loop's overruns.
const hal::canopen::CycleFeedback& TeleopApp::read_drives(const CycleInfo& info) noexcept {
  const hal::canopen::CycleFeedback& fb = rt_drives().read_feedback();
  measured_ = fb.joint_vector();
  check_drive_faults(fb);
  if (cfg_.loop.overrun_fault_after > 0 &&
      info.consecutive_overruns >= cfg_.loop.overrun_fault_after) {
    events_.emit(EventCode::kOverrun, Severity::kError, info.wake_ns, {},
                 static_cast<double>(info.cycle), 0.0,
                 static_cast<double>(loop_.timing().period_ns) / 1000.0,
                 static_cast<double>(info.consecutive_overruns));
    enter_fault(FaultReason::kOverrun, info.wake_ns, "loop overruns");
  }
  return fb;
}

// Step 4: the control socket's commands, the master monitor's verdict and the clutch, given to
// the state machine. Returns whether the sample may drive the slave.
bool TeleopApp::judge_operator(const hal::MasterSample& sample, hal::TimeNs now_ns) noexcept {
  handle_commands(now_ns);
  const MasterVerdict verdict = master_monitor_.evaluate(sample, now_ns);
  const bool engage = clutch_.request(sample);
  if (sm_.following() && verdict.fault != FaultReason::kNone) {
    if (verdict.fault == FaultReason::kMasterSpeed) {
      events_.emit(EventCode::kMasterSpeed, Severity::kError, now_ns, {},
                   master_monitor_.speed_m_s(),
                   static_cast<double>(master_monitor_.speed_span_ns()) * 1e-6,
                   master_monitor_.speed_limit_m_s());
    } else if (verdict.fault == FaultReason::kMasterOrientationJump) {
      events_.emit(EventCode::kMasterOrientationJump, Severity::kError, now_ns, {},
                   master_monitor_.orientation_step_rad(),
                   static_cast<double>(master_monitor_.orientation_gap_ns()) * 1e-6,
                   master_monitor_.orientation_step_limit_rad());
    } else if (verdict.fault == FaultReason::kMasterAngularSpeed) {
      events_.emit(EventCode::kMasterAngularSpeed, Severity::kError, now_ns, {},
                   master_monitor_.angular_speed_rad_s(),
                   static_cast<double>(master_monitor_.angular_speed_span_ns()) * 1e-6,
                   master_monitor_.angular_speed_limit_rad_s());
    }
    enter_fault(verdict.fault, now_ns, nullptr);
  }
  const Transition t = sm_.update_clutch(engage, verdict.usable);
  if (t.refused_engage) {
    ++counters_.refused_engagements;
    clutch_.refused();  // a refused request does not engage later by itself
    events_.emit(EventCode::kDisengaged, Severity::kWarning, now_ns,
                 "engage refused: master invalid");
  }
  if (t.changed) {
    if (t.to == DaemonState::kFollowing) {
      ++counters_.engagements;
      events_.emit(EventCode::kEngaged, Severity::kInfo, now_ns, {}, scale_k_[0], scale_k_[1],
                   scale_k_[2]);
    } else {
      events_.emit(EventCode::kDisengaged, Severity::kInfo, now_ns, "clutch released");
    }
    log_transition(t, now_ns);
  }
  finish_engage_request(t, sample, now_ns);
  return verdict.usable;
}

// Step 5: the controller's step and the command guard. A short stale gap while following holds
// the command (the controller keeps its anchors); a command the guard refuses is not sent (the
// previous one is held) and faults.
void TeleopApp::control_step(const hal::MasterSample& sample, bool master_ok,
                             const CycleInfo& info) noexcept {
  stepped_this_cycle_ = false;
  if (!sm_.operational() || (sm_.following() && !master_ok)) {
    return;
  }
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
  const GuardVerdict v = guard_.check(last_output_.joint_command, measured_,
                                      last_output_.error_slave.head<3>().norm(), sm_.following());
  if (v.fault == FaultReason::kTrackingError) {
    tracking_fault(info.wake_ns, "commanded", v.tracking_error_m);
  } else if (v.fault != FaultReason::kNone) {
    enter_fault(v.fault, info.wake_ns, v.detail);
  } else {
    command_ = v.command;
  }
}

// Step 7 (first half): tracking statistics against the hand's reference, the limit counters and
// the tip speed clamp's edge.
void TeleopApp::update_tracking(hal::TimeNs now_ns) noexcept {
  measured_tip_ = controller_->chain().forward(measured_).translation();
  if (sm_.following() && !stepped_this_cycle_) {
    tracking_.gap();  // no step, no reference: last_output_ is an earlier cycle's
  } else if (sm_.following()) {
    const TrackingCheck check = tracking_.follow(last_output_, measured_tip_);
    if (check.exceeded) {
      tracking_fault(now_ns, "measured", check.error_m);
    }
    counters_.limited_cycles += last_output_.flags.limited() ? 1U : 0U;
    counters_.near_singular_cycles += last_output_.flags.near_singular ? 1U : 0U;
  } else {
    tracking_.idle();
  }
  const bool tip_clamped = sm_.operational() && last_output_.flags.tip_speed_limited;
  counters_.tip_speed_limited_cycles += tip_clamped ? 1U : 0U;
  if (tip_clamped && !tip_clamped_prev_) {
    events_.emit(EventCode::kTipSpeedClamp, Severity::kWarning, now_ns, {},
                 cfg_.safety.max_tip_speed_m_s);
  }
  tip_clamped_prev_ = tip_clamped;
  // Tip / orientation limited by a joint (tip-first IK): status, counters, a rate-limited line.
  const bool following = sm_.following() && stepped_this_cycle_;
  const std::pair<TaskLimitReporter*, const control::TaskOutcome*> tasks[] = {
      {&tip_limit_, &last_output_.tip_outcome},
      {&orientation_limit_, &last_output_.orientation_outcome}};
  for (const auto& [reporter, outcome] : tasks) {
    if (reporter->update(*outcome, following, now_ns)) {
      const TaskLimitStatus& s = reporter->status();
      events_.emit(
          reporter == &tip_limit_ ? EventCode::kTipLimited : EventCode::kOrientationLimited,
          Severity::kWarning, now_ns, limit_kind_text(s.upper, s.position),
          static_cast<double>(s.joint + 1));
    }
  }
}

// Step 7 (second half): the servo latency from the command the previous cycle sent and the
// position the drives sampled at its SYNC (read in step 3 of this cycle); in mode `identified` the
// controller compensates the valid estimate.
void TeleopApp::identify_latency(hal::TimeNs now_ns) noexcept {
  const double latency_s = latency_.update(sent_prev_, sent_prev_valid_, measured_);
  if (latency_s >= 0.0) {
    (void)controller_->set_latency(latency_s);
  }
  latency_.set_compensated(controller_->latency_target_s());
  if (latency_.take_report_edge()) {
    const LatencyStatus& l = latency_.report();
    events_.emit(EventCode::kLatencyIdentified, Severity::kInfo, now_ns,
                 teleop::to_name(kLatencyModeNames, l.mode, "?"), l.identified_s * 1e3,
                 l.compensated_s * 1e3, l.excitation_s);
  }
  sent_prev_ = command_;
  sent_prev_valid_ = sm_.operational();
}

// Step 6 (after the send): how old the master sample was when the targets computed from it left
// for the bus. Counted in the cycles that sent targets (operational) from a valid sample.
void TeleopApp::note_sample_age(const hal::MasterSample& sample) noexcept {
  if (!stepped_this_cycle_ || sample.status != hal::MasterStatus::kOk) {
    return;
  }
  loop_.note_sample_age(clock_.now_ns() - sample.timestamp_ns);
}

// The seven steps of docs/architecture.md, "The data path of one cycle".
bool TeleopApp::on_cycle(const CycleInfo& info) noexcept {
  cycle_ = info.cycle;
  const hal::TimeNs now = info.wake_ns;  // 1. woken by RtLoop at the cycle's deadline
  master_->poll(now);                    // 2. the master sample (a stepped mock/replay produces)
  const hal::MasterSample sample = master_->latest(now);
  note_loop_gap(info);                                        //    how long the loop was blind
  const hal::canopen::CycleFeedback& fb = read_drives(info);  // 3. drive feedback and faults
  const bool master_ok = judge_operator(sample, now);         // 4. commands, master, clutch
  control_step(sample, master_ok, info);                      // 5. control step, command guard
  render_force(sample, master_ok, info);                      //    the master's force
  rt_drives().write_commands(command_);                       // 6. targets, SYNC, heartbeat
  note_sample_age(sample);                                    //    the sample's age at send
  update_tracking(now);                                       // 7. tracking, fixtures, latency,
  update_fixtures(now);                                       //    status, telemetry
  identify_latency(now);
  publish(info, sample, fb);
  record(info, sample, fb);
  cycle_counter_.fetch_add(1, std::memory_order_release);
  const bool ended = end_ns_ != 0 && now >= end_ns_;
  return !ended && !pending_reset_;
}

}  // namespace teleop::daemon
