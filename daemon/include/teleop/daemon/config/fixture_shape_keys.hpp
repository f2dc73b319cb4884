#pragma once
// The keys of each forbidden-region shape, once, for the three places that spell them: the
// `fixtures.regions[i]` entries of teleopd.yaml (config_fixtures.cpp), the control socket's
// fixture-region request (control_fixture_requests.cpp) and teleopctl's `fixture region`
// arguments (teleopctl_fixture.cpp). Header-only and free of the control library, because teleopctl
// links only teleop_core: entry i is control::RegionShape value i, spelled as in
// control::kRegionShapeNames (fixture_change.hpp checks both at compile time).
#include <array>
#include <cstddef>
#include <string_view>

namespace teleop::daemon {

/// One region shape: its spelling, the keys of its two defining values (besides `shape`) and
/// teleopctl's names of its numbers.
struct FixtureShapeKeys {
  const char* shape;           ///< spelling (`shape:` value)
  const char* first;           ///< first point -> FixtureRegion::a / RegionSpec::a [m]
  const char* first_meaning;   ///< what the first point is, "[x, y, z] in m" (messages)
  const char* second;          ///< radius [m] (sphere) or second vector -> radius_m / b
  const char* second_meaning;  ///< what the second value is (messages)
  bool second_is_radius;       ///< the second value is one number (sphere), else a vector
  /// teleopctl's names of the numbers, in order (a sphere takes 4, the rest are nullptr).
  std::array<const char*, 6> arguments;
  /// How many numbers teleopctl takes: 3 for the first point, then 1 (radius) or 3.
  [[nodiscard]] constexpr std::size_t argument_count() const noexcept {
    return second_is_radius ? 4 : 6;
  }
};

/// Every region shape, in the order of control::RegionShape.
// clang-format off
inline constexpr std::array<FixtureShapeKeys, 3> kFixtureShapeKeys{{
    {"sphere", "centre_m", "the centre [x, y, z] in m", "radius_m", "the radius in m", true,
     {"CX", "CY", "CZ", "R", nullptr, nullptr}},
    {"box", "min_m", "the lower corner [x, y, z] in m", "max_m", "the upper corner [x, y, z] in m",
     false, {"X0", "Y0", "Z0", "X1", "Y1", "Z1"}},
    {"half_space", "point_m", "a point of the plane [x, y, z] in m", "normal",
     "the normal [x, y, z], pointing into the forbidden side", false,
     {"PX", "PY", "PZ", "NX", "NY", "NZ"}},
}};
// clang-format on

/// The shape spelled `shape`, nullptr when none is.
[[nodiscard]] constexpr const FixtureShapeKeys* find_fixture_shape(
    std::string_view shape) noexcept {
  for (const FixtureShapeKeys& keys : kFixtureShapeKeys) {
    if (shape == keys.shape) {
      return &keys;
    }
  }
  return nullptr;
}

}  // namespace teleop::daemon
