// The OpenHaptics backend's source built against the project's HD API stand-in (which carries the
// SDK's constant values): units and frames, the vendor scheme (calls, order, priority, frames,
// servo rate), init failure messages (licence included), leftover errors, calibration, the error
// classes (fatal vs force errors), scheduler stopping -> stale, the force path (continuous clamp,
// peak refused, rate limit, stale command), allocation-free reads.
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
using teleop::Vector3;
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
  d.buttons = static_cast<int>((k % 2 == 1 ? HD_DEVICE_BUTTON_1 : 0U) |
                               ((k / 2) % 2 == 1 ? HD_DEVICE_BUTTON_2 : 0U) | HD_DEVICE_BUTTON_3);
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
  // The message open() throws with ("" when it does not throw).
  static std::string open_error(teleop::hal::MasterDevice& dev) {
    try {
      dev.open();
    } catch (const MasterError& e) {
      return e.what();
    }
    return {};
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
  EXPECT_EQ(s.buttons, teleop::hal::kMasterButton2);  // tick 2: button 2; button 3 not passed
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
  std::vector<std::string> api;  // the calls without the per-tick ones
  for (const std::string& c : sb::calls()) {
    if (c != "hdBeginFrame" && c != "hdEndFrame" && c != "hdCheckCalibration") {
      api.push_back(c);
    }
  }
  const std::vector<std::string> expect{"hdInitDevice",       "hdDisable",  // force off
                                        "hdSetSchedulerRate", "hdScheduleAsynchronous",
                                        "hdStartScheduler",   "hdStopScheduler",
                                        "hdUnschedule",       "hdDisableDevice"};
  EXPECT_EQ(api, expect);
  // Every tick bracketed by exactly one begin/end frame pair.
  EXPECT_EQ(std::count(sb::calls().begin(), sb::calls().end(), "hdBeginFrame"), 2);
  EXPECT_EQ(std::count(sb::calls().begin(), sb::calls().end(), "hdEndFrame"), 2);
  EXPECT_FALSE(sb::device_open());
  EXPECT_EQ(sb::scheduled_callbacks(), 0U);
  EXPECT_EQ(sb::scheduler_rate(), 1000UL);  // master.rate_hz, set explicitly
  // The calibration is checked once per tick, before the frame.
  EXPECT_EQ(std::count(sb::calls().begin(), sb::calls().end(), "hdCheckCalibration"), 2);
}

TEST_F(OpenHapticsTest, DefaultNameIsTheSdksDefaultDeviceAndDisableIsConfigurable) {
  EXPECT_TRUE(config_.openhaptics.device_name.empty());  // HD_DEFAULT_DEVICE
  sb::set_known_devices({"Default PHANToM"});            // a FireWire Omni's name
  config_.openhaptics.disable_on_close = false;
  {
    auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
    dev->open();
    dev->start();
    run_ticks(1);
    EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kOk);
  }
  EXPECT_EQ(std::count(sb::calls().begin(), sb::calls().end(), "hdDisableDevice"), 0);
}

TEST_F(OpenHapticsTest, LeftoverErrorsOnTheStackDoNotFailOpen) {
  sb::push_error(HD_INVALID_ENUM, 0);  // e.g. from an earlier query of this process
  sb::push_error(HD_TIMER_ERROR, 3);
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  EXPECT_NO_THROW(dev->open());
  EXPECT_EQ(sb::pending_errors(), 0U);
  dev->start();
  run_ticks(2);
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kOk);
}

TEST_F(OpenHapticsTest, TheLicenceErrorIsNamed) {
  sb::fail_init(HD_INVALID_LICENSE, 0);
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  const std::string m = open_error(*dev);
  EXPECT_NE(m.find("licence"), std::string::npos) << m;
  EXPECT_NE(m.find("0x0600"), std::string::npos) << m;
}

TEST_F(OpenHapticsTest, NotCalibratedUntilTheStylusIsInTheInkwell) {
  sb::set_calibration(HD_CALIBRATION_NEEDS_MANUAL_INPUT);
  config_.openhaptics.force_enabled = true;
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  dev->set_force(Vector3(0.5, 0.0, 0.0));
  run_ticks(3);
  MasterSample s = dev->latest(clock_.now_ns());
  EXPECT_EQ(s.status, MasterStatus::kNotCalibrated);
  EXPECT_NE(std::string(s.error.view()).find("put the stylus in the inkwell"), std::string::npos)
      << s.error.view();
  const auto f = sb::last_force();
  EXPECT_EQ(std::hypot(f[0], f[1], f[2]), 0.0);    // no force before calibration
  EXPECT_TRUE(sb::calibration_updates().empty());  // nothing to update until the inkwell
  sb::put_in_inkwell();
  run_ticks(1);  // the SDK now needs an update: requested, effective from the next tick
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kNotCalibrated);
  ASSERT_EQ(sb::calibration_updates().size(), 1U);
  EXPECT_EQ(sb::calibration_updates()[0], HD_CALIBRATION_INKWELL);
  dev->set_force(Vector3(0.5, 0.0, 0.0));
  run_ticks(1);
  s = dev->latest(clock_.now_ns());
  EXPECT_EQ(s.status, MasterStatus::kOk);
  EXPECT_LT((s.position() - Vector3(0.014, -0.020, 0.030)).norm(), 1e-15);  // tick 4, real data
  EXPECT_NEAR(sb::last_force()[0], 0.02, 1e-12);  // rises from zero under the rate limit
}

