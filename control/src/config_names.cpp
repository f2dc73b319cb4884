// Text names of the configuration enums.
#include "teleop/control/config_names.hpp"

#include <initializer_list>

namespace teleop::control {
namespace {
/// The value among `values` whose to_string() is `name` (each name is written once, in to_string).
template <typename Enum>
std::optional<Enum> from_name(std::string_view name, std::initializer_list<Enum> values) noexcept {
  for (const Enum v : values) {
    if (name == to_string(v)) {
      return v;
    }
  }
  return std::nullopt;
}
}  // namespace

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
  return from_name(name, {FilterKind::kNone, FilterKind::kMovingAverage, FilterKind::kButterworth,
                          FilterKind::kOneEuro});
}

std::string_view to_string(MasterVelocitySource source) noexcept {
  return source == MasterVelocitySource::kMasterJacobian ? "master_jacobian"
                                                         : "filtered_difference";
}

std::optional<MasterVelocitySource> master_velocity_source_from_string(
    std::string_view name) noexcept {
  return from_name(
      name, {MasterVelocitySource::kFilteredDifference, MasterVelocitySource::kMasterJacobian});
}

std::string_view to_string(FeedbackSource source) noexcept {
  return source == FeedbackSource::kMeasured ? "measured" : "commanded";
}

std::optional<FeedbackSource> feedback_source_from_string(std::string_view name) noexcept {
  return from_name(name, {FeedbackSource::kCommanded, FeedbackSource::kMeasured});
}

std::string_view to_string(JointType type) noexcept {
  return type == JointType::kPrismatic ? "prismatic" : "revolute";
}

std::optional<JointType> joint_type_from_string(std::string_view name) noexcept {
  return from_name(name, {JointType::kRevolute, JointType::kPrismatic});
}

}  // namespace teleop::control
