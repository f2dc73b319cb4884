#pragma once
// A run-time change of the virtual fixtures (teleopctl fixture ..., docs/control-interface.md),
// carried from the control socket to the 1 kHz loop inside a ControlCommand: plain old data
// (std::array, not Eigen) so the command ring can copy it. The loop checks it against the state
// and the slave tip, and applies it or refuses it with a message.
#include <array>
#include <cstdint>

#include "teleop/control/fixtures.hpp"

namespace teleop::daemon {

/// What a fixture command does.
enum class FixtureChangeKind : std::uint8_t {
  kSetAxis = 0,       ///< replace the insertion axis with `axis`
  kAddRegion = 1,     ///< add `region` to the forbidden regions
  kClearAxis = 2,     ///< remove the insertion axis (mode off)
  kClearRegions = 3,  ///< remove every forbidden region
  kClearAll = 4,      ///< both
};

/// The insertion axis as plain data (control::InsertionAxis's fields).
struct AxisSpec {
  control::AxisMode mode{control::AxisMode::kOff};  ///< off, guide, constrain
  std::array<double, 3> entry_m{};                  ///< E [m], slave base frame
  std::array<double, 3> target_m{};                 ///< T [m], slave base frame
  double guide_factor{0.2};                         ///< guide: off-axis factor 0..1
  bool depth_stop{true};                            ///< stop at T - depth_margin_m
  double depth_margin_m{0.0};                       ///< [m]
  bool align_tool{true};                            ///< constrain: tool z along E -> T
};

/// A forbidden region as plain data (control::FixtureRegion's fields; never keep-in).
struct RegionSpec {
  control::RegionShape shape{control::RegionShape::kSphere};  ///< sphere, box, half_space
  std::array<double, 3> a{};  ///< sphere centre / box min / plane point [m]
  std::array<double, 3> b{};  ///< box max [m] / half-space normal
  double radius_m{0.0};       ///< sphere radius [m]
};

/// One change.
struct FixtureChange {
  FixtureChangeKind kind{FixtureChangeKind::kClearAll};  ///< what to do
  AxisSpec axis{};                                       ///< kSetAxis
  RegionSpec region{};                                   ///< kAddRegion
};

/// The axis of `spec` with the other settings (capture speed, align rate) from `base`.
[[nodiscard]] control::InsertionAxis to_axis(const AxisSpec& spec,
                                             const control::InsertionAxis& base) noexcept;
/// The region of `spec`.
[[nodiscard]] control::FixtureRegion to_region(const RegionSpec& spec) noexcept;

}  // namespace teleop::daemon
