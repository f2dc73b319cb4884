// Text names of the configuration enums.
#include "teleop/control/config_names.hpp"

namespace teleop::control {

std::string_view to_string(FilterKind kind) noexcept {
  switch (kind) {
    case FilterKind::kNone:
      return "none";
    case FilterKind::kMovingAverage:
      return "moving_average";
    case FilterKind::kButterworth:
      return "butterworth";
    case FilterKind::kOneEuro:
      return "one_euro";
  }
  return "unknown";
}

std::optional<FilterKind> filter_kind_from_string(std::string_view name) noexcept {
  for (const FilterKind k : {FilterKind::kNone, FilterKind::kMovingAverage,
                             FilterKind::kButterworth, FilterKind::kOneEuro}) {
    if (name == to_string(k)) {
      return k;
    }
  }
  return std::nullopt;
}

std::string_view to_string(MasterVelocitySource source) noexcept {
  return source == MasterVelocitySource::kMasterJacobian ? "master_jacobian"
                                                         : "filtered_difference";
}

std::optional<MasterVelocitySource> master_velocity_source_from_string(
    std::string_view name) noexcept {
  if (name == "filtered_difference") {
    return MasterVelocitySource::kFilteredDifference;
  }
  if (name == "master_jacobian") {
    return MasterVelocitySource::kMasterJacobian;
  }
  return std::nullopt;
}

std::string_view to_string(FeedbackSource source) noexcept {
  return source == FeedbackSource::kMeasured ? "measured" : "commanded";
}

std::optional<FeedbackSource> feedback_source_from_string(std::string_view name) noexcept {
  if (name == "commanded") {
    return FeedbackSource::kCommanded;
  }
  if (name == "measured") {
    return FeedbackSource::kMeasured;
  }
  return std::nullopt;
}

std::string_view to_string(JointType type) noexcept {
  return type == JointType::kPrismatic ? "prismatic" : "revolute";
}

std::optional<JointType> joint_type_from_string(std::string_view name) noexcept {
  if (name == "revolute") {
    return JointType::kRevolute;
  }
  if (name == "prismatic") {
    return JointType::kPrismatic;
  }
  return std::nullopt;
}

}  // namespace teleop::control
