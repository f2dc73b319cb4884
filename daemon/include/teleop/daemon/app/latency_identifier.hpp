#pragma once
// The servo latency as the loop sees it (cycle step 7): identified online from the joint command
// each cycle sends and the joint position the drives report for the instant it was sent
// (control::LatencyEstimator), reported in every mode, and given to the controller's latency
// compensation in mode `identified` once the estimate is valid (mapping.latency_compensation,
// docs/control.md "Servo latency identification"). RT-safe after construction.
#include <cstdint>

#include "teleop/control/latency_estimator.hpp"
#include "teleop/core/types.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/exchange/status_snapshot.hpp"

namespace teleop::daemon {

/// Runs the estimator and decides the latency the controller compensates.
class LatencyIdentifier {
 public:
  /// A valid estimate that moved this far from the last one reported is reported again [s].
  static constexpr double kReportChangeS = 0.5e-3;

  /// From mapping.latency_compensation and the loop period; allocates here only.
  LatencyIdentifier(const LatencyCompensationSection& section, double period_s);

  /// One cycle: `sent` the joint command sent in the previous cycle (non-finite or
  /// `have_sent` false: none was sent, a gap), `measured` the joint position read in this cycle
  /// (sampled at the SYNC that followed `sent`). Returns the latency the controller should
  /// compensate [s], or a negative value when it should keep the one it has.
  double update(const teleop::JointVector& sent, bool have_sent,
                const teleop::JointVector& measured) noexcept;

  /// True once after a valid estimate first appears or moves by kReportChangeS (for the journal).
  [[nodiscard]] bool take_report_edge() noexcept;

  /// The current report; `compensated_s` is what set_compensated() was last told.
  [[nodiscard]] const LatencyStatus& report() const noexcept { return report_; }
  /// Records the latency the controller compensates now (its clamped target) [s].
  void set_compensated(double latency_s) noexcept { report_.compensated_s = latency_s; }

 private:
  control::LatencyEstimator estimator_;
  LatencyMode mode_;
  LatencyStatus report_;
  double reported_s_{-1.0};  ///< the estimate last announced (negative: none yet) [s]
  bool report_edge_{false};
  std::uint32_t cycles_since_estimate_{0};
};

}  // namespace teleop::daemon
