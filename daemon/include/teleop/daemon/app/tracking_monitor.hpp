#pragma once
// Tracking statistics (cycle step 7): while following, how far the commanded and the measured
// slave tip are from two references, each the master's motion mapped into slave space (Xs0 +
// R (Xm - Xm0) / k): the hand's (the raw master sample: what the surgeon did, so filter lag and
// removed tremor count as error) and the controller's (the filtered master: control accuracy).
// Whether the measured error against the controller's reference is past
// safety.max_tracking_error_m is judged here too (a tremor the filter removes is not a fault). The
// feedback read in a cycle is the position each drive sampled at the previous SYNC (CiA 301
// synchronous TPDO, docs/reference.md), so the measured tip is compared with the previous cycle's
// reference. The command is judged against the reference it aims at (the filtered master predicted
// the compensated servo latency ahead; the filtered master itself without compensation). Besides
// the maxima over the whole engagement, "settled" maxima leave out the first settle_cycles of
// each engagement: engaged while the hand moves, the slave starts from rest a servo latency late,
// so the measured error right after engagement is speed x latency whatever the controller does.
// RT-safe.
#include <cstdint>

#include "teleop/control/teleop_controller.hpp"
#include "teleop/core/types.hpp"

namespace teleop::daemon {

/// The settled maxima leave out this much of each engagement [s] (a few servo latencies plus
/// the latency compensation's default ramp-in).
inline constexpr double kTrackingSettleS = 0.1;

/// Tracking-error statistics while following [m] (slave space).
struct TrackingStats {
  std::uint64_t samples{0};               ///< cycles in following (command error samples)
  std::uint64_t measured_samples{0};      ///< measured error samples (following, after the first)
  double command_sum_sq{0.0};             ///< sum of |commanded - reference|^2 [m^2]
  double command_max{0.0};                ///< max |commanded - reference| [m]
  double measured_sum_sq{0.0};            ///< sum of |measured - reference|^2 [m^2]
  double measured_max{0.0};               ///< max |measured - reference| [m]
  double hand_command_sum_sq{0.0};        ///< sum of |commanded - hand reference|^2 [m^2]
  double hand_command_max{0.0};           ///< max |commanded - hand reference| [m]
  double hand_measured_sum_sq{0.0};       ///< sum of |measured - hand reference|^2 [m^2]
  double hand_measured_max{0.0};          ///< max |measured - hand reference| [m]
  double measured_settled_max{0.0};       ///< max |measured - reference| after the settling [m]
  double hand_measured_settled_max{0.0};  ///< max |measured - hand reference| after it [m]
  /// RMS of the command tracking error against the controller's reference [m].
  [[nodiscard]] double command_rms() const noexcept;
  /// RMS of the measured tracking error against the controller's reference [m].
  [[nodiscard]] double measured_rms() const noexcept;
  /// RMS of the command error against the hand's reference [m].
  [[nodiscard]] double hand_command_rms() const noexcept;
  /// RMS of the measured error against the hand's reference [m].
  [[nodiscard]] double hand_measured_rms() const noexcept;
};

/// The measured tracking error of one cycle, judged.
struct TrackingCheck {
  bool exceeded{false};  ///< the measured error is past the bound (a fault)
  double error_m{0.0};   ///< that error [m]
};

/// Accumulates TrackingStats and judges the measured error.
class TrackingMonitor {
 public:
  /// `max_error_m` [m]: safety.max_tracking_error_m; `settle_cycles`: cycles after each
  /// engagement the settled maxima leave out.
  explicit TrackingMonitor(double max_error_m, std::uint64_t settle_cycles = 0) noexcept
      : max_error_m_(max_error_m), settle_cycles_(settle_cycles) {}

  /// One following cycle: `out` is the controller's step of this cycle (its
  /// shaped_reference_position, reference_position and hand_reference_position), `measured_tip`
  /// [m] the forward kinematics of the feedback read this cycle. A held step (or one whose
  /// references are not finite) has no reference: it counts as gap().
  TrackingCheck follow(const control::StepOutput& out,
                       const teleop::Vector3& measured_tip) noexcept;
  /// One cycle not following: the next following cycle starts without a reference.
  void idle() noexcept {
    have_reference_ = false;
    following_cycles_ = 0;
  }
  /// One following cycle without a controller step (a short master gap, a held step after a
  /// loop stall): nothing is judged, and the next step's measured tip is compared with that
  /// step's reference only from the cycle after it (the engagement's settling count goes on).
  void gap() noexcept {
    have_reference_ = false;
    ++following_cycles_;
  }

  /// The statistics so far.
  [[nodiscard]] const TrackingStats& stats() const noexcept { return stats_; }

 private:
  double max_error_m_;
  std::uint64_t settle_cycles_;
  std::uint64_t following_cycles_{0};  ///< cycles since the engagement
  TrackingStats stats_;
  teleop::Vector3 reference_{teleop::Vector3::Zero()};       ///< the previous cycle's reference [m]
  teleop::Vector3 hand_reference_{teleop::Vector3::Zero()};  ///< and the hand's [m]
  bool have_reference_{false};
};

}  // namespace teleop::daemon
