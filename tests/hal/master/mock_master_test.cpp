// Mock master: lifecycle, the three drives, staleness, allocation-free reads, force clamp,
// validation messages and the factory.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>
#include <thread>

#include "alloc_counter.hpp"
#include "mock_helpers.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/master_factory.hpp"

namespace {

using teleop::Vector3;
using teleop::hal::MasterConfig;
using teleop::hal::MasterError;
using teleop::hal::MasterSample;
using teleop::hal::MasterStatus;
using teleop::hal::MockFault;
using teleop::hal::MockFaultKind;
using teleop::hal::MockMaster;
using teleop::hal::MonotonicClock;
using teleop::hal::ProducerDrive;
using teleop::hal::SimClock;
using teleop::hal::TimeNs;

constexpr TimeNs kMs = 1'000'000;

TEST(MockMaster, NotStartedBeforeStartAndSequenceCountsSamples) {
  SimClock clock;
  MasterConfig c;
  c.mock.drive = ProducerDrive::kStepped;
  MockMaster mock(c, clock);
  EXPECT_THROW(mock.start(), MasterError);  // before open()
  mock.open();
  EXPECT_EQ(mock.latest(0).status, MasterStatus::kNotStarted);
  mock.start();
  EXPECT_EQ(mock.latest(0).sequence, 1U);
  clock.set_ns(10 * kMs);
  mock.step_to(clock.now_ns());
  const MasterSample s = mock.latest(clock.now_ns());
  EXPECT_EQ(s.sequence, 11U);  // one per millisecond at 1 kHz
  EXPECT_EQ(s.timestamp_ns, 10 * kMs);
  EXPECT_EQ(s.status, MasterStatus::kOk);
  EXPECT_EQ(mock.info().model, "mock (Phantom Omni model)");
  mock.stop();
  mock.stop();  // twice is fine
  mock.close();
}

TEST(MockMaster, SteppedDriveProducesOnlyWhenPolled) {
  // Stepped (the HIL configuration: no producer thread on a one-CPU guest): the loop's poll()
  // produces every sample due; a thread-driven or SimClock-driven device ignores poll().
  SimClock clock;
  MasterConfig c;
  c.rate_hz = 500.0;
  c.mock.drive = ProducerDrive::kStepped;
  MockMaster mock(c, clock);
  mock.open();
  mock.start();
  ASSERT_EQ(mock.latest(0).sequence, 1U);
  clock.set_ns(7 * kMs);
  EXPECT_EQ(mock.latest(clock.now_ns()).sequence, 1U) << "nothing produces without poll()";
  teleop::hal::MasterDevice& device = mock;
  device.poll(clock.now_ns());
  const MasterSample s = mock.latest(clock.now_ns());
  EXPECT_EQ(s.sequence, 4U);  // t = 0, 2, 4, 6 ms at 500 Hz
  EXPECT_EQ(s.timestamp_ns, 6 * kMs);
  device.poll(clock.now_ns());
  EXPECT_EQ(mock.latest(clock.now_ns()).sequence, 4U) << "polling again produces nothing new";

  MasterConfig sim_cfg;
  sim_cfg.mock.drive = ProducerDrive::kSimClock;
  SimClock sim_clock;
  MockMaster hooked(sim_cfg, sim_clock);
  hooked.open();
  hooked.start();
  sim_clock.set_ns(3 * kMs);  // set_ns does not run the advance hooks
  hooked.poll(sim_clock.now_ns());
  EXPECT_EQ(hooked.latest(sim_clock.now_ns()).sequence, 1U) << "poll() is for stepped devices only";
  hooked.stop();
  mock.stop();
}

TEST(MockMaster, SimClockDriveStepsFromTheClock) {
  SimClock clock(5 * kMs);
  MasterConfig c;
  c.rate_hz = 500.0;
  auto dev = teleop::hal::make_master_device(c, clock);
  auto* mock = dynamic_cast<MockMaster*>(dev.get());
  ASSERT_NE(mock, nullptr);
  EXPECT_EQ(mock->drive(), ProducerDrive::kSimClock);  // auto + SimClock
  dev->open();
  dev->start();
  for (int i = 0; i < 100; ++i) {
    clock.advance_ns(kMs);
  }
  const MasterSample s = dev->latest(clock.now_ns());
  EXPECT_EQ(s.sequence, 51U);  // 100 ms at 500 Hz plus the first sample
  EXPECT_EQ(s.timestamp_ns, 105 * kMs);
  dev->stop();
  clock.advance_ns(10 * kMs);  // hook removed: nothing more produced
  EXPECT_EQ(dev->latest(clock.now_ns()).sequence, 51U);
}

TEST(MockMaster, SimClockDriveNeedsASimClock) {
  MonotonicClock clock;
  MasterConfig c;
  c.mock.drive = ProducerDrive::kSimClock;
  try {
    MockMaster mock(c, clock);
    FAIL() << "expected MasterError";
  } catch (const MasterError& e) {
    EXPECT_NE(std::string(e.what()).find("sim_clock"), std::string::npos) << e.what();
  }
}

TEST(MockMaster, StaleWithinAgePlusOneMillisecondStepped) {
  SimClock clock;
  MasterConfig c;
  c.stale_age_ms = 5.0;
  c.mock.drive = ProducerDrive::kStepped;
  c.mock.faults = {MockFault{MockFaultKind::kStopProducing, 0.5, 0.0, Vector3::Zero(), ""}};
  MockMaster mock(c, clock);
  mock.open();
  mock.start();
  TimeNs first_stale = -1;
  TimeNs last_ts = 0;
  for (TimeNs t = 0; t <= 600 * kMs; t += kMs / 10) {  // reader polls every 0.1 ms
    clock.set_ns(t);
    mock.step_to(t);
    const MasterSample s = mock.latest(t);
    if (s.status == MasterStatus::kStale && first_stale < 0) {
      first_stale = t;
      last_ts = s.timestamp_ns;
    }
  }
  ASSERT_GT(first_stale, 0);
  EXPECT_EQ(last_ts, 499 * kMs);  // the last sample before the stop
  EXPECT_GT(first_stale - last_ts, 5 * kMs);
  EXPECT_LE(first_stale - last_ts, 6 * kMs);  // within age + 1 ms
}

TEST(MockMaster, ThreadDriveProducesAtRateAndReportsStaleAfterStop) {
  MonotonicClock clock;
  MasterConfig c;
  c.stale_age_ms = 5.0;
  c.mock.drive = ProducerDrive::kThread;
  c.mock.faults = {MockFault{MockFaultKind::kStopProducing, 0.2, 0.0, Vector3::Zero(), ""}};
  MockMaster mock(c, clock);
  mock.open();
  mock.start();
  std::uint64_t last_seq = 0;
  int stale_seen = 0;
  const TimeNs end = clock.now_ns() + 400 * kMs;
  while (clock.now_ns() < end) {
    const TimeNs now = clock.now_ns();
    const MasterSample s = mock.latest(now);
    ASSERT_GE(s.sequence, last_seq);
    last_seq = s.sequence;
    if (s.status != MasterStatus::kNotStarted) {
      // Exact semantics, independent of scheduling noise: stale iff older than the age.
      ASSERT_EQ(s.status == MasterStatus::kStale, now - s.timestamp_ns > 5 * kMs);
      stale_seen += s.status == MasterStatus::kStale ? 1 : 0;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  mock.stop();
  EXPECT_EQ(last_seq, 200U);  // 0.2 s at 1 kHz, samples t = 0 .. 199 ms
  EXPECT_GT(stale_seen, 0);
}

TEST(MockMaster, LatestAndProducerAreAllocationFree) {
  SimClock clock;
  MasterConfig c;
  c.mock.scenario = teleop::hal::MockScenario::kFigureEight;
  c.mock.drive = ProducerDrive::kStepped;
  c.mock.tremor.components = {{9.0, 100.0, 0.0, Vector3(0, 1, 0)}};
  c.mock.tremor.noise_rms_um = 10.0;
  c.mock.buttons = {{0.1, 1}, {0.2, 0}};
  MockMaster mock(c, clock);
  mock.open();
  mock.start();
  const teleop::test::AllocationScope scope;
  double sink = 0.0;
  for (int i = 1; i <= 1000; ++i) {
    clock.set_ns(i * kMs);
    mock.step_to(clock.now_ns());
    sink += mock.latest(clock.now_ns()).position_m[0];
    mock.set_force(Vector3(0.1, 0.0, 0.0));
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(MockMaster, ThreadProducerAllocatesNothingWhileRunning) {
  MonotonicClock clock;
  MasterConfig c;
  c.mock.scenario = teleop::hal::MockScenario::kCircle;
  c.mock.drive = ProducerDrive::kThread;
  c.mock.tremor.noise_rms_um = 10.0;
  MockMaster mock(c, clock);
  mock.open();
  mock.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const teleop::test::AllocationScope scope;
  const std::uint64_t before = mock.produced();
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const std::uint64_t after = mock.produced();
  EXPECT_EQ(scope.allocations(), 0U);  // counts every thread: the producer allocated nothing
  mock.stop();
  EXPECT_GT(after, before + 10);
}

TEST(MockMaster, ButtonSchedule) {
  MasterConfig c;
  c.mock.buttons = {{0.3, 0}, {0.1, 1}, {0.5, 3}};  // unsorted on purpose
  const auto samples = teleop::test::run_stepped(c, 0.6);
  EXPECT_EQ(samples[99].buttons, 0U);
  EXPECT_EQ(samples[100].buttons, 1U);  // clutch pressed at 0.1 s
  EXPECT_EQ(samples[299].buttons, 1U);
  EXPECT_EQ(samples[300].buttons, 0U);  // released at 0.3 s
  EXPECT_EQ(samples[500].buttons, 3U);
}

TEST(MockMaster, ForceIsClampedToTheMaximumKeepingDirection) {
  SimClock clock;
  MasterConfig c;
  c.mock.drive = ProducerDrive::kStepped;
  MockMaster mock(c, clock);
  mock.open();
  mock.set_force(Vector3(3.0, 4.0, 0.0));  // 5 N > 3.3 N
  EXPECT_NEAR(mock.commanded_force().norm(), 3.3, 1e-12);
  EXPECT_NEAR(mock.commanded_force().x() / mock.commanded_force().y(), 0.75, 1e-12);
  mock.set_force(Vector3(0.1, 0.2, 0.3));
  EXPECT_LT((mock.commanded_force() - Vector3(0.1, 0.2, 0.3)).norm(), 1e-15);
  mock.set_force(Vector3(std::nan(""), 0.0, 0.0));
  EXPECT_EQ(mock.commanded_force().norm(), 0.0);
}

TEST(MockMaster, ValidationMessagesNameTheField) {
  SimClock clock;
  auto message = [&](const MasterConfig& c) -> std::string {
    try {
      MockMaster mock(c, clock);
    } catch (const MasterError& e) {
      return e.what();
    }
    return "";
  };
  MasterConfig c;
  c.rate_hz = 0.0;
  EXPECT_NE(message(c).find("master.rate_hz"), std::string::npos);
  c = MasterConfig{};
  c.mock.scenario = teleop::hal::MockScenario::kCircle;
  c.mock.radius_m = 0.3;  // the Omni reaches 0.2667 m from its shoulder, 0.17 m behind the origin
  EXPECT_NE(message(c).find("outside the Omni's reach"), std::string::npos) << message(c);
  c = MasterConfig{};
  c.mock.tremor.components = {{600.0, 10.0, 0.0, Vector3(1, 0, 0)}};
  EXPECT_NE(message(c).find("tremor.components[0].frequency_hz"), std::string::npos);
  c = MasterConfig{};
  c.mock.faults = {MockFault{MockFaultKind::kNan, -1.0, 0.0, Vector3::Zero(), ""}};
  EXPECT_NE(message(c).find("faults[0].t_s"), std::string::npos);
}

TEST(MasterFactory, OpenHapticsWithoutSdkExplainsHowToGetIt) {
  SimClock clock;
  MasterConfig c;
  c.backend = teleop::hal::MasterBackend::kOpenHaptics;
  if (teleop::hal::openhaptics_backend_available()) {
    GTEST_SKIP() << "this build has the OpenHaptics SDK";
  }
  try {
    (void)teleop::hal::make_master_device(c, clock);
    FAIL() << "expected MasterError";
  } catch (const MasterError& e) {
    EXPECT_NE(std::string(e.what()).find("TELEOP_WITH_OPENHAPTICS"), std::string::npos);
  }
}

TEST(MasterConfigNames, ParseAndPrintRoundTrip) {
  using teleop::hal::parse_mock_scenario;
  for (const char* name : {"hold", "line_x", "circle", "conical_pendulum", "figure_eight"}) {
    const auto sc = parse_mock_scenario(name);
    ASSERT_TRUE(sc.has_value()) << name;
    EXPECT_EQ(teleop::hal::to_string(*sc), name);
  }
  EXPECT_FALSE(parse_mock_scenario("square").has_value());
  EXPECT_EQ(teleop::hal::parse_master_backend("replay"), teleop::hal::MasterBackend::kReplay);
  EXPECT_EQ(teleop::hal::parse_producer_drive("sim_clock"), ProducerDrive::kSimClock);
  EXPECT_EQ(teleop::hal::parse_mock_fault_kind("device_error"), MockFaultKind::kDeviceError);
}

}  // namespace
