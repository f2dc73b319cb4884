#pragma once
// Tracking statistics (cycle step 7): while following, how far the commanded and the measured
// slave tip are from the reference — the master's motion mapped into slave space by 1/k, i.e.
// the commanded tip plus the controller's slave-space error — and whether the measured error is
// past safety.max_tracking_error_m. The feedback read in a cycle is the position each drive
// sampled at the previous SYNC (CiA 301 synchronous TPDO, docs/reference.md), so the measured tip
// is compared with the previous cycle's reference. RT-safe.
#include <cstdint>

#include "teleop/control/teleop_controller.hpp"
#include "teleop/control/types.hpp"

namespace teleop::daemon {

/// Tracking-error statistics while following [m] (slave space).
struct TrackingStats {
  std::uint64_t samples{0};           ///< cycles in following (command error samples)
  std::uint64_t measured_samples{0};  ///< measured error samples (following, after the first)
  double command_sum_sq{0.0};         ///< sum of |commanded - reference|^2 [m^2]
  double command_max{0.0};            ///< max |commanded - reference| [m]
  double measured_sum_sq{0.0};        ///< sum of |measured - reference|^2 [m^2]
  double measured_max{0.0};           ///< max |measured - reference| [m]
  /// RMS of the command tracking error [m].
  [[nodiscard]] double command_rms() const noexcept;
  /// RMS of the measured tracking error [m].
  [[nodiscard]] double measured_rms() const noexcept;
};

/// The measured tracking error of one cycle, judged.
struct TrackingCheck {
  bool exceeded{false};  ///< the measured error is past the bound (a fault)
  double error_m{0.0};   ///< that error [m]
};

/// Accumulates TrackingStats and judges the measured error.
class TrackingMonitor {
 public:
  /// `max_error_m` [m]: safety.max_tracking_error_m.
  explicit TrackingMonitor(double max_error_m) noexcept : max_error_m_(max_error_m) {}

  /// One following cycle: `out` is the controller's last step, `measured_tip` [m] the forward
  /// kinematics of the feedback read this cycle.
  TrackingCheck follow(const control::StepOutput& out,
                       const control::Vector3& measured_tip) noexcept;
  /// One cycle not following: the next following cycle starts without a reference.
  void idle() noexcept { have_reference_ = false; }

  /// The statistics so far.
  [[nodiscard]] const TrackingStats& stats() const noexcept { return stats_; }

 private:
  double max_error_m_;
  TrackingStats stats_;
  control::Vector3 reference_{control::Vector3::Zero()};  ///< the previous cycle's reference [m]
  bool have_reference_{false};
};

}  // namespace teleop::daemon
