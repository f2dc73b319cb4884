#pragma once
// Servo latency compensation: the slave's measured pose follows the command a latency L later
// (bus transport, the drive's interpolation and servo). The controller therefore commands the pose
// the hand reference will have L ahead, predicted from the voluntary-motion estimate (v, a) of the
// master, never from raw differences:
//   offset = g(|v|) r(t) (v h + a h^2 / 2),   |offset| <= max_offset_m,
// with h the horizon (L, at most max_horizon_s, slewed at kHorizonSlewPerS when L changes),
// g(s) = s^2 / (s^2 + s0^2) fading the prediction out below about s0 = min_speed_m_s, and r the
// ramp-in after each anchoring (0 -> 1 over ramp_in_s, a smoothstep), so engaging never jumps and a
// clutch stroke never carries a prediction across. Equations: docs/control.md.
// noexcept and allocation-free after construction.
#include <vector>

#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Parameters of the latency compensation.
struct LatencyCompensationConfig {
  double latency_s{0.0};        ///< latency to compensate at start [s]; 0 = none (set_latency())
  double max_horizon_s{0.02};   ///< the horizon never exceeds this [s]
  double min_speed_m_s{0.002};  ///< master speed s0 below which the prediction fades out [m/s]
  double ramp_in_s{0.1};        ///< ramp-in of the prediction after each anchoring [s]
  double max_offset_m{0.001};   ///< largest prediction offset, master frame [m]
  /// Bandwidth of the motion tracker used when the master filter has no motion model [Hz].
  double tracker_bandwidth_hz{8.0};
};

/// The rules of `config` for control period `period_s` (fields named as in the struct).
std::vector<FieldIssue> validate(const LatencyCompensationConfig& config, double period_s);

/// The predictor of the master reference (see the file comment).
class ReferencePredictor {
 public:
  /// Largest change of the horizon per second when the latency changes [s/s].
  static constexpr double kHorizonSlewPerS = 0.01;

  /// Throws ParameterError naming the bad field.
  ReferencePredictor(const LatencyCompensationConfig& config, double period_s);

  /// Sets the latency to compensate [s], clamped to [0, max_horizon_s]; the horizon moves to it
  /// at kHorizonSlewPerS. Returns false (and changes nothing) if `latency_s` is not finite.
  bool set_latency(double latency_s) noexcept;
  /// A new anchor: the prediction starts again from zero and ramps in.
  void restart() noexcept;
  /// The offset of this cycle from the voluntary velocity `v` [m/s] and acceleration `a`
  /// [m/s^2] (master frame), `dt_s` [s] after the previous cycle.
  Vector3 offset(const Vector3& v, const Vector3& a, double dt_s) noexcept;

  /// The horizon in use [s] (before the speed fade and the ramp).
  [[nodiscard]] double horizon_s() const noexcept { return horizon_s_; }
  /// The latency the horizon moves to [s].
  [[nodiscard]] double target_s() const noexcept { return target_s_; }
  /// The configuration.
  [[nodiscard]] const LatencyCompensationConfig& config() const noexcept { return config_; }

 private:
  LatencyCompensationConfig config_;
  double horizon_s_{0.0};
  double target_s_{0.0};
  double since_anchor_s_{0.0};
};

}  // namespace teleop::control
