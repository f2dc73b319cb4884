#pragma once
// The teleoperation application: master device, buses and drives, controller and state machine,
// wired into the 1 kHz cycle (docs/architecture.md, "The data path of one cycle"). The same object
// runs on the real clock (its own SCHED_FIFO thread, see main.cpp) and on a SimClock (--sim-time,
// tests: single-threaded and deterministic; the SimClock's hooks step the mock master and the
// emulated buses' drives). Emulated drives sit behind their bus's CanChannel (BusSet): the app
// never steps them.
//
// Threads: start(), run() and shutdown() are called from one thread (the loop thread). The status
// seqlock, the command ring, the event queue and the telemetry sink are the only things other
// threads touch.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "teleop/control/haptic_renderer.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/daemon/app/bus_setup.hpp"
#include "teleop/daemon/app/clutch.hpp"
#include "teleop/daemon/app/command_guard.hpp"
#include "teleop/daemon/app/ik_limit_report.hpp"
#include "teleop/daemon/app/latency_identifier.hpp"
#include "teleop/daemon/app/master_monitor.hpp"
#include "teleop/daemon/app/state_machine.hpp"
#include "teleop/daemon/app/tracking_monitor.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/exchange/command_channel.hpp"
#include "teleop/daemon/exchange/control_command.hpp"
#include "teleop/daemon/exchange/event_queue.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"
#include "teleop/daemon/exchange/telemetry_record.hpp"
#include "teleop/daemon/loop/rt_loop.hpp"
#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/core/seqlock.hpp"
#include "teleop/hal/master/master_device.hpp"

namespace teleop::daemon {

/// Receives one TelemetryRecord per cycle (the recorder); must be real-time safe.
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  /// Takes a copy of `record`; never blocks (drops and counts when full).
  virtual void push(const TelemetryRecord& record) noexcept = 0;
};

/// Counters of things that happened (for tests and the summary).
struct AppCounters {
  std::uint64_t engagements{0};           ///< ready -> following
  std::uint64_t faults{0};                ///< transitions to fault
  std::uint64_t fault_resets{0};          ///< fault -> ready
  std::uint64_t refused_engagements{0};   ///< engagement edges refused (invalid master)
  std::uint64_t limited_cycles{0};        ///< following cycles in which a controller limit acted
  std::uint64_t near_singular_cycles{0};  ///< following cycles with DLS damping active
  std::uint64_t tip_speed_limited_cycles{0};  ///< cycles the tip speed clamp (safety) acted in
  std::uint64_t loop_stalls{0};               ///< wake-to-wake gaps past the master's stale age
  hal::TimeNs longest_stall_ns{0};            ///< the longest such gap [ns]
  std::uint64_t refused_commands{0};          ///< socket commands answered with a refusal
  hal::TimeNs last_fault_ns{0};               ///< loop time of the last fault transition [ns]
  std::uint64_t last_fault_cycle{0};          ///< cycle of the last fault transition
  FaultReason last_fault_reason{FaultReason::kNone};  ///< its reason
};

/// The application.
class TeleopApp final : public CycleHandler {
 public:
  /// Builds every component from `cfg` (throws on a device or bus that cannot be opened).
  /// `cfg`, `clock` and `events` must outlive the app.
  TeleopApp(const DaemonConfig& cfg, hal::Clock& clock, EventQueue& events);
  ~TeleopApp() override;
  TeleopApp(const TeleopApp&) = delete;
  TeleopApp& operator=(const TeleopApp&) = delete;

  /// Non-RT: starts the master, configures and enables the drives (init -> configuring drives ->
  /// enabling -> ready). On failure the state becomes fault and the exception is rethrown.
  void start();
  /// Runs cycles until `stop` is set or `duration_s` [s] of loop time passed (0 = no limit). A
  /// fault keeps cycling (slave holds, SYNC continues). A fault-reset command is carried out
  /// between cycles (drive fault reset + enable are non-RT), then cycling resumes.
  void run(const std::atomic<bool>& stop, double duration_s);
  /// Non-RT: stopping -> quick stop, disable drives, stop the master -> stopped. Never throws.
  void shutdown() noexcept;

  /// One cycle (RT). See docs/architecture.md.
  bool on_cycle(const CycleInfo& info) noexcept override;

