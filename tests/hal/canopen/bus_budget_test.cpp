// Bus budget against the exact bit counts of docs/reference.md#can-frame-bit-counts and
// #can-bus-load.
#include "teleop/hal/canopen/bus_budget.hpp"

#include <gtest/gtest.h>

#include "teleop/hal/canopen/drive_system.hpp"
#include "teleop/hal/canopen/errors.hpp"

namespace co = teleop::hal::canopen;

namespace {
/// n drives on one 1 Mbit/s bus at 1 kHz, heartbeats off (cyclic traffic only).
co::DriveSystemConfig one_bus(int n, bool cyclic_control_status) {
  co::DriveSystemConfig cfg{};
  cfg.buses.push_back(co::BusConfig{.name = "bus0", .interface = "can0"});
  cfg.master_heartbeat_ms = 0;
  cfg.drive_master_timeout_ms = 0;
  cfg.drive_heartbeat_ms = 0;
  cfg.heartbeat_timeout_ms = 0;
  cfg.status_event_timer_ms = 0;
  cfg.control_status_cyclic = cyclic_control_status;
  for (int j = 0; j < n; ++j) {
    co::DriveConfig d{};
    d.name = "j" + std::to_string(j);
    d.joint = j;
    d.bus = "bus0";
    d.node_id = static_cast<std::uint8_t>(j + 1);
    d.counts_per_unit = 1000.0;
    cfg.drives.push_back(d);
  }
  return cfg;
}
}  // namespace

TEST(BusBudget, FrameBitsMatchTheReferenceTable) {
  using teleop::hal::can_frame_bits;
  using teleop::hal::CanStuffing;
  EXPECT_EQ(can_frame_bits(0, CanStuffing::kNominal), 47U);
  EXPECT_EQ(can_frame_bits(4, CanStuffing::kNominal), 79U);
  EXPECT_EQ(can_frame_bits(6, CanStuffing::kNominal), 95U);
  EXPECT_EQ(can_frame_bits(8, CanStuffing::kNominal), 111U);
  EXPECT_EQ(can_frame_bits(0, CanStuffing::kWorstCase), 55U);
  EXPECT_EQ(can_frame_bits(4, CanStuffing::kWorstCase), 95U);
  EXPECT_EQ(can_frame_bits(6, CanStuffing::kWorstCase), 115U);
  EXPECT_EQ(can_frame_bits(8, CanStuffing::kWorstCase), 135U);
}

TEST(BusBudget, SixDrivesFourByteOnOneBusIs99Point5PercentNominal) {
  auto cfg = one_bus(6, false);
  cfg.buses[0].budget_ceiling_percent = 100.0;
  const auto r = co::compute_bus_budget(cfg);
  ASSERT_EQ(r.buses.size(), 1U);
  const auto& b = r.buses[0];
  EXPECT_DOUBLE_EQ(b.bit_time_budget, 1000.0);
  EXPECT_DOUBLE_EQ(b.cyclic_bits_nominal, 47.0 + 12 * 79.0);  // 995
  EXPECT_DOUBLE_EQ(b.cyclic_bits_worst, 55.0 + 12 * 95.0);    // 1195
  EXPECT_DOUBLE_EQ(b.background_bits_nominal, 0.0);
  EXPECT_NEAR(b.nominal_load, 0.995, 1e-12);
  EXPECT_NEAR(b.worst_load, 1.195, 1e-12);
  EXPECT_FALSE(b.ok);
  EXPECT_FALSE(r.ok);
}

TEST(BusBudget, SixDrivesSixByteIs119PercentNominal) {
  const auto r = co::compute_bus_budget(one_bus(6, true));
  // 47 + 12 × 95 = 1187 bits: 118.7 % (docs/reference.md#can-bus-load).
  EXPECT_NEAR(r.buses[0].nominal_load, 1.187, 1e-12);
  EXPECT_NEAR(r.buses[0].worst_load, 1.435, 1e-12);
}

TEST(BusBudget, FeedbackEverySecondSyncHalvesTheTpdoLoad) {
  auto cfg = one_bus(6, false);
  cfg.buses[0].feedback_every_n_sync = 2;
  const auto r = co::compute_bus_budget(cfg);
  EXPECT_DOUBLE_EQ(r.buses[0].cyclic_bits_nominal, 47.0 + 6 * 79.0 + 3 * 79.0);
  EXPECT_DOUBLE_EQ(r.buses[0].cyclic_bits_worst, 55.0 + 6 * 95.0 + 3 * 95.0);
}

TEST(BusBudget, ShippedDefaultPassesWithHeartbeatsIncluded) {
  const auto cfg = co::default_drive_system_config();
  const auto r = co::compute_bus_budget(cfg);
  ASSERT_TRUE(r.ok) << r.message;
  ASSERT_EQ(r.buses.size(), 2U);
  for (const auto& b : r.buses) {
    EXPECT_EQ(b.drives, 3);
    EXPECT_DOUBLE_EQ(b.cyclic_bits_nominal, 47.0 + 6 * 79.0);  // 521 -> 52.1 %
    EXPECT_DOUBLE_EQ(b.cyclic_bits_worst, 55.0 + 6 * 95.0);    // 625 -> 62.5 %
    // Background per 1 ms: master heartbeat every 50 ms, 3 drive heartbeats every 100 ms (1 B
    // frames, 55 bits), 3 statusword event-timer TPDOs every 100 ms (2 B, 63 bits).
    EXPECT_NEAR(b.background_bits_nominal, 55.0 / 50 + 3 * 55.0 / 100 + 3 * 63.0 / 100, 1e-9);
    EXPECT_NEAR(b.nominal_load, (521.0 + b.background_bits_nominal) / 1000.0, 1e-12);
    EXPECT_LT(b.worst_load, 0.8);
  }
  EXPECT_NE(r.message.find("OK"), std::string::npos);
}

TEST(BusBudget, CanFdPacksTargetsIntoOneFrame) {
  auto cfg = one_bus(6, false);
  cfg.buses[0].fd = true;
  const auto r = co::compute_bus_budget(cfg);
  // 24-byte FD command frame with BRS at 1/5 Mbit/s: 30 bits at 1 Mbit/s + 37 + 192 data-phase
  // bits at 5 Mbit/s = 30 + 45.8 = 75.8 bit times; plus SYNC 47 and 6 TPDOs 79.
  EXPECT_NEAR(r.buses[0].cyclic_bits_nominal, 47.0 + 75.8 + 6 * 79.0, 0.01);
  EXPECT_TRUE(r.buses[0].ok);
}

TEST(BusBudget, OverBudgetConfigIsRefusedWithNumbersAndWaysOut) {
  auto cfg = one_bus(6, false);
  const auto r = co::compute_bus_budget(cfg);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.message.find("99.5 %"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("119.5 %"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("80.0 %"), std::string::npos) << r.message;
  for (const char* way : {"split the drives", "feedback_every_n_sync", "event-driven", "CAN FD"}) {
    EXPECT_NE(r.message.find(way), std::string::npos) << way;
  }
  // The DriveSystem refuses it at construction.
  teleop::hal::SimClock clock;
  co::ChannelMap none;
  try {
    co::DriveSystem system(cfg, none, clock);
    FAIL() << "an over-budget config was accepted";
  } catch (const co::DriveConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("budget exceeded"), std::string::npos) << e.what();
  }
}
