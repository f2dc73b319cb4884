// config/robots/*.yaml and the C++ factories in robots.hpp describe the same robots (the daemon
// parses the YAML; the control tests use the factories). Parsed here with yaml-cpp, test-only.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <string>

#include "teleop/control/config_names.hpp"
#include "teleop/control/robots.hpp"

namespace teleop::control {
namespace {

Isometry3 transform(const YAML::Node& n) {
  if (!n) {
    return Isometry3::Identity();
  }
  const auto xyz = n["xyz_m"];
  const auto rpy = n["rpy_rad"];
  return transform_from_xyz_rpy(
      Vector3(xyz[0].as<double>(), xyz[1].as<double>(), xyz[2].as<double>()),
      Vector3(rpy[0].as<double>(), rpy[1].as<double>(), rpy[2].as<double>()));
}

void expect_same(const std::string& file, const ChainDescription& expected) {
  const YAML::Node root = YAML::LoadFile(std::string(TELEOP_SOURCE_DIR) + "/config/robots/" + file);
  EXPECT_EQ(root["name"].as<std::string>(), expected.name);
  EXPECT_EQ(root["convention"].as<std::string>(), expected.convention);
  const YAML::Node joints = root["joints"];
  ASSERT_EQ(joints.size(), expected.joints.size());
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const DhJoint& e = expected.joints[i];
    const YAML::Node j = joints[i];
    EXPECT_EQ(joint_type_from_string(j["type"].as<std::string>()), e.type) << file << " " << i;
    // Exact: the YAML holds the shortest round-trip representation of each double.
    EXPECT_EQ(j["a_m"].as<double>(), e.a_m) << file << " joint " << i;
    EXPECT_EQ(j["alpha_rad"].as<double>(), e.alpha_rad) << file << " joint " << i;
    EXPECT_EQ(j["d_m"].as<double>(), e.d_m) << file << " joint " << i;
    EXPECT_EQ(j["theta_offset_rad"].as<double>(), e.theta_offset_rad) << file << " joint " << i;
    EXPECT_EQ(j["min"].as<double>(), e.min) << file << " joint " << i;
    EXPECT_EQ(j["max"].as<double>(), e.max) << file << " joint " << i;
    EXPECT_EQ(j["max_velocity"].as<double>(), e.max_velocity) << file << " joint " << i;
  }
  EXPECT_TRUE(transform(root["base"]).isApprox(expected.base, 1e-15)) << file;
  EXPECT_TRUE(transform(root["tool"]).isApprox(expected.tool, 1e-15)) << file;
}

TEST(RobotModels, YamlMatchesFactories) {
  expect_same("puma560_like.yaml", robots::puma560_like());
  expect_same("puncture_arm.yaml", robots::puncture_arm());
}

}  // namespace
}  // namespace teleop::control
