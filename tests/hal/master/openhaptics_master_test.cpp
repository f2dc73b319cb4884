// The OpenHaptics backend's source built against the project's HD API stand-in: units and frames,
// the vendor scheme (calls, order, priority, frames), init failure message, comm error mid-run,
// scheduler stopping -> stale, force output, allocation-free reads.
#include "teleop/hal/master/openhaptics_master.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "hd_standin_control.hpp"
#include "teleop/hal/master/master_error.hpp"

namespace {

namespace sb = teleop::test::hd_standin;
using teleop::control::Vector3;
using teleop::hal::MasterConfig;
using teleop::hal::MasterError;
using teleop::hal::MasterSample;
using teleop::hal::MasterStatus;
using teleop::hal::SimClock;
using teleop::hal::TimeNs;

constexpr TimeNs kMs = 1'000'000;

// Device data in HD units for tick k: a known position, velocity, a rotation of 0.5 rad about +y
// in the transform, joints with the third relative to the base.
sb::DeviceState state_at(std::uint64_t k) {
  sb::DeviceState d;
  const double x = 10.0 + static_cast<double>(k);
  d.position_mm = {x, -20.0, 30.0};
  d.velocity_mmps = {100.0, -50.0, 25.0};
  const double c = std::cos(0.5);
  const double s = std::sin(0.5);
  // Column-major: columns are the rotated axes; translation in elements 12..14 (mm).
  d.transform = {c, 0, -s, 0, 0, 1, 0, 0, s, 0, c, 0, x, -20.0, 30.0, 1};
  d.joints_rad = {0.1, 0.2, 0.5};
  d.gimbal_rad = {0.3, -0.4, 0.6};
  d.buttons = static_cast<int>(k % 4);
  return d;
}

class OpenHapticsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    sb::reset();
    sb::set_script(&state_at);
    config_.backend = teleop::hal::MasterBackend::kOpenHaptics;
    config_.stale_age_ms = 5.0;
  }
  // One servo tick per simulated millisecond.
  void run_ticks(int n) {
    for (int i = 0; i < n; ++i) {
      clock_.advance_ns(kMs);
      sb::tick(1);
    }
  }
  SimClock clock_{100 * kMs};
  MasterConfig config_;
};

TEST_F(OpenHapticsTest, SamplesHaveSiUnitsAndTheHdFrames) {
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  EXPECT_EQ(dev->info().model, "PHANTOM Omni (stand-in)");
  EXPECT_EQ(dev->info().serial, "STANDIN-0001");
  EXPECT_DOUBLE_EQ(dev->info().max_force_n, 3.3);
  EXPECT_LT((dev->info().workspace_m - Vector3(0.160, 0.120, 0.070)).norm(), 1e-12);
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kNotStarted);
  dev->start();
  run_ticks(3);
  const MasterSample s = dev->latest(clock_.now_ns());
  EXPECT_EQ(s.status, MasterStatus::kOk);
  EXPECT_EQ(s.sequence, 3U);
  EXPECT_EQ(s.timestamp_ns, 103 * kMs);
  EXPECT_LT((s.position() - Vector3(0.012, -0.020, 0.030)).norm(), 1e-15);  // mm -> m, tick 2
  EXPECT_LT((s.velocity() - Vector3(0.100, -0.050, 0.025)).norm(), 1e-15);  // mm/s -> m/s
  const Eigen::Quaterniond expect(Eigen::AngleAxisd(0.5, Vector3::UnitY()));
  EXPECT_LT(s.orientation().angularDistance(expect), 1e-12);  // column-major transform
  EXPECT_DOUBLE_EQ(s.joint_angles_rad[0], 0.1);
  EXPECT_DOUBLE_EQ(s.joint_angles_rad[1], 0.2);
  EXPECT_NEAR(s.joint_angles_rad[2], 0.3, 1e-15);  // 0.5 - 0.2: relative to joint 2
  EXPECT_DOUBLE_EQ(s.gimbal_angles_rad[2], 0.6);
  EXPECT_EQ(s.buttons, 2U);
  EXPECT_EQ(sb::out_of_frame_accesses(), 0U);
  dev->stop();
  dev->close();
}

TEST_F(OpenHapticsTest, FollowsTheVendorSchemeAndShutdownOrder) {
  {
    auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
    dev->open();
    dev->start();
    run_ticks(2);
    EXPECT_EQ(sb::last_priority(), HD_MAX_SCHEDULER_PRIORITY);
    dev->stop();
    dev->close();
    dev->close();  // idempotent
  }
  std::vector<std::string> api;  // the calls without the per-tick reads
  for (const std::string& c : sb::calls()) {
    if (c != "hdBeginFrame" && c != "hdEndFrame") {
      api.push_back(c);
    }
  }
  const std::vector<std::string> expect{"hdInitDevice",           "hdDisable",  // force off
                                        "hdScheduleAsynchronous", "hdStartScheduler",
                                        "hdStopScheduler",        "hdUnschedule",
                                        "hdDisableDevice"};
  EXPECT_EQ(api, expect);
  // Every tick bracketed by exactly one begin/end frame pair.
  EXPECT_EQ(std::count(sb::calls().begin(), sb::calls().end(), "hdBeginFrame"), 2);
  EXPECT_EQ(std::count(sb::calls().begin(), sb::calls().end(), "hdEndFrame"), 2);
  EXPECT_FALSE(sb::device_open());
  EXPECT_EQ(sb::scheduled_callbacks(), 0U);
}

