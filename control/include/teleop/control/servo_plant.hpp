#pragma once
// Model of one position-controlled joint servo (a CSP drive and its motor), used by the closed-loop
// tests and by the drive emulator: transport delay in cycles, first-order lag, velocity limit and
// encoder quantization. Allocation-free after construction; one step() per control period.
//
// ServoPlantParams is the one description of the emulated servo: the in-process emulation
// (teleopd's `can.emulation:`, its keys are the field names) and drivesim (its motor options) fill
// it, so both run the same plant with the same defaults.
#include <array>
#include <cstddef>

namespace teleop::control {

/// Parameters of a JointServoPlant, in joint units (rad, or m for a prismatic joint).
struct ServoPlantParams {
  int delay_cycles{1};  ///< transport delay of the target [cycles] (0..kMaxDelayCycles)
  double lag_time_constant_s{0.001};  ///< first-order lag time constant [s] (0 = no lag)
  double max_velocity_rad_s{10.0};    ///< velocity limit [rad/s] (m/s for a prismatic joint)
  double counts_per_unit{
      20860.76};  ///< encoder resolution [counts/unit] (2^17/(2 pi) per rad); 0 = none
};

/// One joint servo: target in, measured (quantized) position out.
class JointServoPlant {
 public:
  /// Largest supported transport delay [cycles].
  static constexpr int kMaxDelayCycles = 64;

  /// Builds a plant at rest at `initial_position` [unit]; throws ParameterError on bad
  /// params.
  explicit JointServoPlant(const ServoPlantParams& params, double initial_position = 0.0);

  /// Advances by `dt_s` [s] with the new commanded `target` [unit]; returns the measured position.
  double step(double target, double dt_s) noexcept;

  /// True (unquantized) position [unit].
  [[nodiscard]] double position() const noexcept { return position_; }
  /// Measured position [unit], quantized to the encoder resolution.
  [[nodiscard]] double measured() const noexcept;
  /// Current velocity [unit/s].
  [[nodiscard]] double velocity() const noexcept { return velocity_; }
  /// Resets to rest at `position` [unit], filling the delay line with it.
  void reset(double position) noexcept;
  /// Parameters in use.
  [[nodiscard]] const ServoPlantParams& params() const noexcept { return params_; }

 private:
  ServoPlantParams params_;
  std::array<double, kMaxDelayCycles + 1> delay_line_{};
  std::size_t head_{0};
  double position_{0.0};
  double velocity_{0.0};
};

}  // namespace teleop::control