TEST_F(OpenHapticsTest, CalibrationStyleFollowsWhatTheDeviceSupports) {
  sb::set_calibration_styles(static_cast<int>(HD_CALIBRATION_AUTO | HD_CALIBRATION_INKWELL));
  sb::set_calibration(HD_CALIBRATION_NEEDS_UPDATE);
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  run_ticks(2);
  ASSERT_FALSE(sb::calibration_updates().empty());
  EXPECT_EQ(sb::calibration_updates()[0], HD_CALIBRATION_AUTO);
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kOk);
  dev.reset();
  // An encoder-reset device calibrates once at open (in its reset position).
  sb::reset();
  sb::set_script(&state_at);
  sb::set_calibration_styles(static_cast<int>(HD_CALIBRATION_ENCODER_RESET));
  sb::set_calibration(HD_CALIBRATION_NEEDS_MANUAL_INPUT);
  auto dev2 = teleop::hal::make_openhaptics_master(config_, clock_);
  dev2->open();
  ASSERT_EQ(sb::calibration_updates().size(), 1U);
  EXPECT_EQ(sb::calibration_updates()[0], HD_CALIBRATION_ENCODER_RESET);
  dev2->start();
  run_ticks(1);
  EXPECT_EQ(dev2->latest(clock_.now_ns()).status, MasterStatus::kOk);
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
  const std::string m = open_error(*dev);
  EXPECT_NE(m.find("'Left Omni'"), std::string::npos) << m;
  EXPECT_NE(m.find("failed to initialize haptic device"), std::string::npos) << m;
  EXPECT_NE(m.find(hdGetErrorString(HD_DEVICE_FAULT)), std::string::npos) << m;
  EXPECT_NE(m.find("Geomagic Touch Setup"), std::string::npos) << m;
  sb::reset();
  sb::fail_init(HD_COMM_ERROR, 7);
  auto dev2 = teleop::hal::make_openhaptics_master(config_, clock_);
  const std::string m2 = open_error(*dev2);
  EXPECT_NE(m2.find(hdGetErrorString(HD_COMM_ERROR)), std::string::npos) << m2;
  EXPECT_NE(m2.find("internal 7"), std::string::npos) << m2;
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
  EXPECT_NE(m.find("'default device'"), std::string::npos) << m;
  EXPECT_NE(m.find(hdGetErrorString(HD_COMM_ERROR)), std::string::npos) << m;
  EXPECT_EQ(sb::scheduled_callbacks(), 0U);  // the callback returned HD_CALLBACK_DONE
  run_ticks(20);
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kError);  // sticky, not stale
  dev->stop();
  EXPECT_EQ(sb::unschedules_of_finished(), 0U);  // a finished callback is not unscheduled
}

TEST_F(OpenHapticsTest, ASpringFromTheSampleReachesTheDeviceInItsFrameWithItsSign) {
  // The stylus held at (12, -20, 6) mm in the HD frame; a spring toward the frame's origin,
  // F = -K p, computed from the sample (m) must arrive as HD_CURRENT_FORCE in N in the same frame:
  // every component against the position's, no axis swapped, no unit lost.
  sb::set_script([](std::uint64_t) {
    sb::DeviceState d;
    d.position_mm = {12.0, -20.0, 6.0};
    return d;
  });
  config_.openhaptics.force_enabled = true;
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  run_ticks(2);
  constexpr double kStiffness = 20.0;  // [N/m]: 0.49 N at 24.1 mm, below the 0.88 N clamp
  Vector3 f = Vector3::Zero();
  for (int i = 0; i < 100; ++i) {  // 0.02 N per tick under the rate limit: there in 25 ticks
    const MasterSample s = dev->latest(clock_.now_ns());
    ASSERT_EQ(s.status, MasterStatus::kOk);
    f = -kStiffness * s.position();
    dev->set_force(f);
    run_ticks(1);
  }
  const auto out = sb::last_force();
  EXPECT_NEAR(out[0], -kStiffness * 0.012, 1e-12);
  EXPECT_NEAR(out[1], kStiffness * 0.020, 1e-12);
  EXPECT_NEAR(out[2], -kStiffness * 0.006, 1e-12);
  EXPECT_NEAR(out[0], f.x(), 1e-12);
  dev->stop();
}

