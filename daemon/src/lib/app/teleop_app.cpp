// TeleopApp: construction, start-up, the run loop with fault reset, and shutdown (non-RT parts).
#include "teleop/daemon/app/teleop_app.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <string_view>

#include "teleop/daemon/config/controller_setup.hpp"
#include "teleop/daemon/services/control_protocol.hpp"
#include "teleop/hal/canopen/bus_budget.hpp"
#include "teleop/hal/master/master_factory.hpp"

namespace teleop::daemon {
namespace {
/// `prefix` + `text` cut to `bytes` at a word boundary, with "..." when cut.
std::string short_reason(std::string_view prefix, std::string_view text, std::size_t bytes) {
  std::string out = std::string(prefix) + std::string(text);
  if (out.size() <= bytes) {
    return out;
  }
  std::size_t cut = bytes > 3 ? bytes - 3 : 0;
  const std::size_t space = out.rfind(' ', cut);
  if (space != std::string::npos && space > prefix.size()) {
    cut = space;
  }
  out.resize(cut);
  return out + "...";
}
}  // namespace

TeleopApp::TeleopApp(const DaemonConfig& cfg, hal::Clock& clock, EventQueue& events)
    : cfg_(cfg),
      clock_(clock),
      events_(events),
      controller_(std::make_unique<control::TeleopController>(cfg.slave.robot,
                                                              make_controller_config(cfg))),
      haptics_(cfg.haptics, haptic_device_limits(cfg)),
      master_monitor_(cfg.master, cfg.safety),
      clutch_(cfg.mapping),
      guard_(controller_->limits(), cfg.safety),
      tracking_(cfg.safety.max_tracking_error_m,
                static_cast<std::uint64_t>(std::lround(kTrackingSettleS * cfg.loop.rate_hz))),
      latency_(cfg.mapping.latency_compensation, 1.0 / cfg.loop.rate_hz),
      loop_(clock, cfg.loop.period_ns()) {
  master_ = hal::make_master_device(cfg.master.hal, clock);
  buses_ = std::make_unique<BusSet>(cfg, clock);
  drives_ = std::make_unique<hal::canopen::DriveSystem>(cfg.can.system, buses_->channels(), clock);
  // Faults the blocking drive services see are logged the moment they are seen, with the
  // figures of that moment (the services run outside the cycle, where logging is allowed).
  drive_services().set_service_fault_sink([this](hal::canopen::ServicePhase phase,
                                                 const hal::canopen::DriveFault& fault,
                                                 const std::string& text) {
    message(
        hal::canopen::fault_stops_service(fault) ? Severity::kError : Severity::kWarning,
        std::string("drive fault during ") + hal::canopen::service_phase_name(phase) + ": " + text);
  });
  // Loop stalls are judged like master gaps (app_cycle.cpp, note_loop_gap): at least 2.5 periods.
  const auto at_least = [&cfg](double ms) {
    return static_cast<hal::TimeNs>(
        std::max(ms * 1e6, 2.5 * static_cast<double>(cfg.loop.period_ns())));
  };
  stall_hold_ns_ = at_least(cfg.master.hal.stale_age_ms);
  stall_fault_ns_ = at_least(cfg.master.stale_fault_ms);
  scale_k_ = cfg.mapping.k;  // per axis; status and telemetry report all three
  scale_refusal_ = "k must be " + scale_range_text("..");
  const hal::canopen::BudgetReport budget = hal::canopen::compute_bus_budget(cfg.can.system);
  for (const auto& b : budget.buses) {
    budget_load_percent_.push_back(100.0 * b.nominal_load);
  }
  snapshot_.drive_count = static_cast<std::uint8_t>(cfg.can.system.drives.size());
  snapshot_.bus_count = static_cast<std::uint8_t>(
      std::min<std::size_t>(cfg.can.system.buses.size(), kMaxStatusBuses));
  for (std::size_t i = 0; i < snapshot_.bus_count; ++i) {
    copy_fixed_text(snapshot_.buses.at(i).name, cfg.can.system.buses[i].interface);
  }
  for (std::size_t i = 0; i < cfg.can.system.drives.size() && i < kMaxStatusDrives; ++i) {
    const auto& d = cfg.can.system.drives[i];
    snapshot_.drives.at(i).node_id = d.node_id;
    for (std::size_t b = 0; b < cfg.can.system.buses.size(); ++b) {
      if (cfg.can.system.buses[b].name == d.bus) {
        snapshot_.drives.at(i).bus = static_cast<std::uint8_t>(b);
      }
    }
  }
  snapshot_.scale_k = scale_k_;
  publish_fixture_config();
  snapshot_.loop.period_us = static_cast<double>(cfg.loop.period_ns()) / 1000.0;
  status_.store(snapshot_);
}

TeleopApp::~TeleopApp() {
  master_->stop();
  master_->close();
}

void TeleopApp::log_transition(const Transition& t, hal::TimeNs now_ns) noexcept {
  if (!t.changed) {
    return;
  }
  char text[kEventTextBytes]{};
  const std::string_view from = to_string(t.from);
  const std::string_view to = to_string(t.to);
  std::size_t n = 0;
  auto append = [&](std::string_view s) {
    for (char c : s) {
      if (n + 1 < sizeof(text)) {
        text[n++] = c;
      }
    }
  };
  append(from);
  append(" -> ");
  append(to);
  if (t.reason != FaultReason::kNone && t.reason != FaultReason::kOperatorRequest) {
    append(": ");
    append(to_string(t.reason));
  }
  events_.emit(EventCode::kStateChange,
               t.to == DaemonState::kFault ? Severity::kError : Severity::kInfo, now_ns,
               std::string_view(text, n), static_cast<double>(cycle_));
  snapshot_.state = t.to;
  copy_fixed_text(snapshot_.reason,
                  t.to == DaemonState::kFault ? to_string(t.reason) : std::string_view{});
}

void TeleopApp::message(Severity severity, const std::string& text) {
  if (message_sink_) {
    message_sink_(severity, text);
  } else {
    events_.emit(EventCode::kGeneric, severity, clock_.now_ns(), text);
  }
}

void TeleopApp::start() {
  const hal::TimeNs t0 = clock_.now_ns();
  try {
    master_->open();
    master_->start();
    zero_force();
    log_transition(sm_.begin_configuring(), t0);
    status_.store(snapshot_);
    drive_services().configure();
    log_transition(sm_.begin_enabling(), clock_.now_ns());
    status_.store(snapshot_);
    drive_services().enable();
  } catch (const std::exception& e) {
    // The full text goes to the log; the status gets a shortened reason that still reads.
    const Transition t = sm_.fault(FaultReason::kStartupFailed);
    message(Severity::kCritical, "state " + std::string(to_string(t.from)) + " -> " +
                                     std::string(to_string(t.to)) + ": " +
                                     std::string(to_string(t.reason)) + ": " + e.what());
    snapshot_.state = t.to;
    copy_fixed_text(snapshot_.reason,
                    short_reason("start-up failed: ", e.what(), kStatusTextBytes - 1));
    status_.store(snapshot_);
    throw;
  }
  hold_drive_targets();
  measured_ = command_;
  events_.emit(EventCode::kDrivesEnabled, Severity::kInfo, clock_.now_ns(), {},
               static_cast<double>(rt_drives().joints()));
  // A clutch already held now must be released and pressed again before the slave follows. The
  // master is polled before it is read, as in every cycle (a replay's time 0 may be this poll).
  const hal::TimeNs enabled_ns = clock_.now_ns();
  master_->poll(enabled_ns);
  (void)sm_.update_clutch(clutch_.request(master_->latest(enabled_ns)), false);
  log_transition(sm_.drives_enabled(), clock_.now_ns());
  begin_taking_commands();
  status_.store(snapshot_);
}

void TeleopApp::begin_taking_commands() noexcept {
  // Whatever was queued during the start-up or the fault reset is dropped, and a stop request
  // from then is not acted on later (the server answered it then: "not following").
  stop_seen_ = commands_.stop_requests();
  snapshot_.stop_ack = stop_seen_;
  engage_ack_id_ = 0;
  commands_.set_accepting(true);
}

void TeleopApp::hold_drive_targets() noexcept {
  const auto positions = rt_drives().commanded_positions();
  for (int j = 0; j < teleop::kSlaveJoints; ++j) {
    command_(j) = positions[static_cast<std::size_t>(j)];
  }
  controller_->reset(command_);  // the next engagement re-anchors
}

void TeleopApp::perform_fault_reset() {
  pending_reset_ = false;
  const std::uint64_t id = reset_ack_id_;
  reset_ack_id_ = 0;
  try {
    drive_services().fault_reset();
    drive_services().enable();
  } catch (const std::exception& e) {
    // Drives that did re-enable must not stay in operation enabled while the others are not:
    // every energised drive gets a quick stop, and the target the loop re-sends is the one each
    // drive holds now (the drive layer's target := actual), not the pre-fault command.
    message(Severity::kError, std::string("fault reset failed: ") + e.what());
    try {
      const hal::canopen::StopReport qs = drive_services().quick_stop();
      log_stop_outcomes("quick stop after the failed fault reset", qs);
    } catch (const std::exception& q) {
      message(Severity::kError,
              std::string("quick stop after the failed fault reset: ") + q.what());
    }
    rt_drives().request_quick_stop();
    hold_drive_targets();
    clutch_.release();
    if (id != 0) {
      ack(id, CommandType::kFaultReset, CommandResult::kRejected,
          short_reason("fault reset failed: ", e.what(), kStatusTextBytes - 1), clock_.now_ns());
    }
    begin_taking_commands();
    status_.store(snapshot_);
    return;
  }
  hold_drive_targets();
  master_monitor_.forget_position();
  clutch_.release();
  ++counters_.fault_resets;
  events_.emit(EventCode::kFaultReset, Severity::kInfo, clock_.now_ns(), "operator");
  log_transition(sm_.reset_fault(), clock_.now_ns());
  if (id != 0) {
    ack(id, CommandType::kFaultReset, CommandResult::kOk, "", clock_.now_ns());
  }
  begin_taking_commands();
  status_.store(snapshot_);
}

void TeleopApp::run(const std::atomic<bool>& stop, double duration_s) {
  start_ns_ = clock_.now_ns();
  // A duration past what the clock can count (1e10 s ...) is no limit, not an overflow.
  const double left_s =
      static_cast<double>(std::numeric_limits<hal::TimeNs>::max() - start_ns_) * 1e-9;
  end_ns_ = duration_s > 0.0 && duration_s < left_s
                ? start_ns_ + static_cast<hal::TimeNs>(duration_s * 1e9)
                : 0;
  busy_at_start_ns_.assign(cfg_.can.system.buses.size(), 0);
  for (std::size_t i = 0; i < busy_at_start_ns_.size(); ++i) {
    if (const hal::sim::EmulatedBus* bus = buses_->emulated(i)) {
      busy_at_start_ns_[i] = bus->bus().stats().busy_ns;
    }
  }
  while (!stop.load(std::memory_order_acquire)) {
    prev_wake_ns_ = 0;
    loop_.run(*this, stop);
    if (pending_reset_) {
      commands_.set_accepting(false);
      service_step(ServiceStep::kFaultReset);
      perform_fault_reset();
      if (service_ != nullptr) {
        service_->end_steps();
      }
      continue;
    }
    break;
  }
}

void TeleopApp::shutdown() noexcept {
  const hal::TimeNs now = clock_.now_ns();
  log_transition(sm_.begin_stopping(), now);
  commands_.set_accepting(false);  // the server refuses loop commands from now on
  zero_force();                    // before anything that may block: the hand is released first
  status_.store(snapshot_);
  // Only drives that were energised are stopped (a failed start-up leaves most untouched), each
  // stop waits at most enable_timeout_ms in all, and a drive in fault is counted as such.
  service_step(ServiceStep::kQuickStop);
  try {
    const hal::canopen::StopReport qs = drive_services().quick_stop();
    log_stop_outcomes("quick stop on shutdown", qs);
  } catch (const std::exception& e) {
    message(Severity::kError, std::string("quick stop on shutdown: ") + e.what());
  }
  service_step(ServiceStep::kDisable);
  try {
    const hal::canopen::StopReport off = drive_services().disable();
    log_stop_outcomes("disabling the drives on shutdown", off);
    events_.emit(EventCode::kDrivesDisabled, off.all_done() ? Severity::kInfo : Severity::kError,
                 clock_.now_ns(), {}, static_cast<double>(off.done),
                 static_cast<double>(off.in_fault), static_cast<double>(off.no_response),
                 static_cast<double>(off.not_started));
  } catch (const std::exception& e) {
    message(Severity::kError, std::string("disabling the drives on shutdown: ") + e.what());
  }
  service_step(ServiceStep::kMasterStop);
  master_->stop();
  log_transition(sm_.stopped(), clock_.now_ns());
  status_.store(snapshot_);
}

void TeleopApp::log_stop_outcomes(const char* what, const hal::canopen::StopReport& report) {
  for (int j = 0; j < report.joints; ++j) {
    const hal::canopen::StopOutcome o = report.outcome.at(static_cast<std::size_t>(j));
    if (o == hal::canopen::StopOutcome::kDone) {
      continue;
    }
    const auto& d = cfg_.can.system.drives.at(static_cast<std::size_t>(j));
    message(o == hal::canopen::StopOutcome::kNotStarted ? Severity::kInfo : Severity::kError,
            std::string(what) + ": drive '" + d.name + "' (joint " + std::to_string(j) + ", node " +
                std::to_string(d.node_id) + ") " + hal::canopen::stop_outcome_name(o));
  }
}

double TeleopApp::bus_load_percent(std::size_t index) const noexcept {
  const hal::sim::EmulatedBus* bus = buses_->emulated(index);
  const hal::TimeNs elapsed = clock_.now_ns() - start_ns_;
  if (bus != nullptr && elapsed > 0) {
    const hal::TimeNs base = index < busy_at_start_ns_.size() ? busy_at_start_ns_[index] : 0;
    return 100.0 * static_cast<double>(bus->bus().stats().busy_ns - base) /
           static_cast<double>(elapsed);
  }
  return index < budget_load_percent_.size() ? budget_load_percent_[index] : 0.0;
}

}  // namespace teleop::daemon
