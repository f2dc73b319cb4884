#pragma once
// drivesim's motor options: they fill control::ServoPlantParams, the servo model teleopd's
// in-process emulation (`can.emulation:`) takes from its configuration, so an option left out has
// the in-process default and the HIL bench runs the plant the embedded default runs. The same
// ranges as the configuration keys (docs/configuration.md, `can.emulation.*`). Header-only, so
// tests/tools checks the defaults without running the executable.
#include <CLI/CLI.hpp>

#include "teleop/control/servo_plant.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop::tools {

/// Adds --delay-cycles, --lag-ms, --max-velocity, --counts-per-unit and --initial-position to
/// `app`, filling `out`, the motor of every emulated drive (an option not given keeps the default
/// of `out`: MotorParams{}, i.e. control::ServoPlantParams{} and count 0).
inline void add_motor_options(CLI::App& app, hal::sim::MotorParams& out) {
  control::ServoPlantParams& servo = out.servo;
  app.add_option("--delay-cycles", servo.delay_cycles, "motor transport delay [SYNC cycles]")
      ->check(CLI::Range(0, control::JointServoPlant::kMaxDelayCycles))
      ->capture_default_str();
  app.add_option_function<double>(
         "--lag-ms", [&servo](double ms) { servo.lag_time_constant_s = ms * 1e-3; },
         "motor first-order lag time constant [ms]")
      ->check(CLI::Range(0.0, 1000.0))
      ->default_str(teleop::format_number(servo.lag_time_constant_s * 1e3));
  app.add_option("--max-velocity", servo.max_velocity_rad_s,
                 "motor velocity limit at the joint [rad/s] (m/s for a prismatic joint); "
                 "counts/s = this x --counts-per-unit")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  app.add_option("--counts-per-unit", servo.counts_per_unit,
                 "encoder resolution [counts/rad] (counts/m for a prismatic joint), as the "
                 "drive's counts_per_unit in teleopd.yaml")
      ->check(CLI::Range(1e-9, 1e9))
      ->capture_default_str();
  app.add_option("--initial-position", out.initial_position, "position at power-on [counts]")
      ->capture_default_str();
}

}  // namespace teleop::tools
