// The plain-data fixture specs (exchange/fixture_change.hpp) and the region-shape key table
// (config/fixture_shape_keys.hpp): AxisSpec and RegionSpec default to the control types' own
// defaults, and every key of the table is a `fixtures.regions[i]` key of the configuration, so the
// file, the control socket and teleopctl spell the shapes alike.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "teleop/control/fixtures.hpp"
#include "teleop/core/enum_names.hpp"
#include "teleop/daemon/config/config_keys.hpp"
#include "teleop/daemon/config/fixture_shape_keys.hpp"
#include "teleop/daemon/exchange/fixture_change.hpp"

namespace teleop::daemon {
namespace {

TEST(FixtureSpec, AxisSpecDefaultsAreInsertionAxisDefaults) {
  control::InsertionAxis base;
  base.capture_speed_m_s = 0.123;  // kept from the base, not part of the spec
  const control::InsertionAxis axis = to_axis(AxisSpec{}, base);
  const control::InsertionAxis defaults{};
  EXPECT_EQ(axis.mode, defaults.mode);
  EXPECT_EQ(axis.entry_m, defaults.entry_m);
  EXPECT_EQ(axis.target_m, defaults.target_m);
  EXPECT_EQ(axis.guide_factor, defaults.guide_factor);
  EXPECT_EQ(axis.depth_stop, defaults.depth_stop);
  EXPECT_EQ(axis.depth_margin_m, defaults.depth_margin_m);
  EXPECT_EQ(axis.align_tool, defaults.align_tool);
  EXPECT_EQ(axis.capture_speed_m_s, 0.123);
}

TEST(FixtureSpec, RegionSpecDefaultsAreFixtureRegionDefaults) {
  const control::FixtureRegion region = to_region(RegionSpec{});
  const control::FixtureRegion defaults{};
  EXPECT_EQ(region.shape, defaults.shape);
  EXPECT_EQ(region.a, defaults.a);
  EXPECT_EQ(region.b, defaults.b);
  EXPECT_EQ(region.radius_m, defaults.radius_m);
  EXPECT_FALSE(region.keep_in);
}

TEST(FixtureShapeKeys, OneEntryPerShapeWithConfigurationKeys) {
  std::set<std::string> keys;
  for (const auto& name : control::kRegionShapeNames) {
    const FixtureShapeKeys& k = fixture_shape_keys(name.value);
    EXPECT_EQ(std::string(k.shape), std::string(name.name));
    EXPECT_EQ(find_fixture_shape(name.name), &k);
    EXPECT_EQ(k.second_is_radius, name.value == control::RegionShape::kSphere);
    for (const char* key : {k.first, k.second}) {
      EXPECT_TRUE(keys.insert(key).second) << key << " belongs to one shape only";
      EXPECT_NE(find_config_key(std::string("fixtures.regions[i].") + key), nullptr) << key;
    }
    for (std::size_t i = 0; i < k.arguments.size(); ++i) {
      EXPECT_EQ(k.arguments.at(i) != nullptr, i < k.argument_count()) << k.shape << " " << i;
    }
  }
  EXPECT_EQ(find_fixture_shape("cone"), nullptr);
}

}  // namespace
}  // namespace teleop::daemon
