#pragma once
// What reaches the haptic device's motors each servo tick, from the force the control thread
// commanded: the device-side safety of the force path (docs/master-hal.md, "Force limits").
//
//   zero at once  when the command is older than `stale_s`, non-finite, or a force fault is
//                 latched (the device reported one; cleared only by clear_fault());
//   clamped       to `max_force_n` in magnitude (direction kept);
//   rate-limited  rising: the output moves toward the target by at most `rate_n_per_s` x dt per
//                 tick (as a vector), so a step in the command cannot jerk the stylus; falling to
//                 zero is never delayed (removing force cannot inject energy).
// Pure: no clock, no I/O, noexcept, allocation-free; the caller passes times. Header-only: the
// OpenHaptics backend (a library of its own, below teleop_hal_master) uses it too.
#include <Eigen/Core>
#include <cmath>

#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_sample.hpp"

namespace teleop::hal {

/// Limits of the force path.
struct ForceLimits {
  double max_force_n{0.88};   ///< magnitude clamp [N]
  double rate_n_per_s{20.0};  ///< largest rise of the output [N/s]
  double stale_s{0.01};       ///< a command older than this gives zero force [s]
};

/// The force output of one device, tick by tick.
class ForceShaper {
 public:
  /// Shaper with `limits` (values <= 0 or non-finite are replaced by the defaults of ForceLimits).
  explicit ForceShaper(const ForceLimits& limits) noexcept;

  /// The force to send this tick [N] for the command `command_n` stamped `command_ns`, at
  /// `now_ns`, `dt_s` [s] after the previous tick.
  Vec3Array next(const Vec3Array& command_n, TimeNs command_ns, TimeNs now_ns,
                 double dt_s) noexcept;
  /// Latches a force fault: zero output until clear_fault().
  void latch_fault() noexcept {
    faulted_ = true;
    out_ = {0.0, 0.0, 0.0};
  }
  /// Output zero for this tick (e.g. the device is not calibrated); the next rise starts from 0.
  void zero() noexcept { out_ = {0.0, 0.0, 0.0}; }
  /// Clears a latched fault; the output then rises again under the rate limit.
  void clear_fault() noexcept { faulted_ = false; }
  /// Whether a force fault is latched.
  [[nodiscard]] bool faulted() const noexcept { return faulted_; }
  /// The limits in use.
  [[nodiscard]] const ForceLimits& limits() const noexcept { return limits_; }
  /// Changes the clamp [N] (before the device starts).
  void set_max_force_n(double max_force_n) noexcept;

 private:
  ForceLimits limits_;
  Vec3Array out_{0.0, 0.0, 0.0};
  bool faulted_{false};
};

namespace detail {

inline bool usable(double v) noexcept {
  return std::isfinite(v) && v > 0.0;
}

}  // namespace detail

inline ForceShaper::ForceShaper(const ForceLimits& limits) noexcept {
  const ForceLimits d{};
  limits_.max_force_n = detail::usable(limits.max_force_n) ? limits.max_force_n : d.max_force_n;
  limits_.rate_n_per_s = detail::usable(limits.rate_n_per_s) ? limits.rate_n_per_s : d.rate_n_per_s;
  limits_.stale_s = detail::usable(limits.stale_s) ? limits.stale_s : d.stale_s;
}

inline void ForceShaper::set_max_force_n(double max_force_n) noexcept {
  if (detail::usable(max_force_n)) {
    limits_.max_force_n = max_force_n;
  }
}

inline Vec3Array ForceShaper::next(const Vec3Array& command_n, TimeNs command_ns, TimeNs now_ns,
                                   double dt_s) noexcept {
  const double age_s = static_cast<double>(now_ns - command_ns) * 1e-9;
  const bool finite =
      std::isfinite(command_n[0]) && std::isfinite(command_n[1]) && std::isfinite(command_n[2]);
  if (faulted_ || !finite || !(age_s <= limits_.stale_s) || !(dt_s > 0.0)) {
    out_ = {0.0, 0.0, 0.0};
    return out_;
  }
  // Clamp the target in magnitude.
  const Eigen::Map<const teleop::Vector3> command(command_n.data());
  const double norm = command.norm();
  const teleop::Vector3 target = norm > limits_.max_force_n
                                     ? teleop::Vector3(command * (limits_.max_force_n / norm))
                                     : teleop::Vector3(command);
  // Rate-limit the step toward it, except a step that only shrinks the force along its own line
  // toward zero (target = l out, 0 <= l <= 1): removing force cannot inject energy. A reversal
  // through zero is a rise in the other direction and is limited.
  Eigen::Map<teleop::Vector3> out(out_.data());
  const teleop::Vector3 step = target - out;
  const double step_norm = step.norm();
  const double out_norm = out.norm();
  const bool shrinking_only =
      step_norm <= out_norm && step.dot(out) <= -step_norm * out_norm * (1.0 - 1e-9);
  const double max_step = limits_.rate_n_per_s * dt_s;
  if (step_norm > max_step && !shrinking_only) {
    out += step * (max_step / step_norm);
  } else {
    out = target;
  }
  return out_;
}

}  // namespace teleop::hal
