#pragma once
// A run-time change of the virtual fixtures (teleopctl fixture ..., docs/control-interface.md),
// carried from the control socket to the 1 kHz loop inside a ControlCommand: plain old data
// (std::array, not Eigen) so the command ring can copy it. The loop checks it against the state
// and the slave tip, and applies it or refuses it with a message.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "teleop/control/fixtures.hpp"
#include "teleop/core/types.hpp"
#include "teleop/daemon/config/fixture_shape_keys.hpp"

namespace teleop::daemon {

/// What a fixture command does.
enum class FixtureChangeKind : std::uint8_t {
  kSetAxis = 0,       ///< replace the insertion axis with `axis`
  kAddRegion = 1,     ///< add `region` to the forbidden regions
  kClearAxis = 2,     ///< remove the insertion axis (mode off)
  kClearRegions = 3,  ///< remove every forbidden region
  kClearAll = 4,      ///< both
};

namespace detail {
/// `v` as plain data.
[[nodiscard]] inline std::array<double, 3> plain(const teleop::Vector3& v) noexcept {
  return {v.x(), v.y(), v.z()};
}
/// Whether kFixtureShapeKeys lists control::RegionShape's values in order, spelled as
/// control::kRegionShapeNames.
[[nodiscard]] constexpr bool shape_keys_follow_region_shapes() noexcept {
  if (kFixtureShapeKeys.size() != control::kRegionShapeNames.size()) {
    return false;
  }
  for (std::size_t i = 0; i < kFixtureShapeKeys.size(); ++i) {
    const auto& name = control::kRegionShapeNames.at(i);
    if (static_cast<std::size_t>(name.value) != i ||
        name.name != std::string_view(kFixtureShapeKeys.at(i).shape)) {
      return false;
    }
  }
  return true;
}
}  // namespace detail
static_assert(detail::shape_keys_follow_region_shapes(),
              "kFixtureShapeKeys: one entry per control::RegionShape, in its order and spelling");

/// The keys of region shape `shape` (fixture_shape_keys.hpp); std::out_of_range for a value that
/// is none.
[[nodiscard]] constexpr const FixtureShapeKeys& fixture_shape_keys(control::RegionShape shape) {
  return kFixtureShapeKeys.at(static_cast<std::size_t>(shape));
}

/// The insertion axis as plain data: control::InsertionAxis's fields and defaults, but for its
/// capture speed and align rate (to_axis() keeps the configured ones).
struct AxisSpec {
  control::AxisMode mode{control::InsertionAxis{}.mode};  ///< off, guide, constrain
  /// E [m], slave base frame.
  std::array<double, 3> entry_m{detail::plain(control::InsertionAxis{}.entry_m)};
  /// T [m], slave base frame.
  std::array<double, 3> target_m{detail::plain(control::InsertionAxis{}.target_m)};
  double guide_factor{control::InsertionAxis{}.guide_factor};      ///< guide: off-axis factor 0..1
  bool depth_stop{control::InsertionAxis{}.depth_stop};            ///< stop at T - depth_margin_m
  double depth_margin_m{control::InsertionAxis{}.depth_margin_m};  ///< [m]
  bool align_tool{control::InsertionAxis{}.align_tool};  ///< constrain: tool z along E -> T
};

/// A forbidden region as plain data: control::FixtureRegion's fields and defaults (never
/// keep-in). Its values are the keys of fixture_shape_keys(shape).
struct RegionSpec {
  control::RegionShape shape{control::FixtureRegion{}.shape};  ///< sphere, box, half_space
  /// Sphere centre / box min / plane point [m].
  std::array<double, 3> a{detail::plain(control::FixtureRegion{}.a)};
  /// Box max [m] / half-space normal.
  std::array<double, 3> b{detail::plain(control::FixtureRegion{}.b)};
  double radius_m{control::FixtureRegion{}.radius_m};  ///< sphere radius [m]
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
