#pragma once
// Stage 5 of TeleopController::step(), the orientation: the desired slave rotation
// R_des = R_ms (Rm Rm0^T) R_ms^T Rs0 and the rotation increment, the feed-forward
// log(R_des,k R_des,k-1^T) plus a PD correction of the error log(R_des,k-1 Rs^T) with its own pole.
// Pure functions; noexcept, allocation-free. docs/control.md has the equations.
#include <algorithm>

#include "so3.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/core/types.hpp"
#include "teleop_controller_same_bits.hpp"

namespace teleop::control::detail {

/// R_des = (R_ms Rm) T with T = Rm0^T R_ms^T Rs0 the anchor's constant right-hand factor:
/// `registration` R_ms, `master` Rm (unit), `tail` T.
[[nodiscard]] inline Matrix3 desired_rotation(const Matrix3& registration, const Matrix3& master,
                                              const Matrix3& tail) noexcept {
  return (registration * master) * tail;
}

/// The orientation error log(R_desired Rs^T) of the slave pose `actual` [rad, base frame].
[[nodiscard]] inline Vector3 rotation_error(const Matrix3& desired,
                                            const Isometry3& actual) noexcept {
  return log_so3(desired * actual.linear().transpose());
}

/// desired_rotation(registration, master, tail), kept in `memo` for the next call with the same
/// `master` and `tail` (bit for bit; `registration` is constant).
[[nodiscard]] inline Matrix3 desired_rotation(const Matrix3& registration, const Matrix3& master,
                                              const Matrix3& tail, RotationMemo& memo) noexcept {
  if (!same_bits(master, memo.master) || !same_bits(tail, memo.tail)) {
    memo.master = master;
    memo.tail = tail;
    memo.desired = desired_rotation(registration, master, tail);
  }
  return memo.desired;
}

/// The per-step gain of the orientation PD law, gain T clamped to 1 (dead-beat); `gain_per_s`
/// the error pole [1/s], `dt_s` [s].
[[nodiscard]] inline double orientation_pole_step(double gain_per_s, double dt_s) noexcept {
  return std::min(gain_per_s * dt_s, 1.0);
}

/// The rotation increment [rad, base frame]: the feed-forward log(R_des,k R_des,k-1^T) from
/// `desired_prev` to `desired` plus `pole_step` times the error `error_prev` [rad] of the start of
/// the period; the error then obeys e_k = (1 - pole_step) e_k-1 (to first order).
[[nodiscard]] inline Vector3 rotation_increment(const Matrix3& desired, const Matrix3& desired_prev,
                                                const Vector3& error_prev,
                                                double pole_step) noexcept {
  const Vector3 feed_forward = log_so3(desired * desired_prev.transpose());
  return feed_forward + pole_step * error_prev;
}

/// rotation_increment(), the feed-forward of a desired rotation that did not change (bit for bit)
/// kept in `memo`: log(R R^T) is the same for the same R.
[[nodiscard]] inline Vector3 rotation_increment(const Matrix3& desired, const Matrix3& desired_prev,
                                                const Vector3& error_prev, double pole_step,
                                                RotationMemo& memo) noexcept {
  if (!same_bits(desired, desired_prev)) {
    return rotation_increment(desired, desired_prev, error_prev, pole_step);
  }
  if (!same_bits(desired, memo.still)) {
    memo.still = desired;
    memo.feed_forward = log_so3(desired * desired_prev.transpose());
  }
  return memo.feed_forward + pole_step * error_prev;
}

}  // namespace teleop::control::detail
