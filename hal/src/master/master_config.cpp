// Text names of the master configuration enums (the tables are in master_config.hpp).
#include "teleop/hal/master/master_config.hpp"

namespace teleop::hal {

std::optional<MasterBackend> parse_master_backend(std::string_view text) noexcept {
  return teleop::from_name(kMasterBackendNames, text);
}
std::optional<MockScenario> parse_mock_scenario(std::string_view text) noexcept {
  return teleop::from_name(kMockScenarioNames, text);
}
std::optional<ProducerDrive> parse_producer_drive(std::string_view text) noexcept {
  return teleop::from_name(kProducerDriveNames, text);
}
std::optional<MockFaultKind> parse_mock_fault_kind(std::string_view text) noexcept {
  return teleop::from_name(kMockFaultKindNames, text);
}
std::string_view to_string(MasterBackend backend) noexcept {
  return teleop::to_name(kMasterBackendNames, backend, "?");
}
std::string_view to_string(MockScenario scenario) noexcept {
  return teleop::to_name(kMockScenarioNames, scenario, "?");
}
std::string_view to_string(ProducerDrive drive) noexcept {
  return teleop::to_name(kProducerDriveNames, drive, "?");
}
std::string_view to_string(MockFaultKind kind) noexcept {
  return teleop::to_name(kMockFaultKindNames, kind, "?");
}

}  // namespace teleop::hal