TEST_F(OpenHapticsTest, SchedulerErrorsAreFatalForceErrorsOnlyCutTheForce) {
  config_.openhaptics.force_enabled = true;
  sb::raise_at_tick(3, HD_WARM_MOTORS, 0);
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  dev->open();
  dev->start();
  for (int i = 0; i < 3; ++i) {
    dev->set_force(Vector3(0.01, 0.0, 0.0));
    run_ticks(1);
  }
  EXPECT_GT(sb::last_force()[0], 0.0);
  run_ticks(1);  // tick 3: warm motors
  MasterSample s = dev->latest(clock_.now_ns());
  EXPECT_EQ(s.status, MasterStatus::kOk);  // samples stay valid
  EXPECT_TRUE(s.force_fault);
  EXPECT_NE(std::string(s.error.view()).find("Warm motors"), std::string::npos) << s.error.view();
  for (int i = 0; i < 5; ++i) {
    dev->set_force(Vector3(0.01, 0.0, 0.0));
    run_ticks(1);
    const auto f = sb::last_force();
    EXPECT_EQ(std::hypot(f[0], f[1], f[2]), 0.0) << i;  // latched: zero until re-enabled
  }
  EXPECT_EQ(sb::scheduled_callbacks(), 1U);  // still running
  EXPECT_EQ(dev->latest(clock_.now_ns()).status, MasterStatus::kOk);
  // The explicit re-enable (teleopctl force-reset): force rises again from zero.
  EXPECT_TRUE(dev->clear_force_fault());
  dev->set_force(Vector3(0.01, 0.0, 0.0));
  run_ticks(1);
  EXPECT_NEAR(sb::last_force()[0], 0.01, 1e-12);
  EXPECT_FALSE(dev->latest(clock_.now_ns()).force_fault);
  EXPECT_FALSE(dev->clear_force_fault());  // nothing left to clear
  // A scheduler error under a force error on the same tick: fatal wins.
  sb::raise_at_tick(10, HD_EXCEEDED_MAX_VELOCITY, 0);
  sb::raise_at_tick(10, HD_SCHEDULER_FULL, 0);
  run_ticks(3);
  s = dev->latest(clock_.now_ns());
  EXPECT_EQ(s.status, MasterStatus::kError);
  EXPECT_NE(std::string(s.error.view()).find("Scheduler full"), std::string::npos)
      << s.error.view();
  EXPECT_EQ(sb::scheduled_callbacks(), 0U);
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

TEST_F(OpenHapticsTest, ForceOutputOnlyWhenConfiguredClampedRateLimitedAndNeverStale) {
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
  // Default clamp: the continuous rating (0.88 N), reached at 20 N/s (0.02 N per 1 ms tick).
  double last = 0.0;
  for (int i = 0; i < 60; ++i) {
    dev->set_force(Vector3(0.0, 6.0, 8.0));  // 10 N
    run_ticks(1);
    const auto f = sb::last_force();
    const double n = std::hypot(f[0], f[1], f[2]);
    EXPECT_LE(n - last, 0.02 + 1e-12) << i;
    EXPECT_NEAR(f[2] / f[1], 8.0 / 6.0, 1e-9);
    last = n;
  }
  EXPECT_NEAR(last, 0.88, 1e-12);
  EXPECT_EQ(sb::force_writes(), 60U);
  // No new command for longer than force_stale_ms (10 ms): zero at once. The last command was
  // given 1 ms before the last tick; 9 more ticks make it 10 ms old (still valid), one more 11.
  run_ticks(9);
  EXPECT_GT(std::hypot(sb::last_force()[0], sb::last_force()[1], sb::last_force()[2]), 0.0);
  run_ticks(1);
  const auto f = sb::last_force();
  EXPECT_EQ(std::hypot(f[0], f[1], f[2]), 0.0);
}

TEST_F(OpenHapticsTest, AClampAboveTheDevicesPeakIsRefused) {
  config_.openhaptics.force_enabled = true;
  config_.openhaptics.max_force_n = 5.0;
  auto dev = teleop::hal::make_openhaptics_master(config_, clock_);
  const std::string m = open_error(*dev);
  EXPECT_NE(m.find("max_force_n"), std::string::npos) << m;
  EXPECT_NE(m.find("peak"), std::string::npos) << m;
  EXPECT_FALSE(sb::device_open());
  config_.openhaptics.max_force_n = 2.0;  // between the continuous rating and the peak
  auto dev2 = teleop::hal::make_openhaptics_master(config_, clock_);
  dev2->open();
  dev2->start();
  for (int i = 0; i < 150; ++i) {
    dev2->set_force(Vector3(3.0, 0.0, 0.0));
    run_ticks(1);
  }
  EXPECT_NEAR(sb::last_force()[0], 2.0, 1e-12);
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
