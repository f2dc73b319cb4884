#pragma once
// What teleopd does around its blocking service steps (start-up, fault reset, shutdown): the loop
// thread leaves SCHED_FIFO for normal scheduling while a step runs and takes it back for the cycle
// (the waits must not starve the drive peers, the logger or the watchdog supervisor), the progress
// record the watchdog supervisor reads is kept, and systemd is told: STOPPING=1 when the stop
// begins, STATUS= naming what each step waits for, EXTEND_TIMEOUT_USEC= with the bound of the rest
// of the shutdown.
#include <functional>
#include <string>

#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/daemon/services/systemd_notifier.hpp"

namespace teleop::daemon {

/// The daemon's ServiceListener (main.cpp wires it to TeleopApp).
class ServiceSupervision final : public ServiceListener {
 public:
  /// Receives one warning line (e.g. a scheduling change that was refused).
  using Warn = std::function<void(const std::string&)>;

  /// `cfg`, `notifier` and `progress` must outlive this object.
  ServiceSupervision(const DaemonConfig& cfg, const SystemdNotifier& notifier,
                     ServiceProgress& progress, Warn warn = {});

  /// Call on the loop thread once it runs SCHED_FIFO at cfg.loop.priority: from then on a step
  /// drops the calling thread to SCHED_OTHER and end_steps() raises it again. Without this call
  /// (no real-time, --sim-time) scheduling is never touched.
  void use_realtime() noexcept { realtime_ = true; }
  /// The stop begins (`why`, e.g. "SIGTERM"): STOPPING=1, STATUS= and EXTEND_TIMEOUT_USEC= of the
  /// whole shutdown bound.
  void begin_stop(const std::string& why) noexcept;
  void begin_step(ServiceStep step) noexcept override;
  void end_steps() noexcept override;

  /// True while the calling thread was dropped to normal scheduling by a step.
  [[nodiscard]] bool in_normal_scheduling() const noexcept { return dropped_; }
  /// Scheduling changes made so far (drops + raises).
  [[nodiscard]] int scheduling_changes() const noexcept { return changes_; }

 private:
  void warn(const std::string& text) const;

  const DaemonConfig& cfg_;
  const SystemdNotifier& notifier_;
  ServiceProgress& progress_;
  Warn warn_;
  bool realtime_{false};
  bool dropped_{false};
  int changes_{0};
};

}  // namespace teleop::daemon
