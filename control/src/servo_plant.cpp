// JointServoPlant: transport delay -> first-order lag (exact discretisation) -> velocity limit ->
// encoder quantisation of the measurement.
#include "teleop/control/servo_plant.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"

namespace teleop::control {

namespace {

void validate(const ServoPlantParams& p) {
  if (p.delay_cycles < 0 || p.delay_cycles > JointServoPlant::kMaxDelayCycles) {
    throw ParameterError("ServoPlantParams.delay_cycles = " + std::to_string(p.delay_cycles) +
                         " is outside 0.." + std::to_string(JointServoPlant::kMaxDelayCycles));
  }
  if (!std::isfinite(p.lag_time_constant_s) || p.lag_time_constant_s < 0.0) {
    throw ParameterError("ServoPlantParams.lag_time_constant_s must be finite and >= 0 [s], got " +
                         std::to_string(p.lag_time_constant_s));
  }
  if (!std::isfinite(p.max_velocity_rad_s) || p.max_velocity_rad_s <= 0.0) {
    throw ParameterError("ServoPlantParams.max_velocity_rad_s must be finite and > 0, got " +
                         std::to_string(p.max_velocity_rad_s));
  }
  if (!std::isfinite(p.counts_per_unit) || p.counts_per_unit < 0.0) {
    throw ParameterError(
        "ServoPlantParams.counts_per_unit must be finite and >= 0 (0 = no quantisation), got " +
        std::to_string(p.counts_per_unit));
  }
}

}  // namespace

JointServoPlant::JointServoPlant(const ServoPlantParams& params, double initial_position)
    : params_(params) {
  validate(params_);
  if (!std::isfinite(initial_position)) {
    throw ParameterError("JointServoPlant initial_position must be finite");
  }
  reset(initial_position);
}

void JointServoPlant::reset(double position) noexcept {
  if (!std::isfinite(position)) {
    position = position_;
  }
  delay_line_.fill(position);
  head_ = 0;
  position_ = position;
  velocity_ = 0.0;
}

double JointServoPlant::step(double target, double dt_s) noexcept {
  constexpr std::size_t kSize = static_cast<std::size_t>(kMaxDelayCycles) + 1;
  const auto delay = static_cast<std::size_t>(params_.delay_cycles);
  // A non-finite target is not accepted: the drive keeps the last target it received.
  const std::size_t previous = (head_ + kSize - 1) % kSize;
  if (!std::isfinite(target)) {
    target = delay_line_[previous];
  }
  delay_line_[head_] = target;
  const double delayed = delay_line_[(head_ + kSize - delay) % kSize];
  head_ = (head_ + 1) % kSize;

  if (!std::isfinite(dt_s) || dt_s <= 0.0) {
    velocity_ = 0.0;
    return measured();
  }
  // First-order lag, discretised exactly for a target held over the period.
  const double alpha =
      params_.lag_time_constant_s > 0.0 ? -std::expm1(-dt_s / params_.lag_time_constant_s) : 1.0;
  const double max_move = params_.max_velocity_rad_s * dt_s;
  const double move = std::clamp(alpha * (delayed - position_), -max_move, max_move);
  position_ += move;
  velocity_ = move / dt_s;
  return measured();
}

double JointServoPlant::measured() const noexcept {
  if (params_.counts_per_unit <= 0.0) {
    return position_;
  }
  return std::round(position_ * params_.counts_per_unit) / params_.counts_per_unit;
}

}  // namespace teleop::control
