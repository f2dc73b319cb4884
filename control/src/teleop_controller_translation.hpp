#pragma once
// Stage 3 of TeleopController::step(), the translation reference: the master's displacement from
// its anchor in slave-base axes (eq. 4), with the latency-compensated (predicted) master, and the
// discretised PD law of eq. (8) on the references once they are through the fixtures (stage 4).
// Pure functions; noexcept, allocation-free. docs/control.md has the equations.
#include <algorithm>

#include "teleop/core/types.hpp"
#include "teleop_controller_same_bits.hpp"

namespace teleop::control::detail {

/// The master samples one step's translation reference is made of [m, master frame].
struct MasterSamples {
  Vector3 anchor{Vector3::Zero()};          ///< Xm0, the filtered master at the anchoring step
  Vector3 filtered{Vector3::Zero()};        ///< Xm,k: the filtered master now
  Vector3 predicted{Vector3::Zero()};       ///< Xp,k: the same predicted the latency ahead
  Vector3 filtered_prev{Vector3::Zero()};   ///< Xm,k-1
  Vector3 predicted_prev{Vector3::Zero()};  ///< Xp,k-1
  /// The master velocity [m/s] when the feed-forward comes from the master Jacobian (eq. 2),
  /// null when it is the difference of the predicted master.
  const Vector3* velocity{nullptr};
  double dt_s{0.0};              ///< the period [s]
  bool anchored{false};          ///< the anchors were taken this step: nothing moves
  bool lock_translation{false};  ///< the slave holds its anchor position: every term is zero
};

/// The displacements of eq. (4), R_ms (X - Xm0), in slave-base axes [m of master motion].
struct MasterDisplacement {
  Vector3 filtered{Vector3::Zero()};        ///< R (Xm,k - Xm0): the reference of this instant
  Vector3 filtered_prev{Vector3::Zero()};   ///< R (Xm,k-1 - Xm0)
  Vector3 predicted{Vector3::Zero()};       ///< R (Xp,k - Xm0): the reference the hand demands
  Vector3 predicted_prev{Vector3::Zero()};  ///< R (Xp,k-1 - Xm0)
  /// The feed-forward over the period (Xmdot T of eq. 8): predicted - predicted_prev, or with
  /// the master velocity R (v T + (Xp,k - Xm,k) - (Xp,k-1 - Xm,k-1)); zero at an anchoring step.
  Vector3 step{Vector3::Zero()};
};

/// The displacements of `s` through the registration rotation `registration` (R_ms).
[[nodiscard]] inline MasterDisplacement master_displacement(const Matrix3& registration,
                                                            const MasterSamples& s) noexcept {
  // Forward-Euler discretisation of eq. (8) over the period [t_k-1, t_k]: the PD term uses the
  // error at the start of the period, e_k-1 = R (Xm,k-1 - Xm0) - k (Xs - Xs0), and the
  // feed-forward carries the master's motion over the period. With latency compensation Xm is
  // the predicted master: the feed-forward and, with commanded feedback, the PD error use it;
  // with measured feedback the PD error compares the measured pose with the reference of its own
  // instant (unpredicted).
  // Without a prediction the predicted master is the filtered one, bit for bit: its
  // displacements are those.
  const Matrix3& reg = registration;
  MasterDisplacement d;
  d.filtered = reg * (s.filtered - s.anchor);
  d.filtered_prev = reg * (s.filtered_prev - s.anchor);
  if (same_bits(s.predicted, s.filtered)) {
    d.predicted = d.filtered;
  } else {
    d.predicted = reg * (s.predicted - s.anchor);
  }
  if (same_bits(s.predicted_prev, s.filtered_prev)) {
    d.predicted_prev = d.filtered_prev;
  } else {
    d.predicted_prev = reg * (s.predicted_prev - s.anchor);
  }
  d.step = d.predicted - d.predicted_prev;
  if (s.velocity != nullptr) {
    d.step = reg * (*s.velocity * s.dt_s + (s.predicted - s.filtered) -
                    (s.predicted_prev - s.filtered_prev));
  }
  if (s.anchored) {
    d.step.setZero();  // nothing moves at the anchoring instant, whatever the velocity source
  }
  if (s.lock_translation) {
    d.filtered.setZero();
    d.filtered_prev.setZero();
    d.predicted.setZero();
    d.predicted_prev.setZero();
    d.step.setZero();
  }
  return d;
}

/// A displacement `d` [m of master motion] as a slave point: Xs0 + d / k per axis [m, base frame]
/// (eq. 9); `xs0` the slave anchor, `k` the scale per axis (> 0).
[[nodiscard]] inline Vector3 slave_point(const Vector3& xs0, const Vector3& d,
                                         const Vector3& k) noexcept {
  return xs0 + d.cwiseQuotient(k);
}

/// The per-step gain of the PD law, Kp/Kd T, clamped to 1 (dead-beat) so that a long cycle
/// cannot destabilise it; `pole_per_s` = Kp/Kd [1/s] of eq. (8), `dt_s` [s].
[[nodiscard]] inline double pd_pole_step(double pole_per_s, double dt_s) noexcept {
  return std::min(pole_per_s * dt_s, 1.0);
}

/// Eq. (8), forward Euler over [t_k-1, t_k] in slave units: the tip increment [m]
///   dp = S(r_k) - S(r_k-1) + pole_step (S(r_pd,k-1) - Xs),
/// `now` = S(r_k), `prev` = S(r_k-1), `pd` = S(r_pd,k-1) (the reference the PD error compares
/// with), `tip` = Xs (the feedback pose) [m]. The error then obeys e_k = (1 - pole_step) e_k-1.
[[nodiscard]] inline Vector3 pd_translation(const Vector3& now, const Vector3& prev,
                                            const Vector3& pd, const Vector3& tip,
                                            double pole_step) noexcept {
  return now - prev + pole_step * (pd - tip);
}

}  // namespace teleop::control::detail
