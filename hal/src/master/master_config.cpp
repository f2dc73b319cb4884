#include "teleop/hal/master_config.hpp"

#include <array>
#include <utility>

namespace teleop::hal {
namespace {

template <typename E, std::size_t N>
std::optional<E> lookup(const std::array<std::pair<std::string_view, E>, N>& table,
                        std::string_view text) noexcept {
  for (const auto& [name, value] : table) {
    if (name == text) {
      return value;
    }
  }
  return std::nullopt;
}

template <typename E, std::size_t N>
std::string_view name_of(const std::array<std::pair<std::string_view, E>, N>& table,
                         E value) noexcept {
  for (const auto& [name, v] : table) {
    if (v == value) {
      return name;
    }
  }
  return "?";
}

constexpr std::array<std::pair<std::string_view, MasterBackend>, 3> kBackends{{
    {"mock", MasterBackend::kMock},
    {"replay", MasterBackend::kReplay},
    {"openhaptics", MasterBackend::kOpenHaptics},
}};
constexpr std::array<std::pair<std::string_view, MockScenario>, 5> kScenarios{{
    {"hold", MockScenario::kHold},
    {"line_x", MockScenario::kLineX},
    {"circle", MockScenario::kCircle},
    {"conical_pendulum", MockScenario::kConicalPendulum},
    {"figure_eight", MockScenario::kFigureEight},
}};
constexpr std::array<std::pair<std::string_view, ProducerDrive>, 4> kDrives{{
    {"auto", ProducerDrive::kAuto},
    {"thread", ProducerDrive::kThread},
    {"stepped", ProducerDrive::kStepped},
    {"sim_clock", ProducerDrive::kSimClock},
}};
constexpr std::array<std::pair<std::string_view, MockFaultKind>, 5> kFaults{{
    {"stop", MockFaultKind::kStopProducing},
    {"nan", MockFaultKind::kNan},
    {"jump", MockFaultKind::kJump},
    {"device_error", MockFaultKind::kDeviceError},
    {"ramp", MockFaultKind::kRamp},
}};

}  // namespace

std::optional<MasterBackend> parse_master_backend(std::string_view text) noexcept {
  return lookup(kBackends, text);
}
std::optional<MockScenario> parse_mock_scenario(std::string_view text) noexcept {
  return lookup(kScenarios, text);
}
std::optional<ProducerDrive> parse_producer_drive(std::string_view text) noexcept {
  return lookup(kDrives, text);
}
std::optional<MockFaultKind> parse_mock_fault_kind(std::string_view text) noexcept {
  return lookup(kFaults, text);
}
std::string_view to_string(MasterBackend backend) noexcept {
  return name_of(kBackends, backend);
}
std::string_view to_string(MockScenario scenario) noexcept {
  return name_of(kScenarios, scenario);
}
std::string_view to_string(ProducerDrive drive) noexcept {
  return name_of(kDrives, drive);
}
std::string_view to_string(MockFaultKind kind) noexcept {
  return name_of(kFaults, kind);
}

}  // namespace teleop::hal
