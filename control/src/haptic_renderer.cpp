// HapticRenderer: the rules of the settings against the device (validate()) and the force of one
// cycle (spring-damper on the deviation beyond the deadband, passivity observer / controller of
// Hannaford & Ryu 2002, ramp-in, clamp, rise-rate limit). Sources:
// docs/reference.md#haptic-rendering.
#include "teleop/control/haptic_renderer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

namespace {

/// Largest virtual damping B [N s/m]. With the Omni's encoder step q = 0.055 mm read every
/// T = 1 ms, one count of motion is a velocity of q/T = 0.055 m/s, so B q/T is the damping force
/// one count produces in one cycle: 0.275 N at 5 N s/m, a third of the continuous rating, which
/// is as much quantisation noise as the force may carry. B also adds to K T/2 in the sampled-wall
/// passivity bound (Colgate & Schenkel: b > K T/2 + |B|), so every N s/m of it is dissipation the
/// hand and the device must supply; the passivity controller covers the rest.
constexpr double kMaxDampingNsPerM = 5.0;
/// Largest deadband [m]: beyond a few millimetres the hand feels no wall at all.
constexpr double kMaxDeadbandM = 5e-3;
/// Largest ramp-in time [s].
constexpr double kMaxRampInS = 5.0;
/// Largest step accepted [s]; a longer gap (a stalled loop) renders zero and restarts the ramp.
constexpr double kMaxStepS = 0.05;

std::string not_allowed(double v, const std::string& allowed) {
  return "'" + format_number(v) + "' is not allowed; allowed: " + allowed;
}

void device_issues(const HapticDeviceLimits& d, std::vector<FieldIssue>& out) {
  if (!std::isfinite(d.peak_force_n) || !(d.peak_force_n > 0.0)) {
    out.push_back({"device.peak_force_n", not_allowed(d.peak_force_n, "finite and > 0 [N]")});
  }
  if (!std::isfinite(d.max_stiffness_n_per_m) || !(d.max_stiffness_n_per_m > 0.0)) {
    out.push_back({"device.max_stiffness_n_per_m",
                   not_allowed(d.max_stiffness_n_per_m, "finite and > 0 [N/m]")});
  }
  if (!std::isfinite(d.period_s) || !(d.period_s > 0.0)) {
    out.push_back({"device.period_s", not_allowed(d.period_s, "finite and > 0 [s]")});
  }
}

/// `d` with the deadband removed radially: zero inside, shortened by `deadband_m` outside.
Vector3 beyond_deadband(const Vector3& d, double deadband_m) noexcept {
  const double n = d.norm();
  if (!(n > deadband_m)) {
    return Vector3::Zero();
  }
  return d * (1.0 - deadband_m / n);
}

}  // namespace

std::vector<FieldIssue> validate(const HapticConfig& c, const HapticDeviceLimits& device) {
  std::vector<FieldIssue> out;
  device_issues(device, out);
  const double k_max = device.max_stiffness_n_per_m;
  if (!std::isfinite(c.stiffness_n_per_m) || !(c.stiffness_n_per_m > 0.0) ||
      !(c.stiffness_n_per_m <= k_max)) {
    out.push_back({"stiffness_n_per_m",
                   not_allowed(c.stiffness_n_per_m, "> 0 and <= the device's rated stiffness " +
                                                        format_number(k_max) + " [N/m]")});
  }
  if (!std::isfinite(c.damping_n_s_per_m) || c.damping_n_s_per_m < 0.0 ||
      c.damping_n_s_per_m > kMaxDampingNsPerM) {
    out.push_back({"damping_n_s_per_m",
                   not_allowed(c.damping_n_s_per_m,
                               ">= 0 and <= " + format_number(kMaxDampingNsPerM) +
                                   " [N s/m] (one encoder count per cycle may not give more "
                                   "than a third of the continuous force)")});
  }
  if (!std::isfinite(c.deadband_m) || c.deadband_m < 0.0 || !(c.deadband_m < kMaxDeadbandM)) {
    out.push_back(
        {"deadband_m",
         not_allowed(c.deadband_m, ">= 0 and < " + format_number(kMaxDeadbandM) + " [m]")});
  }
  const double f_max = device.peak_force_n;
  if (!std::isfinite(c.max_force_n) || !(c.max_force_n > 0.0) || !(c.max_force_n <= f_max)) {
    out.push_back({"max_force_n", not_allowed(c.max_force_n, "> 0 and <= the device's peak force " +
                                                                 format_number(f_max) + " [N]")});
  }
  if (!std::isfinite(c.rate_n_per_s) || !(c.rate_n_per_s > 0.0)) {
    out.push_back({"rate_n_per_s", not_allowed(c.rate_n_per_s, "finite and > 0 [N/s]")});
  }
  if (!std::isfinite(c.ramp_in_s) || c.ramp_in_s < 0.0 || c.ramp_in_s > kMaxRampInS) {
    out.push_back(
        {"ramp_in_s", not_allowed(c.ramp_in_s, ">= 0 and <= " + format_number(kMaxRampInS) +
                                                   " [s] (0 = full force at once)")});
  }
  if (!std::isfinite(c.passivity_max_damping_n_s_per_m) ||
      c.passivity_max_damping_n_s_per_m < 0.0) {
    out.push_back({"passivity_max_damping_n_s_per_m",
                   not_allowed(c.passivity_max_damping_n_s_per_m, "finite and >= 0 [N s/m]")});
  }
  if (!std::isfinite(c.passivity_tolerance_j) || c.passivity_tolerance_j < 0.0) {
    out.push_back(
        {"passivity_tolerance_j", not_allowed(c.passivity_tolerance_j, "finite and >= 0 [J]")});
  }
  return out;
}

