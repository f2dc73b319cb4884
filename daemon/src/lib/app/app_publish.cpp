// TeleopApp: status snapshot and telemetry record of each cycle (RT-safe).
#include <cmath>
#include <limits>

#include "teleop/daemon/app/teleop_app.hpp"

namespace teleop::daemon {
namespace {
/// Cycles between two recomputations of the timing percentiles (they walk ~1900 bins).
constexpr std::uint64_t kStatsEvery = 100;
}  // namespace

void TeleopApp::publish(const CycleInfo& info, const hal::MasterSample& sample,
                        const hal::canopen::CycleFeedback& fb) noexcept {
  snapshot_.t_ns = info.wake_ns;
  snapshot_.state = sm_.state();
  snapshot_.master_valid = sample.status == hal::MasterStatus::kOk;
  copy_fixed_text(snapshot_.master_status, hal::master_status_name(sample.status));
  const bool has_message = sample.status == hal::MasterStatus::kError ||
                           sample.status == hal::MasterStatus::kNotCalibrated || sample.force_fault;
  copy_fixed_text(snapshot_.master_message, has_message ? sample.error.view() : std::string_view{});
  if (sample.force_fault && !snapshot_.master_force_fault) {
    events_.emit(EventCode::kMasterForceFault, Severity::kError, info.wake_ns, sample.error.view());
  }
  snapshot_.master_force_fault = sample.force_fault;
  const bool uncalibrated = sample.status == hal::MasterStatus::kNotCalibrated;
  if (uncalibrated && !master_uncalibrated_) {
    events_.emit(EventCode::kMasterCalibration, Severity::kWarning, info.wake_ns,
                 sample.error.view());
  } else if (!uncalibrated && master_uncalibrated_ && sample.status == hal::MasterStatus::kOk) {
    events_.emit(EventCode::kMasterCalibration, Severity::kInfo, info.wake_ns, "calibrated");
  }
  if (uncalibrated || sample.status == hal::MasterStatus::kOk) {
    master_uncalibrated_ = uncalibrated;
  }
  snapshot_.clutch_engaged = sm_.following();
  snapshot_.scale_k = scale_k_;
  if (info.cycle % kStatsEvery == 0) {
    snapshot_.loop = loop_.timing().summary();
  } else {
    snapshot_.loop.cycles = loop_.timing().cycles;
    snapshot_.loop.overruns = loop_.timing().overruns;
  }
  snapshot_.loop.stalls = counters_.loop_stalls;
  snapshot_.loop.longest_stall_ms = static_cast<double>(counters_.longest_stall_ns) * 1e-6;
  snapshot_.tracking_error_m = sm_.following() ? last_output_.error_master.norm() : 0.0;
  snapshot_.tracking_error_rms_m = tracking_.stats().measured_rms();
  snapshot_.tracking_error_max_m = tracking_.stats().measured_max;
  snapshot_.command_error_rms_m = tracking_.stats().command_rms();
  snapshot_.command_error_max_m = tracking_.stats().command_max;
  snapshot_.latency = latency_.report();
  snapshot_.hand_error_rms_m = tracking_.stats().hand_measured_rms();
  snapshot_.hand_error_max_m = tracking_.stats().hand_measured_max;
  snapshot_.hand_error_settled_max_m = tracking_.stats().hand_measured_settled_max;
  snapshot_.hand_command_error_rms_m = tracking_.stats().hand_command_rms();
  snapshot_.hand_command_error_max_m = tracking_.stats().hand_command_max;
  snapshot_.master_speed_m_s = master_monitor_.speed_m_s();
  snapshot_.tip_speed_limited_cycles = counters_.tip_speed_limited_cycles;
  snapshot_.tip_limit = tip_limit_.status();
  snapshot_.orientation_limit = orientation_limit_.status();
  const int n = std::min<int>(fb.joints, static_cast<int>(kMaxStatusDrives));
  for (int j = 0; j < n; ++j) {
    const auto ju = static_cast<std::size_t>(j);
    DriveReport& d = snapshot_.drives.at(ju);
    const hal::canopen::DriveStatus& s = fb.drives.at(ju);
    d.statusword = s.statusword;
    d.enabled = s.state == hal::canopen::Cia402State::kOperationEnabled;
    d.fault = s.state == hal::canopen::Cia402State::kFault ||
              s.state == hal::canopen::Cia402State::kFaultReactionActive || !s.heartbeat_ok;
    copy_fixed_text(d.state, hal::canopen::cia402_state_name(s.state));
    d.position = fb.positions.at(ju);
    d.command = j < teleop::kSlaveJoints ? command_(j) : 0.0;
  }
  if (info.cycle % kStatsEvery == 0) {
    for (std::size_t b = 0; b < snapshot_.bus_count; ++b) {
      snapshot_.buses.at(b).load_percent = bus_load_percent(b);
    }
  }
  for (int i = 0; i < fb.faults.count; ++i) {
    const auto& f = fb.faults.items[static_cast<std::size_t>(i)];
    if (f.kind == hal::canopen::FaultKind::kBusOff && f.bus >= 0 &&
        static_cast<std::size_t>(f.bus) < snapshot_.bus_count) {
      snapshot_.buses.at(static_cast<std::size_t>(f.bus)).bus_off = true;
    }
  }
  status_.store(snapshot_);
}

void TeleopApp::record(const CycleInfo& info, const hal::MasterSample& sample,
                       const hal::canopen::CycleFeedback& fb) noexcept {
  if (telemetry_ == nullptr) {
    return;
  }
  (void)fb;
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  TelemetryRecord r;
  r.t_ns = info.deadline_ns;
  r.cycle = info.cycle;
  r.state = sm_.state();
  r.clutch = sm_.following();
  r.master_buttons = sample.buttons;
  r.scale_k = scale_k_;
  r.master_raw_m = sample.position_m;
  // The master position the controller's filter gave this cycle (StepOutput), NaN in a cycle the
  // controller did not step (not operational, or holding through a stale gap).
  if (stepped_this_cycle_) {
    const teleop::Vector3& f = last_output_.master_filtered;
    r.master_filt_m = {f.x(), f.y(), f.z()};
  } else {
    r.master_filt_m = {kNan, kNan, kNan};
  }
  const teleop::Vector3& c = last_output_.commanded_pose.position;
  r.slave_cmd_m = {c.x(), c.y(), c.z()};
  r.slave_meas_m = {measured_tip_.x(), measured_tip_.y(), measured_tip_.z()};
  const teleop::Vector3& e = last_output_.error_master;
  r.error_m = {e.x(), e.y(), e.z()};
  static_assert(kTelemetryJoints == teleop::kSlaveJoints, "one telemetry column per joint");
  for (int j = 0; j < kTelemetryJoints; ++j) {
    r.joint_cmd.at(static_cast<std::size_t>(j)) = command_(j);
    r.joint_meas.at(static_cast<std::size_t>(j)) = measured_(j);
  }
  r.wake_latency_us = static_cast<double>(info.wake_ns - info.deadline_ns) / 1000.0;
  r.compute_us = static_cast<double>(clock_.now_ns() - info.wake_ns) / 1000.0;
  r.overruns = loop_.timing().overruns;
  // The joint that limits the tip / the orientation this cycle: +j at its upper bound, -j at its
  // lower (1-based), 0 when not limited.
  auto limit_column = [](const TaskLimitStatus& s) {
    return s.limited ? (s.upper ? 1 : -1) * (s.joint + 1) : 0;
  };
  r.tip_limit_joint = limit_column(tip_limit_.status());
  r.orientation_limit_joint = limit_column(orientation_limit_.status());
  if (sm_.following() && stepped_this_cycle_) {
    const teleop::Vector3& ref = last_output_.reference_position;
    const teleop::Vector3& hand = last_output_.hand_reference_position;
    const teleop::Vector3& demand = last_output_.predicted_reference_position;
    r.slave_ref_m = {ref.x(), ref.y(), ref.z()};
    r.hand_ref_m = {hand.x(), hand.y(), hand.z()};
    r.demand_ref_m = {demand.x(), demand.y(), demand.z()};
  } else {
    r.slave_ref_m = {kNan, kNan, kNan};
    r.hand_ref_m = {kNan, kNan, kNan};
    r.demand_ref_m = {kNan, kNan, kNan};
  }
  const FixtureStatus& f = snapshot_.fixtures;
  r.axis_distance_m = f.axis_distance_m;
  r.depth_m = f.depth_m;
  r.to_stop_m = f.to_stop_m;
  r.fixture_contact = contact_prev_;
  r.force_n = snapshot_.haptics.force_n;
  r.passivity_energy_j = snapshot_.haptics.energy_j;
  telemetry_->push(r);
}

}  // namespace teleop::daemon
