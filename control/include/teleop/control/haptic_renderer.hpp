#pragma once
// The force the master renders to the hand (docs/fixtures.md): a spring-damper from the hand's
// deviation from the slave (the commanded slave tip mapped back to the master frame through the
// registration and the scale k), with a deadband, the device's limits (clamp, rise rate, ramp-in
// at engagement, zero at once when inactive) and a passivity observer / controller
// (Hannaford & Ryu 2002) that keeps the energy the display gives the hand bounded.
// Construction validates (throws ParameterError); step() and zero() are noexcept and
// allocation-free.
#include <vector>

#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Settings of the force rendering (YAML `haptics:`).
struct HapticConfig {
  bool enabled{false};              ///< render forces at all (false: step() renders zero)
  double stiffness_n_per_m{300.0};  ///< K of the spring toward the slave, master frame [N/m]
  double damping_n_s_per_m{0.5};    ///< B on the deviation's rate [N s/m], 0..5
  /// Deviations below this render no force; beyond it the spring acts on |d| - deadband (radial)
  /// [m of master motion], 0 <= deadband < 5 mm.
  double deadband_m{5e-5};
  double max_force_n{0.88};   ///< clamp on |F| [N] (the device's continuous rating)
  double rate_n_per_s{20.0};  ///< largest rise of |F| per second [N/s]; drops are immediate
  double ramp_in_s{0.3};      ///< after each engagement the force scales 0 -> 1 over this [s]
  /// The passivity controller on (the observer always runs and reports its energy).
  bool passivity{true};
  double passivity_max_damping_n_s_per_m{20.0};  ///< the controller's largest added damping
  double passivity_tolerance_j{1e-4};            ///< energy deficit the controller lets pass [J]
};

/// The device's limits the settings are checked against.
struct HapticDeviceLimits {
  double peak_force_n{3.3};              ///< nominal peak force [N]
  double max_stiffness_n_per_m{1020.0};  ///< the smallest per-axis rated stiffness [N/m]
  double period_s{0.001};                ///< the loop period the force is updated at [s]
};

/// Every rule the constructor enforces (fields as in HapticConfig); empty = valid.
std::vector<FieldIssue> validate(const HapticConfig& config, const HapticDeviceLimits& device);

/// One cycle's input.
struct HapticInput {
  /// The hand's deviation from the slave, master frame [m]: R_ms^T (k (reference - slave tip)).
  Vector3 deviation_m{Vector3::Zero()};
  /// The master (hand) position this cycle, master frame [m] (the passivity observer's velocity).
  Vector3 hand_position_m{Vector3::Zero()};
  bool active{false};  ///< following with a valid master and no fault; false -> zero at once
  double dt_s{0.001};  ///< time since the previous step [s]
};

/// One cycle's output.
struct HapticOutput {
  Vector3 force_n{Vector3::Zero()};  ///< the force to command, master (device) frame [N]
  /// The spring-damper plus the passivity controller's damping, before ramp, clamp and rate [N].
  Vector3 raw_force_n{Vector3::Zero()};
  /// The passivity observer's energy: what the display absorbed from the hand since engagement,
  /// sum of -F(k-1) . (x(k) - x(k-1)) [J]. With the controller on and neither its damping cap
  /// nor the rise limit binding it stays above -tolerance less one interval's energy (the
  /// sampled observer sees a deficit one interval late); when they bind it can go further
  /// (docs/reference.md#haptic-rendering has the measured figures).
  double energy_j{0.0};
  double passivity_damping{0.0};  ///< damping the controller added this cycle [N s/m]
  double ramp{0.0};               ///< ramp-in factor 0..1
  bool clamped{false};            ///< |F| hit max_force_n
  bool rate_limited{false};       ///< the rise limit acted
};

/// The force renderer.
class HapticRenderer {
 public:
  /// Throws ParameterError naming the field when validate() finds a problem.
  HapticRenderer(const HapticConfig& config, const HapticDeviceLimits& device);

  /// One cycle. Renders zero at once (and restarts the ramp) when disabled, inactive, on a
  /// non-finite input or with dt_s outside (0, 0.05] s; the observer keeps its energy over such a
  /// gap (a wall's stored energy comes back after it).
  HapticOutput step(const HapticInput& in) noexcept;
  /// Zero force now; the next active step ramps in again and the observer restarts from zero
  /// energy (a new engagement).
  void zero() noexcept;
  /// The settings.
  [[nodiscard]] const HapticConfig& config() const noexcept { return config_; }

 private:
  HapticConfig config_;
  HapticDeviceLimits device_;
  Vector3 prev_force_{Vector3::Zero()};      ///< the force commanded last cycle [N]
  Vector3 prev_env_force_{Vector3::Zero()};  ///< its environment part (no passivity term) [N]
  Vector3 prev_deviation_{Vector3::Zero()};  ///< last deviation beyond the deadband [m]
  Vector3 prev_hand_{Vector3::Zero()};       ///< [m]
  double energy_j_{0.0};                     ///< the observer's energy since engagement [J]
  double ramp_{0.0};                         ///< ramp-in factor 0..1
  bool was_active_{false};  ///< the previous step rendered (the rate and observer have a past)
};

}  // namespace teleop::control