  /// Published status (read from any thread).
  [[nodiscard]] const hal::Seqlock<StatusSnapshot>& status() const noexcept { return status_; }
  /// Commands for the loop (the control socket is the single producer; command_channel.hpp).
  [[nodiscard]] CommandChannel& commands() noexcept { return commands_; }
  /// Non-RT messages (start-up, fault reset, shutdown errors) go here in full; without one they
  /// go to the event queue (truncated to an event's text size).
  void set_message_sink(std::function<void(Severity, const std::string&)> sink) {
    message_sink_ = std::move(sink);
  }
  /// Told on the loop thread when a blocking service step (fault reset, each shutdown step) begins
  /// and when the cycle resumes (before run()); nullptr = none.
  void set_service_listener(ServiceListener* listener) noexcept { service_ = listener; }
  /// Installs the telemetry sink (before run()); nullptr = none.
  void set_telemetry_sink(TelemetrySink* sink) noexcept { telemetry_ = sink; }
  /// Loop timing (loop thread, or after run()).
  [[nodiscard]] const LoopTiming& timing() const noexcept { return loop_.timing(); }
  /// Tracking statistics while following.
  [[nodiscard]] const TrackingStats& tracking() const noexcept { return tracking_.stats(); }
  /// The servo latency: identified online and compensated.
  [[nodiscard]] const LatencyStatus& latency() const noexcept { return latency_.report(); }
  /// What kept the tool tip / the orientation from its demand (tip-first IK).
  [[nodiscard]] const TaskLimitStatus& tip_limit() const noexcept { return tip_limit_.status(); }
  [[nodiscard]] const TaskLimitStatus& orientation_limit() const noexcept {
    return orientation_limit_.status();
  }
  /// Cycle counter, incremented at the end of every cycle (the watchdog supervisor reads it).
  [[nodiscard]] const std::atomic<std::uint64_t>& cycle_counter() const noexcept {
    return cycle_counter_;
  }
  /// Event counters.
  [[nodiscard]] const AppCounters& counters() const noexcept { return counters_; }
  /// Current state.
  [[nodiscard]] DaemonState state() const noexcept { return sm_.state(); }
  /// The drive system (tests).
  [[nodiscard]] hal::canopen::DriveSystem& drives() noexcept { return *drives_; }
  /// The buses (tests: the emulated buses and drives).
  [[nodiscard]] BusSet& buses() noexcept { return *buses_; }
  /// The master device (tests).
  [[nodiscard]] hal::MasterDevice& master() noexcept { return *master_; }
  /// Average bus load of bus `index` since start [%] (in-memory buses: measured; SocketCAN:
  /// the computed nominal budget).
  [[nodiscard]] double bus_load_percent(std::size_t index) const noexcept;

 private:
  // The steps of one cycle (app_cycle.cpp; docs/architecture.md, "The data path of one cycle").
  const hal::canopen::CycleFeedback& read_drives(const CycleInfo& info) noexcept;
  bool judge_operator(const hal::MasterSample& sample, hal::TimeNs now_ns) noexcept;
  void control_step(const hal::MasterSample& sample, bool master_ok,
                    const CycleInfo& info) noexcept;
  void update_tracking(hal::TimeNs now_ns) noexcept;
  void identify_latency(hal::TimeNs now_ns) noexcept;
  void note_sample_age(const hal::MasterSample& sample) noexcept;
  // The fixtures and the force (app_fixtures.cpp).
  void render_force(const hal::MasterSample& sample, bool master_ok,
                    const CycleInfo& info) noexcept;
  void update_fixtures(hal::TimeNs now_ns) noexcept;
  /// Applies a fixture command; returns the ack message ("" when done) and sets `result`.
  const char* change_fixtures(const FixtureChange& change, hal::TimeNs now_ns,
                              CommandResult& result) noexcept;
  /// The fixtures in use into the status snapshot (after a change; not every cycle).
  void publish_fixture_config() noexcept;
  /// Zero force now (renderer and device).
  void zero_force() noexcept;

  // The operator's commands (app_commands.cpp).
  void handle_commands(hal::TimeNs now_ns) noexcept;
  void handle_stop_requests(hal::TimeNs now_ns) noexcept;
  /// Answers command `id` in the snapshot (the server replies from it) and logs it.
  void ack(std::uint64_t id, CommandType type, CommandResult result, std::string_view message,
           hal::TimeNs now_ns) noexcept;
  /// Answers a remote engage taken this cycle with what the clutch step made of it.
  void finish_engage_request(const Transition& t, const hal::MasterSample& sample,
                             hal::TimeNs now_ns) noexcept;
  /// Step 1: the wake-to-wake gap (loop stalls: re-anchor or fault).
  void note_loop_gap(const CycleInfo& info) noexcept;
  void check_drive_faults(const hal::canopen::CycleFeedback& fb) noexcept;
  void enter_fault(FaultReason reason, hal::TimeNs now_ns, const char* detail) noexcept;
  void tracking_fault(hal::TimeNs now_ns, const char* which, double error_m) noexcept;
  void log_transition(const Transition& t, hal::TimeNs now_ns) noexcept;
  void publish(const CycleInfo& info, const hal::MasterSample& sample,
               const hal::canopen::CycleFeedback& fb) noexcept;
  void record(const CycleInfo& info, const hal::MasterSample& sample,
              const hal::canopen::CycleFeedback& fb) noexcept;
  void perform_fault_reset();
  /// command_ := the target each drive holds now (after enable: its actual position); the
  /// controller restarts from it.
  void hold_drive_targets() noexcept;
  /// The cycles take commands from now on (end of start-up, end of a fault reset); what was
  /// queued before is dropped.
  void begin_taking_commands() noexcept;
  void message(Severity severity, const std::string& text);
  void log_stop_outcomes(const char* what, const hal::canopen::StopReport& report);
  /// The two sides of drives_, kept apart by type: the cycle (app_cycle.cpp) uses only the
  /// real-time interface, the service steps (start, fault reset, shutdown) only the blocking one.
  hal::canopen::DriveCycle& rt_drives() noexcept { return *drives_; }
  hal::canopen::DriveServices& drive_services() noexcept { return *drives_; }
  void service_step(ServiceStep step) noexcept {
    if (service_ != nullptr) {
      service_->begin_step(step);
    }
  }