namespace {

const HapticConfig& validated(const HapticConfig& config, const HapticDeviceLimits& device) {
  const std::vector<FieldIssue> issues = validate(config, device);
  if (!issues.empty()) {
    throw ParameterError("haptics: " + describe(issues));
  }
  return config;
}

}  // namespace

HapticRenderer::HapticRenderer(const HapticConfig& config, const HapticDeviceLimits& device)
    : config_(validated(config, device)), device_(device) {}

void HapticRenderer::zero() noexcept {
  prev_force_.setZero();
  prev_env_force_.setZero();
  prev_deviation_.setZero();
  energy_j_ = 0.0;
  ramp_ = 0.0;
  was_active_ = false;
}

HapticOutput HapticRenderer::step(const HapticInput& in) noexcept {
  HapticOutput out;
  const bool usable = config_.enabled && in.active && in.deviation_m.allFinite() &&
                      in.hand_position_m.allFinite() && in.dt_s > 0.0 && in.dt_s <= kMaxStepS;
  if (!usable) {
    // Zero force at once and the ramp restarts; the observer keeps its energy (a gap within an
    // engagement, e.g. a stale sample, must not forget the energy the hand stored in a wall:
    // the spring returns it after the gap). zero() forgets it.
    const double energy = energy_j_;
    zero();
    energy_j_ = energy;
    if (in.hand_position_m.allFinite()) {
      prev_hand_ = in.hand_position_m;  // the observer's next interval starts here
    }
    out.energy_j = energy_j_;
    return out;
  }
  const double dt = in.dt_s;

  // Spring-damper on the deviation beyond the deadband; its rate by difference (0 at engagement).
  const Vector3 dz = beyond_deadband(in.deviation_m, config_.deadband_m);
  const Vector3 dz_rate = was_active_ ? Vector3((dz - prev_deviation_) / dt) : Vector3::Zero();
  Vector3 force = -config_.stiffness_n_per_m * dz - config_.damping_n_s_per_m * dz_rate;

  // Passivity observer: the energy the display absorbed from the hand over the last interval,
  // with the force commanded last cycle held over it (zero at engagement, so nothing is counted).
  const Vector3 dx = in.hand_position_m - prev_hand_;
  energy_j_ -= prev_force_.dot(dx);
  if (!std::isfinite(energy_j_)) {
    energy_j_ = 0.0;
  }
  // Magnitude clamp, direction kept; then the ramp-in after engagement, on the clamped force, so
  // that |F| <= ramp * max_force_n however deep the hand is at engagement.
  out.raw_force_n = force;
  const double norm = force.norm();
  if (norm > config_.max_force_n) {
    force *= config_.max_force_n / norm;
    out.clamped = true;
  }
  ramp_ = config_.ramp_in_s > 0.0 ? std::min(1.0, ramp_ + dt / config_.ramp_in_s) : 1.0;
  force *= ramp_;
  // Rise-rate limit on the change of the rendered (environment) force, except a pure shrink along
  // the previous one toward zero (F = l F_prev, 0 <= l <= 1), which cannot inject energy; a
  // reversal is a rise and is limited.
  const Vector3 change = force - prev_env_force_;
  const double change_norm = change.norm();
  const double prev_norm = prev_env_force_.norm();
  const bool shrinking_only =
      change_norm <= prev_norm &&
      change.dot(prev_env_force_) <= -change_norm * prev_norm * (1.0 - 1e-9);
  const double max_change = config_.rate_n_per_s * dt;
  if (change_norm > max_change && !shrinking_only) {
    force = prev_env_force_ + change * (max_change / change_norm);
    out.rate_limited = true;
  }
  prev_env_force_ = force;
  // Passivity controller, last, so that neither the clamp nor the rise limit cancels it (a rise
  // limit lags the force behind a fast change of direction, which is itself a source of energy).
  // One step ahead: with the hand moving on at its last velocity v, the force F held over the
  // next interval leaves E - F.v T; where that would fall below -tolerance, a damping alpha v is
  // taken off F so that it does not (alpha capped). It only ever opposes the hand's motion, and
  // a deficit builds only while F pushes along the motion, where taking alpha v off shrinks F;
  // the observer counts the damping's force next cycle like any other.
  const double dx2 = dx.squaredNorm();
  if (config_.passivity && was_active_ && dx2 > 0.0) {
    const Vector3 v = dx / dt;
    const double v2t = v.squaredNorm() * dt;
    const double deficit = -config_.passivity_tolerance_j - (energy_j_ - force.dot(v) * dt);
    if (deficit > 0.0) {
      const double alpha = std::min(deficit / v2t, config_.passivity_max_damping_n_s_per_m);
      if (std::isfinite(alpha)) {
        force -= alpha * v;
        out.passivity_damping = alpha;
        const double n2 = force.norm();
        if (n2 > config_.max_force_n) {
          force *= config_.max_force_n / n2;
          out.clamped = true;
        }
      }
    }
  }
  if (!force.allFinite()) {
    force.setZero();
  }

  out.force_n = force;
  out.energy_j = energy_j_;
  out.ramp = ramp_;
  prev_force_ = force;
  prev_deviation_ = dz;
  prev_hand_ = in.hand_position_m;
  was_active_ = true;
  if (!out.raw_force_n.allFinite()) {
    out.raw_force_n.setZero();
  }
  return out;
}

}  // namespace teleop::control
