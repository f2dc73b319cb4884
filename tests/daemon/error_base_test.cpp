// Every exception teleopd throws is a teleop::Error: the module bases derive from it, and typical
// throw sites (a bad drive config, a bad YAML value, a bad robot chain, a bad log level, a bad
// in-memory endpoint) are caught as teleop::Error with the message a field engineer reads.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <type_traits>

#include "teleop/control/chain_description.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/control/robots.hpp"
#include "teleop/control/serial_chain.hpp"
#include "teleop/core/error.hpp"
#include "teleop/daemon/config/config_error.hpp"
#include "teleop/daemon/config/config_loader.hpp"
#include "teleop/daemon/services/control_protocol.hpp"
#include "teleop/daemon/services/control_server.hpp"
#include "teleop/daemon/services/log_service.hpp"
#include "teleop/daemon/services/recorder.hpp"
#include "teleop/hal/can/can_error.hpp"
#include "teleop/hal/can/in_memory_bus.hpp"
#include "teleop/hal/canopen/drive_config.hpp"
#include "teleop/hal/canopen/errors.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/io/bounded_file.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "test_configs.hpp"

namespace teleop {
namespace {

namespace co = hal::canopen;

// The module bases and their leaves: a new exception type that forgets teleop::Error breaks here.
static_assert(std::is_base_of_v<std::runtime_error, Error>);
static_assert(std::is_base_of_v<Error, control::ParameterError>);
static_assert(std::is_base_of_v<Error, hal::CanError>);
static_assert(std::is_base_of_v<Error, hal::FileReadError>);
static_assert(std::is_base_of_v<Error, hal::MasterError>);
static_assert(std::is_base_of_v<Error, co::CanopenError>);
static_assert(std::is_base_of_v<co::CanopenError, co::DriveConfigError>);
static_assert(std::is_base_of_v<co::CanopenError, co::SdoError>);
static_assert(std::is_base_of_v<co::CanopenError, co::DriveStateError>);
static_assert(std::is_base_of_v<co::CanopenError, co::BusError>);
static_assert(std::is_base_of_v<Error, daemon::ConfigError>);
static_assert(std::is_base_of_v<Error, daemon::ControlProtocolError>);
static_assert(std::is_base_of_v<Error, daemon::ControlServerError>);
static_assert(std::is_base_of_v<Error, daemon::RecorderError>);

TEST(ErrorBase, BadDriveConfigIsATeleopErrorWithItsMessage) {
  auto cfg = co::default_drive_system_config();
  cfg.drives[2].bus = "bus7";
  try {
    co::require_valid(cfg);
    FAIL() << "accepted a drive on an unknown bus";
  } catch (const Error& e) {
    EXPECT_NE(dynamic_cast<const co::DriveConfigError*>(&e), nullptr);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("drive config: drives[2].bus: drive 'j3' (joint 2): bus 'bus7'", 0), 0U)
        << what;
  }
}

TEST(ErrorBase, BadYamlValueIsATeleopErrorWithItsMessage) {
  const std::string text =
      daemon::test::replaced(daemon::test::base_config(), "priority: 80", "priority: 120");
  ASSERT_FALSE(text.empty());
  const int line = daemon::test::line_of(text, "priority: 120");
  try {
    (void)daemon::parse_config(text, "bad.yaml", ".");
    FAIL() << "accepted loop.priority: 120";
  } catch (const Error& e) {
    const auto* config_error = dynamic_cast<const daemon::ConfigError*>(&e);
    ASSERT_NE(config_error, nullptr);
    ASSERT_EQ(config_error->issues().size(), 1U);
    const std::string expected = "bad.yaml:" + std::to_string(line) +
                                 ":13: loop.priority: '120' is out of range; allowed: 1..99";
    EXPECT_EQ(std::string(e.what()), expected);
  }
}

TEST(ErrorBase, BadChainIsATeleopErrorWithItsMessage) {
  control::ChainDescription d = control::robots::puma560_like();
  d.joints[2].max_velocity = -1.0;
  try {
    const control::SerialChain chain(d);
    FAIL() << "accepted a negative joint velocity limit";
  } catch (const Error& e) {
    EXPECT_NE(dynamic_cast<const control::ParameterError*>(&e), nullptr);
    EXPECT_EQ(std::string(e.what()),
              "chain: joints[2].max_velocity must be finite and > 0, got -1.000000");
  }
}

TEST(ErrorBase, BadLogLevelIsATeleopErrorWithItsMessage) {
  try {
    (void)daemon::parse_severity("verbose");
    FAIL() << "accepted log level 'verbose'";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "log level 'verbose' unknown; allowed: debug, info, warning, error, critical");
  }
}

TEST(ErrorBase, BadEndpointIsACanErrorCaughtAsStdException) {
  hal::SimClock clock;
  hal::InMemoryBus bus(clock);
  hal::InMemoryEndpointConfig config;
  config.name = "zero";
  config.rx_capacity = 0;
  try {
    (void)bus.add_endpoint(config);
    FAIL() << "accepted an endpoint without receive slots";
  } catch (const std::exception& e) {  // catch sites on std::exception keep working
    const auto* can_error = dynamic_cast<const hal::CanError*>(&e);
    ASSERT_NE(can_error, nullptr);
    EXPECT_EQ(can_error->code(), hal::CanErrorCode::kInvalidArgument);
    EXPECT_EQ(can_error->interface(), "zero");
    EXPECT_EQ(std::string(e.what()), "InMemoryBus: endpoint 'zero' needs rx_capacity > 0");
  }
}

}  // namespace
}  // namespace teleop
