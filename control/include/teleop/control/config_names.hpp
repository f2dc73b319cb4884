#pragma once
// Text names of the configuration enums, as used in teleopd.yaml (so the daemon's parser and the
// docs agree): filter kinds none|moving_average|butterworth|one_euro, master velocity sources
// filtered_difference|master_jacobian, feedback sources commanded|measured, joint types
// revolute|prismatic.
#include <optional>
#include <string_view>

#include "teleop/control/chain_description.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/control/vector_filter.hpp"
#include "teleop/core/enum_names.hpp"

namespace teleop::control {

/// YAML spellings of the filter kinds (`filters.*.type`).
inline constexpr EnumNames<FilterKind, 5> kFilterKindNames{{
    {FilterKind::kNone, "none"},
    {FilterKind::kMovingAverage, "moving_average"},
    {FilterKind::kButterworth, "butterworth"},
    {FilterKind::kOneEuro, "one_euro"},
    {FilterKind::kTremorCanceller, "tremor_canceller"},
}};
/// Spellings of the master velocity sources.
inline constexpr EnumNames<MasterVelocitySource, 2> kMasterVelocitySourceNames{{
    {MasterVelocitySource::kFilteredDifference, "filtered_difference"},
    {MasterVelocitySource::kMasterJacobian, "master_jacobian"},
}};
/// YAML spellings of the feedback sources (`slave.feedback`).
inline constexpr EnumNames<FeedbackSource, 2> kFeedbackSourceNames{{
    {FeedbackSource::kCommanded, "commanded"},
    {FeedbackSource::kMeasured, "measured"},
}};
/// YAML spellings of the IK priorities (`slave.ik.priority`).
inline constexpr EnumNames<IkPriority, 2> kIkPriorityNames{{
    {IkPriority::kTipFirst, "tip_first"},
    {IkPriority::kWeighted, "weighted"},
}};
/// YAML spellings of the joint types (robot files, `joints[i].type`).
inline constexpr EnumNames<JointType, 2> kJointTypeNames{{
    {JointType::kRevolute, "revolute"},
    {JointType::kPrismatic, "prismatic"},
}};

/// "none", "moving_average", "butterworth" or "one_euro".
std::string_view to_string(FilterKind kind) noexcept;
/// Parses a filter kind name; empty if unknown.
std::optional<FilterKind> filter_kind_from_string(std::string_view name) noexcept;

/// "filtered_difference" or "master_jacobian".
std::string_view to_string(MasterVelocitySource source) noexcept;
/// Parses a master velocity source name; empty if unknown.
std::optional<MasterVelocitySource> master_velocity_source_from_string(
    std::string_view name) noexcept;

/// "commanded" or "measured".
std::string_view to_string(FeedbackSource source) noexcept;
/// Parses a feedback source name; empty if unknown.
std::optional<FeedbackSource> feedback_source_from_string(std::string_view name) noexcept;

/// "revolute" or "prismatic".
std::string_view to_string(JointType type) noexcept;
/// Parses a joint type name; empty if unknown.
std::optional<JointType> joint_type_from_string(std::string_view name) noexcept;

}  // namespace teleop::control