TEST_F(OpenHapticsTest, DestructorShutsDownInOrder) {
  {
    auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
    dev->open();
    dev->start();
  }
  const auto& c = sb::calls();
  ASSERT_GE(c.size(), 3U);
  EXPECT_EQ(c[c.size() - 3], "hdStopScheduler");
  EXPECT_EQ(c[c.size() - 2], "hdUnschedule");
  EXPECT_EQ(c[c.size() - 1], "hdDisableDevice");
}

TEST_F(OpenHapticsTest, InitFailureNamesTheDeviceAndTheHdError) {
  config_.openhaptics.device_name = "Left Omni";
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  try {
    dev->open();
    FAIL() << "expected MasterError";
  } catch (const MasterError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'Left Omni'"), std::string::npos) << m;
    EXPECT_NE(m.find("failed to initialize haptic device"), std::string::npos) << m;
    EXPECT_NE(m.find(hdGetErrorString(HD_DEVICE_FAULT)), std::string::npos) << m;
    EXPECT_NE(m.find("Geomagic Touch Setup"), std::string::npos) << m;
  }
  sb::reset();
  sb::fail_init(HD_COMM_ERROR, 7);
  auto dev2 = teleop::hal::make_openhaptics_master(config_, clock_);
  config_.openhaptics.device_name = "Default Device";
  try {
    dev2->open();
    FAIL() << "expected MasterError";
  } catch (const MasterError& e) {
    EXPECT_NE(std::string(e.what()).find(hdGetErrorString(HD_COMM_ERROR)), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("internal 7"), std::string::npos) << e.what();
  }
}

TEST_F(OpenHapticsTest, SchedulerStartFailureUnschedulesAndExplains) {
  sb::fail_start_scheduler(HD_COMM_ERROR);
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  EXPECT_THROW(dev->start(), MasterError);
  EXPECT_EQ(sb::scheduled_callbacks(), 0U);
}

TEST_F(OpenHapticsTest, CommErrorMidRunTurnsStatusToErrorWithinOneSample) {
  sb::fail_comm_at_tick(5, 42);
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  run_ticks(5);  // ticks 0..4 fine
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kOk);
  run_ticks(1);  // tick 5: HD_COMM_ERROR inside the frame
  const MasterSample s = dev->latest(clock_.now_ns());
  EXPECT_EQ(s.status, MasterStatus::kError);
  EXPECT_EQ(s.sequence, 6U);
  const std::string m(s.error.view());
  EXPECT_NE(m.find("'Default Device'"), std::string::npos) << m;
  EXPECT_NE(m.find(hdGetErrorString(HD_COMM_ERROR)), std::string::npos) << m;
  EXPECT_EQ(sb::scheduled_callbacks(), 0U);  // the callback returned HD_CALLBACK_DONE
  run_ticks(20);
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kError);  // sticky, not stale
}

TEST_F(OpenHapticsTest, SchedulerStoppingMakesTheSampleStale) {
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  run_ticks(10);
  sb::pause_scheduler(true);
  const TimeNs last = dev->latest(clock_.now_ns()).timestamp_ns;
  for (int i = 0; i < 5; ++i) {
    run_ticks(1);
    EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kOk);
  }
  clock_.advance_ns(1);
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kStale);
  EXPECT_EQ(clock_.now_ns() - last, 5 * kMs + 1);
}

TEST_F(OpenHapticsTest, ForceOutputOnlyWhenConfiguredAndClamped) {
  {
    auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
    dev->open();
    dev->start();
    dev->set_force(Vector3(1.0, 0.0, 0.0));
    run_ticks(3);
    EXPECT_FALSE(sb::force_output_enabled());
    EXPECT_EQ(sb::force_writes(), 0U);
  }
  sb::reset();
  sb::set_script(&state_at);
  config_.openhaptics.force_enabled = true;
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  EXPECT_TRUE(sb::force_output_enabled());
  dev->start();
  dev->set_force(Vector3(0.0, 6.0, 8.0));  // 10 N -> 3.3 N nominal maximum
  run_ticks(2);
  EXPECT_EQ(sb::force_writes(), 2U);
  const auto f = sb::last_force();
  EXPECT_NEAR(std::hypot(f[0], f[1], f[2]), 3.3, 1e-12);
  EXPECT_NEAR(f[2] / f[1], 8.0 / 6.0, 1e-12);
}

TEST_F(OpenHapticsTest, LatestIsAllocationFree) {
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  run_ticks(2);
  const teleop::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 0; i < 1000; ++i) {
    sink += dev->latest(clock_.now_ns()).position_m[0];
    dev->set_force(Vector3(0.1, 0.0, 0.0));
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_GT(sink, 0.0);
}

TEST_F(OpenHapticsTest, ServoThreadAndReaderRaceCleanly) {
  // The callback runs on another thread (as the HD scheduler does) while this one reads.
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  std::atomic<bool> done{false};
  std::thread servo([&done] {
    sb::tick(20000);
    done.store(true);
  });
  std::uint64_t last = 0;
  int torn = 0;
  int reads = 0;
  int backwards = 0;
  while (!done.load()) {
    ++reads;
    const MasterSample s = dev->latest(0);
    if (s.status == MasterStatus::kNotStarted) {
      continue;
    }
    // Tick k = sequence - 1 has x = 10 + k mm.
    if (std::abs(s.position_m[0] - (10.0 + static_cast<double>(s.sequence - 1)) * 1e-3) > 1e-12) {
      ++torn;
    }
    backwards += s.sequence < last ? 1 : 0;
    last = s.sequence;
  }
  servo.join();
  EXPECT_EQ(backwards, 0);
  EXPECT_EQ(torn, 0);
  EXPECT_GT(reads, 0);
  EXPECT_EQ(dev->latest(0).sequence, 20000U);
}

}  // namespace
