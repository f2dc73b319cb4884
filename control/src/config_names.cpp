// Text names of the configuration enums (the tables are in config_names.hpp).
#include "teleop/control/config_names.hpp"

namespace teleop::control {

std::string_view to_string(FilterKind kind) noexcept {
  return to_name(kFilterKindNames, kind);
}

std::optional<FilterKind> filter_kind_from_string(std::string_view name) noexcept {
  return from_name(kFilterKindNames, name);
}

std::string_view to_string(MasterVelocitySource source) noexcept {
  return to_name(kMasterVelocitySourceNames, source);
}

std::optional<MasterVelocitySource> master_velocity_source_from_string(
    std::string_view name) noexcept {
  return from_name(kMasterVelocitySourceNames, name);
}

std::string_view to_string(FeedbackSource source) noexcept {
  return to_name(kFeedbackSourceNames, source);
}

std::optional<FeedbackSource> feedback_source_from_string(std::string_view name) noexcept {
  return from_name(kFeedbackSourceNames, name);
}

std::string_view to_string(JointType type) noexcept {
  return to_name(kJointTypeNames, type);
}

std::optional<JointType> joint_type_from_string(std::string_view name) noexcept {
  return from_name(kJointTypeNames, name);
}

}  // namespace teleop::control
