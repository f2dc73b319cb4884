// One servo model, one set of defaults: drivesim's motor options (tools/drivesim/motor_options.hpp)
// and teleopd's in-process emulation (`can.emulation:`) both fill control::ServoPlantParams. With
// no option given drivesim runs ServoPlantParams{}, which is what teleopd runs with no
// `emulation` key, what the shipped config spells out and what the key table documents; and a
// drive emulated by drivesim and one emulated in-process (same encoder) step the same plant.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "motor_options.hpp"
#include "teleop/control/servo_plant.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/config/config_keys.hpp"
#include "teleop/daemon/config/config_loader.hpp"
#include "teleop/hal/can/can_backend.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/sim/can_backend.hpp"
#include "teleop/hal/sim/emulated_drive.hpp"

namespace teleop {
namespace {

/// drivesim's motor after parsing `args` (without the program name).
hal::sim::MotorParams drivesim_motor(std::vector<std::string> args) {
  hal::sim::MotorParams motor{};
  CLI::App app{"drivesim"};
  tools::add_motor_options(app, motor);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them reversed
  app.parse(reversed);
  return motor;
}

/// The delay, lag and velocity limit of `a` and `b` are the same (the emulation's keys).
void expect_same_servo(const control::ServoPlantParams& a, const control::ServoPlantParams& b,
                       const std::string& what) {
  EXPECT_EQ(a.delay_cycles, b.delay_cycles) << what;
  EXPECT_EQ(a.lag_time_constant_s, b.lag_time_constant_s) << what;
  EXPECT_EQ(a.max_velocity_rad_s, b.max_velocity_rad_s) << what;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

daemon::DaemonConfig parse(const std::string& text) {
  return daemon::parse_config(text, "teleopd.yaml", std::string(TELEOP_SOURCE_DIR) + "/config");
}

TEST(DrivesimMotorOptions, DefaultsAreServoPlantParamsDefaults) {
  const hal::sim::MotorParams motor = drivesim_motor({});
  const control::ServoPlantParams model{};
  expect_same_servo(motor.servo, model, "drivesim without options");
  EXPECT_EQ(motor.servo.counts_per_unit, model.counts_per_unit);
  EXPECT_EQ(motor.initial_position, 0);
}

TEST(DrivesimMotorOptions, DefaultsAreTheInProcessEmulationsDefaults) {
  const control::ServoPlantParams drivesim = drivesim_motor({}).servo;
  expect_same_servo(drivesim, daemon::EmulationConfig{}.servo, "EmulationConfig{}");
  // The embedded default spells the emulation out: the same values.
  const std::string shipped = read_file(std::string(TELEOP_SOURCE_DIR) + "/config/teleopd.yaml");
  ASSERT_NE(shipped.find("lag_time_constant_s:"), std::string::npos);
  const daemon::DaemonConfig cfg = parse(shipped);
  ASSERT_TRUE(cfg.can.emulation.enabled);
  expect_same_servo(drivesim, cfg.can.emulation.servo, "config/teleopd.yaml");
  // Without the keys teleopd runs the same.
  std::string bare = shipped;
  for (const char* key :
       {"    delay_cycles:", "    lag_time_constant_s:", "    max_velocity_rad_s:"}) {
    const auto at = bare.find(key);
    ASSERT_NE(at, std::string::npos) << key;
    bare.erase(at, bare.find('\n', at) + 1 - at);
  }
  expect_same_servo(drivesim, parse(bare).can.emulation.servo, "no emulation keys");
  // And the key table (docs/configuration.md) documents these defaults.
  const auto documented = [](const char* path) {
    const daemon::ConfigKey* key = daemon::find_config_key(path);
    EXPECT_NE(key, nullptr) << path;
    return key == nullptr ? -1.0 : std::strtod(std::string(key->default_text).c_str(), nullptr);
  };
  EXPECT_EQ(documented("can.emulation.delay_cycles"), drivesim.delay_cycles);
  EXPECT_EQ(documented("can.emulation.lag_time_constant_s"), drivesim.lag_time_constant_s);
  EXPECT_EQ(documented("can.emulation.max_velocity_rad_s"), drivesim.max_velocity_rad_s);
}

TEST(DrivesimMotorOptions, ADrivesimDriveAndAnInProcessDriveStepTheSamePlant) {
  hal::canopen::DriveSystemConfig system = hal::canopen::default_drive_system_config();
  hal::canopen::DriveConfig& drive = system.drives.at(0);
  drive.counts_per_unit = control::ServoPlantParams{}.counts_per_unit;  // drivesim's encoder
  const std::vector<hal::sim::DriveParams> in_process =
      hal::sim::emulated_drives(system, drive.bus, daemon::EmulationConfig{}.servo, {});
  ASSERT_FALSE(in_process.empty());
  hal::sim::DriveParams bench{};
  bench.node = in_process[0].node;
  bench.motor = drivesim_motor({});
  const hal::sim::EmulatedDrive a(in_process[0], [](const hal::CanFrame&) {});
  const hal::sim::EmulatedDrive b(bench, [](const hal::CanFrame&) {});
  const control::ServoPlantParams& pa = a.plant().params();
  const control::ServoPlantParams& pb = b.plant().params();
  expect_same_servo(pa, pb, "the plants in counts");
  EXPECT_EQ(pa.counts_per_unit, pb.counts_per_unit);
}

TEST(DrivesimMotorOptions, OptionsFillTheModel) {
  const hal::sim::MotorParams motor =
      drivesim_motor({"--delay-cycles", "3", "--lag-ms", "2", "--max-velocity", "5",
                      "--counts-per-unit", "1000", "--initial-position", "-7"});
  EXPECT_EQ(motor.servo.delay_cycles, 3);
  EXPECT_EQ(motor.servo.lag_time_constant_s, 2.0 * 1e-3);
  EXPECT_EQ(motor.servo.max_velocity_rad_s, 5.0);
  EXPECT_EQ(motor.servo.counts_per_unit, 1000.0);
  EXPECT_EQ(motor.initial_position, -7);
}

TEST(DrivesimMotorOptions, RefusesWhatTheConfigurationRefuses) {
  // --max-velocity is in rad/s now (it was counts/s): an old counts/s figure is out of range.
  EXPECT_THROW(drivesim_motor({"--max-velocity", "5e7"}), CLI::ValidationError);
  EXPECT_THROW(drivesim_motor({"--delay-cycles", "65"}), CLI::ValidationError);
  EXPECT_THROW(drivesim_motor({"--lag-ms", "-1"}), CLI::ValidationError);
  EXPECT_THROW(drivesim_motor({"--counts-per-unit", "0"}), CLI::ValidationError);
}

TEST(CanBackend, TheConfigurationSpellsTheBackendsByTheirNameTable) {
  const daemon::ConfigKey* key = daemon::find_config_key("can.buses[i].backend");
  ASSERT_NE(key, nullptr);
  EXPECT_EQ(key->allowed_text(), teleop::joined_names(hal::kCanBackendNames));
}

}  // namespace
}  // namespace teleop
