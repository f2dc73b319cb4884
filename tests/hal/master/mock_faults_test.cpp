// Mock fault injection: NaN window, position jump, device error (sticky, not masked as stale).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "mock_helpers.hpp"

namespace {

using teleop::Vector3;
using teleop::hal::MasterConfig;
using teleop::hal::MasterStatus;
using teleop::hal::MockFault;
using teleop::hal::MockFaultKind;

TEST(MockFaults, NanWindow) {
  MasterConfig c;
  c.mock.scenario = teleop::hal::MockScenario::kLineX;
  c.mock.faults = {MockFault{MockFaultKind::kNan, 0.2, 0.05, Vector3::Zero(), ""}};
  const auto s = teleop::test::run_stepped(c, 0.4);
  EXPECT_TRUE(std::isfinite(s[199].position_m[0]));
  for (int i = 200; i < 250; ++i) {
    ASSERT_TRUE(std::isnan(s[static_cast<std::size_t>(i)].position_m[0])) << i;
    ASSERT_TRUE(std::isnan(s[static_cast<std::size_t>(i)].velocity_mps[1])) << i;
    ASSERT_TRUE(std::isnan(s[static_cast<std::size_t>(i)].joint_angles_rad[2])) << i;
  }
  EXPECT_TRUE(std::isfinite(s[250].position_m[0]));
  EXPECT_EQ(s[220].status, MasterStatus::kOk);  // garbage data, but the device says fine
}

TEST(MockFaults, PositionJumpStaysOffset) {
  MasterConfig c;
  c.mock.faults = {MockFault{MockFaultKind::kJump, 0.1, 0.0, Vector3(0.02, 0.0, -0.01), ""}};
  const auto s = teleop::test::run_stepped(c, 0.3);
  EXPECT_LT(s[99].position().norm(), 1e-15);
  EXPECT_LT((s[100].position() - Vector3(0.02, 0.0, -0.01)).norm(), 1e-15);
  EXPECT_LT((s[300].position() - Vector3(0.02, 0.0, -0.01)).norm(), 1e-15);
}

TEST(MockFaults, DeviceErrorIsStickyWithItsMessage) {
  MasterConfig c;
  c.mock.faults = {MockFault{MockFaultKind::kDeviceError, 0.15, 0.0, Vector3::Zero(),
                             "HD_COMM_ERROR (simulated)"}};
  const auto s = teleop::test::run_stepped(c, 0.3);
  EXPECT_EQ(s[149].status, MasterStatus::kOk);
  EXPECT_EQ(s[150].status, MasterStatus::kError);
  EXPECT_EQ(s[150].error.view(), "HD_COMM_ERROR (simulated)");
  EXPECT_EQ(s[300].status, MasterStatus::kError);
}

TEST(MockFaults, ErrorTextIsTruncatedNotOverflowed) {
  MasterConfig c;
  c.mock.faults = {
      MockFault{MockFaultKind::kDeviceError, 0.0, 0.0, Vector3::Zero(), std::string(300, 'e')}};
  const auto s = teleop::test::run_stepped(c, 0.01);
  EXPECT_EQ(s.back().error.view().size(), teleop::hal::MasterErrorText::kCapacity - 1);
}

}  // namespace
