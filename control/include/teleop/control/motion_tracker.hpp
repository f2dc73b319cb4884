#pragma once
// A third-order kinematic tracker (position, velocity, acceleration) on a smooth signal, per axis:
// the voluntary-motion estimate that latency compensation predicts from when the master filter
// has no motion model of its own (every kind but the tremor canceller). It runs on the *filtered*
// master, so the noise it sees is what the filter left.
//
// Each sample: predict x = F x with F the constant-acceleration transition over dt, then correct
// with the innovation e = y - p by fixed gains (l1, l2/dt, l3/dt^2). The gains put the three
// error poles at z = exp(-2 pi f T) (critically damped, bandwidth f = bandwidth_hz), derived by
// matching the characteristic polynomial of (I - L C) F to (z - z0)^3 (docs/control.md,
// "Latency compensation"). A type-3 loop: a ramp and a constant acceleration are followed without
// steady-state error in position or velocity. noexcept, allocation-free.
#include <Eigen/Core>

namespace teleop::control {

/// Gains of one axis of the tracker for poles at z0 (see the file comment).
struct MotionTrackerGains {
  double l1{0.0};  ///< position gain [1]
  double l2{0.0};  ///< velocity gain [1] (divided by dt when applied)
  double l3{0.0};  ///< acceleration gain [1] (divided by dt^2 when applied)
};

/// The gains that place all three poles of the corrected constant-acceleration tracker at `z0`
/// (0 < z0 < 1).
[[nodiscard]] inline MotionTrackerGains motion_tracker_gains(double z0) noexcept {
  // Characteristic polynomial of (I - L C) F for F = [1 1 1/2; 0 1 1; 0 0 1] (unit dt):
  //   z^3 + (l1 + l2 + l3/2 - 3) z^2 + (3 - 2 l1 - l2 + l3/2) z + (l1 - 1) = 0,
  // matched to (z - z0)^3 = z^3 - 3 z0 z^2 + 3 z0^2 z - z0^3.
  MotionTrackerGains g;
  g.l1 = 1.0 - z0 * z0 * z0;
  const double c2 = 3.0 - 3.0 * z0;       // l1 + l2 + l3/2
  const double c1 = 3.0 * z0 * z0 - 3.0;  // -2 l1 - l2 + l3/2
  g.l3 = c2 + c1 + g.l1;                  // (c2 + c1) = l3 - l1
  g.l2 = c2 - g.l1 - 0.5 * g.l3;
  return g;
}

/// The tracker on N axes.
template <int N>
class MotionTracker {
 public:
  /// Value type.
  using Vec = Eigen::Matrix<double, N, 1>;

  /// `z0`: pole of the error dynamics per sample (from the bandwidth and the sample period).
  explicit MotionTracker(double z0) noexcept : gains_(motion_tracker_gains(z0)) {}

  /// At rest at `value`.
  void reset(const Vec& value) noexcept {
    p_ = value;
    v_.setZero();
    a_.setZero();
  }

  /// Takes sample `y`, `dt_s` [s] after the previous one (> 0).
  void update(const Vec& y, double dt_s) noexcept {
    const Vec p = p_ + v_ * dt_s + 0.5 * a_ * dt_s * dt_s;
    const Vec v = v_ + a_ * dt_s;
    const Vec e = y - p;
    p_ = p + gains_.l1 * e;
    v_ = v + (gains_.l2 / dt_s) * e;
    a_ = a_ + (gains_.l3 / (dt_s * dt_s)) * e;
    if (!p_.allFinite() || !v_.allFinite() || !a_.allFinite()) {
      reset(y.allFinite() ? y : Vec::Zero());
    }
  }

  /// Position estimate [unit].
  [[nodiscard]] const Vec& position() const noexcept { return p_; }
  /// Velocity estimate [unit/s].
  [[nodiscard]] const Vec& velocity() const noexcept { return v_; }
  /// Acceleration estimate [unit/s^2].
  [[nodiscard]] const Vec& acceleration() const noexcept { return a_; }

 private:
  MotionTrackerGains gains_;
  Vec p_{Vec::Zero()};
  Vec v_{Vec::Zero()};
  Vec a_{Vec::Zero()};
};

}  // namespace teleop::control