  const DaemonConfig& cfg_;
  hal::Clock& clock_;
  EventQueue& events_;
  /// The master was last seen not calibrated (the change goes to the journal; a force fault's
  /// previous state is the snapshot's).
  bool master_uncalibrated_{false};
  std::unique_ptr<hal::MasterDevice> master_;
  std::unique_ptr<BusSet> buses_;
  std::unique_ptr<hal::canopen::DriveSystem> drives_;
  std::unique_ptr<control::TeleopController> controller_;
  control::HapticRenderer haptics_;  ///< the force for the master (haptics:)
  // The cycle's small parts (loop thread only), built from cfg_ and the controller's limits.
  MasterMonitor master_monitor_;
  Clutch clutch_;
  CommandGuard guard_;
  TrackingMonitor tracking_;
  LatencyIdentifier latency_;
  bool stepped_this_cycle_{false};  ///< the controller stepped in this cycle (last_output_ is new)
  StateMachine sm_;
  RtLoop loop_;
  hal::Seqlock<StatusSnapshot> status_;
  CommandChannel commands_;
  TelemetrySink* telemetry_{nullptr};
  ServiceListener* service_{nullptr};
  std::function<void(Severity, const std::string&)> message_sink_;
  std::atomic<std::uint64_t> cycle_counter_{0};
  AppCounters counters_;
  std::vector<double> budget_load_percent_;    // per bus, computed at start
  std::vector<hal::TimeNs> busy_at_start_ns_;  // in-memory bus busy time when run() began

  // Cycle state (loop thread only).
  StatusSnapshot snapshot_{};
  teleop::JointVector command_{teleop::JointVector::Zero()};
  teleop::JointVector measured_{teleop::JointVector::Zero()};
  control::StepOutput last_output_{};
  teleop::Vector3 measured_tip_{teleop::Vector3::Zero()};  ///< FK of measured_ [m]
  bool pending_reset_{false};
  std::uint64_t reset_ack_id_{0};   ///< the fault-reset command, answered once the reset ran
  std::uint64_t engage_ack_id_{0};  ///< a remote engage, answered after this cycle's clutch step
  std::uint64_t stop_seen_{0};      ///< the stop requests acted on (CommandChannel stop lane)
  hal::TimeNs prev_wake_ns_{0};     ///< the previous cycle's wake-up (0: none since run began)
  hal::TimeNs stall_hold_ns_{0};    ///< a longer wake-to-wake gap is a stall (re-anchor) [ns]
  hal::TimeNs stall_fault_ns_{0};   ///< a longer one while following faults [ns]
  std::array<double, 3> scale_k_{1.0, 1.0, 1.0};  // motion scale k per axis (mapping.k, set-scale)
  std::string scale_refusal_;  // set-scale answer for k out of range (built in the constructor)
  hal::TimeNs start_ns_{0};
  hal::TimeNs end_ns_{0};  // 0 = no duration limit
  std::uint64_t cycle_{0};
  bool tip_clamped_prev_{false};         ///< the tip speed clamp acted in the previous cycle
  TaskLimitReporter tip_limit_;          ///< what kept the tool tip from its demand
  TaskLimitReporter orientation_limit_;  ///< what kept the orientation from its demand
  teleop::JointVector sent_prev_{teleop::JointVector::Zero()};  ///< previous cycle's command
  bool sent_prev_valid_{false};  ///< the previous cycle sent a command to enabled drives
  /// `contact_prev_` value of the depth stop (regions are 0.., the workspace kWorkspaceRegion).
  static constexpr int kStopContact = 100;
  /// A fixture contact ends this far from the boundary [m] (it begins at
  /// control::FixtureSet::kContactBandM).
  static constexpr double kReleaseBandM = 5e-4;
  control::HapticOutput last_force_{};  ///< this cycle's force
  int contact_prev_{-1};                ///< the fixture contact of the previous cycle
  bool passivity_prev_{false};          ///< the passivity controller acted in the previous cycle
};

}  // namespace teleop::daemon
