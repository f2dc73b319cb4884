// Service steps (start-up, fault reset, shutdown): their bounds, the watchdog kept fed while a step
// runs within its bound (and not after), what systemd is told, the loop thread's scheduling, and
// the steps TeleopApp reports.
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <string>
#include <vector>

#include "../app_rig.hpp"
#include "notify_socket.hpp"
#include "teleop/daemon/loop/rt_setup.hpp"
#include "teleop/daemon/services/service_phase.hpp"
#include "teleop/daemon/services/service_supervision.hpp"
#include "teleop/daemon/services/systemd_watchdog.hpp"

namespace teleop::daemon {
namespace {

constexpr hal::TimeNs kMs = 1'000'000;

class WatchdogEnv {
 public:
  explicit WatchdogEnv(const char* usec) {
    ::setenv("WATCHDOG_USEC", usec, 1);
    ::setenv("WATCHDOG_PID", std::to_string(::getpid()).c_str(), 1);
  }
  ~WatchdogEnv() {
    ::unsetenv("WATCHDOG_USEC");
    ::unsetenv("WATCHDOG_PID");
  }
  WatchdogEnv(const WatchdogEnv&) = delete;
  WatchdogEnv& operator=(const WatchdogEnv&) = delete;
};

TEST(ServiceSteps, BoundsComeFromTheConfiguredTimeouts) {
  const DaemonConfig cfg = test::default_config();
  ASSERT_EQ(cfg.can.system.enable_timeout_ms, 500);
  ASSERT_EQ(cfg.can.system.sdo_timeout_ms, 500);
  ASSERT_EQ(cfg.can.system.drives.size(), 6U);
  EXPECT_EQ(step_bound_ms(cfg, ServiceStep::kQuickStop), 1000);
  EXPECT_EQ(step_bound_ms(cfg, ServiceStep::kDisable), 1000);
  EXPECT_EQ(step_bound_ms(cfg, ServiceStep::kMasterStop), 500);
  EXPECT_EQ(step_bound_ms(cfg, ServiceStep::kExit), 1000);
  EXPECT_EQ(step_bound_ms(cfg, ServiceStep::kStartUp), 0);  // TimeoutStartSec= bounds it
  // fault reset wait + 4 enable transitions (5 x 500) + 6 drives x 2 SDOs x 500 + 500
  EXPECT_EQ(step_bound_ms(cfg, ServiceStep::kFaultReset), 9000);
  EXPECT_EQ(shutdown_bound_ms(cfg), 3500);
  EXPECT_EQ(remaining_shutdown_bound_ms(cfg, ServiceStep::kDisable), 2500);
  EXPECT_EQ(remaining_shutdown_bound_ms(cfg, ServiceStep::kExit), 1000);
  DaemonConfig slow = cfg;
  slow.can.system.enable_timeout_ms = 3000;
  EXPECT_EQ(shutdown_bound_ms(slow), 8500);  // tests/systemd/teleopd-uml-vcan.yaml
}

TEST(ServiceSteps, WatchdogIsFedDuringAStepOnlyWithinItsBound) {
  const teleop::test::NotifySocket sock;
  const WatchdogEnv env("2000000");  // WatchdogSec=2s
  const SystemdNotifier n;
  hal::SimClock clock(1'000'000'000);
  ServiceProgress progress(clock);
  std::atomic<std::uint64_t> cycles{0};
  WatchdogSupervisor sup(n, cycles, [] { return std::string("following"); });
  sup.set_service_progress(&progress);
  sup.check_once();  // first look
  EXPECT_EQ(sock.receive(100), "STATUS=following");
  cycles.fetch_add(100);
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "WATCHDOG=1");
  // The stop: the cycle counter stands still from here on.
  progress.begin(ServiceStep::kDisable, 1000, "stopping: waiting for 6 drives to disable");
  clock.advance_ns(400 * kMs);
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "WATCHDOG=1");
  EXPECT_EQ(sock.receive(100), "STATUS=stopping: waiting for 6 drives to disable");
  clock.advance_ns(500 * kMs);  // 0.9 s into a 1.0 s bound
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "WATCHDOG=1");
  clock.advance_ns(200 * kMs);  // 1.1 s: the step outlived its bound, hung: no more pets
  sup.check_once();
  sup.check_once();
  EXPECT_EQ(sock.receive(50), std::nullopt);
  progress.begin(ServiceStep::kMasterStop, 500, "stopping: the master");  // a new step: progress
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "WATCHDOG=1");
  EXPECT_EQ(sock.receive(100), "STATUS=stopping: the master");
  progress.end();  // between steps nothing counts but the cycle
  sup.check_once();
  EXPECT_EQ(sock.receive(100), "STATUS=following");
  EXPECT_EQ(sock.receive(50), std::nullopt);
  const WatchdogStats st = sup.stats();
  EXPECT_EQ(st.pets, 4U);
  EXPECT_EQ(st.service_pets, 3U);
  EXPECT_EQ(st.shutdown_pets, 3U);
  EXPECT_EQ(st.stalls, 3U);
}

TEST(ServiceSteps, ABoundOfZeroNeverFeedsTheWatchdog) {
  hal::SimClock clock(1'000'000'000);
  ServiceProgress progress(clock);
  progress.begin(ServiceStep::kStartUp, 0, "starting");
  EXPECT_FALSE(progress.within_bound());
  EXPECT_EQ(progress.text(), "starting");
  progress.begin(ServiceStep::kQuickStop, 10, "q");
  EXPECT_TRUE(progress.within_bound());
  clock.advance_ns(10 * kMs);
  EXPECT_FALSE(progress.within_bound());
  EXPECT_EQ(progress.steps_begun(), 2U);
}

TEST(ServiceSupervision, TellsSystemdThatItStopsAndWhatEachStepWaitsFor) {
  const teleop::test::NotifySocket sock;
  const SystemdNotifier n;
  const DaemonConfig cfg = test::default_config();
  hal::SimClock clock(1'000'000'000);
  ServiceProgress progress(clock);
  ServiceSupervision sv(cfg, n, progress);
  sv.begin_stop("signal received");
  EXPECT_EQ(sock.receive(100),
            "STOPPING=1\nSTATUS=stopping: signal received\nEXTEND_TIMEOUT_USEC=3500000");
  sv.begin_step(ServiceStep::kQuickStop);
  EXPECT_EQ(sock.receive(100),
            "STATUS=stopping: waiting for 6 drives to reach quick stop (at most 1.0 s)\n"
            "EXTEND_TIMEOUT_USEC=3500000");
  EXPECT_EQ(progress.step(), ServiceStep::kQuickStop);
  EXPECT_TRUE(progress.within_bound());
  sv.begin_step(ServiceStep::kDisable);
  EXPECT_EQ(sock.receive(100),
            "STATUS=stopping: waiting for 6 drives to disable (at most 1.0 s)\n"
            "EXTEND_TIMEOUT_USEC=2500000");
  sv.begin_step(ServiceStep::kFaultReset);  // not a shutdown step: no timeout extension
  EXPECT_EQ(sock.receive(100),
            "STATUS=fault reset: waiting for 6 drives to reset and re-enable (at most 9.0 s)");
  sv.end_steps();
  EXPECT_EQ(progress.step(), ServiceStep::kNone);
  EXPECT_EQ(sv.scheduling_changes(), 0);  // use_realtime() was not called
}

int current_policy(int& priority) {
  int policy = -1;
  sched_param param{};
  EXPECT_EQ(pthread_getschedparam(pthread_self(), &policy, &param), 0);
  priority = param.sched_priority;
  return policy;
}

TEST(ServiceSupervision, StepsRunAtNormalPriorityAndTheCycleGetsSchedFifoBack) {
  if (use_fifo_scheduling(1) != 0) {
    GTEST_SKIP() << "SCHED_FIFO not permitted here (needs CAP_SYS_NICE or RLIMIT_RTPRIO)";
  }
  const DaemonConfig cfg = test::default_config();
  ASSERT_EQ(use_fifo_scheduling(cfg.loop.priority), 0);  // as apply_realtime leaves the loop
  const SystemdNotifier n;
  hal::SimClock clock;
  ServiceProgress progress(clock);
  ServiceSupervision sv(cfg, n, progress);
  sv.use_realtime();
  int prio = -1;
  sv.begin_step(ServiceStep::kStartUp);
  EXPECT_EQ(current_policy(prio), SCHED_OTHER);
  EXPECT_TRUE(sv.in_normal_scheduling());
  sv.end_steps();
  EXPECT_EQ(current_policy(prio), SCHED_FIFO);
  EXPECT_EQ(prio, cfg.loop.priority);
  sv.begin_step(ServiceStep::kQuickStop);
  sv.begin_step(ServiceStep::kDisable);  // one drop for the whole sequence
  EXPECT_EQ(current_policy(prio), SCHED_OTHER);
  EXPECT_EQ(sv.scheduling_changes(), 3);
  EXPECT_EQ(use_normal_scheduling(), 0);
}

/// Records what TeleopApp reports.
class RecordingListener final : public ServiceListener {
 public:
  void begin_step(ServiceStep step) noexcept override { seen.push_back(to_string(step)); }
  void end_steps() noexcept override { seen.emplace_back("end"); }
  std::vector<std::string> seen;
};

TEST(TeleopAppServiceSteps, FaultResetAndShutdownReportEachStep) {
  DaemonConfig cfg = test::default_config();
  cfg.master.hal.mock.buttons = {{0.5, 1}};
  cfg.master.hal.mock.faults = {{hal::MockFaultKind::kNan, 1.0, 0.01, {}, ""}};
  test::AppRig rig(cfg);
  RecordingListener listener;
  rig.app().set_service_listener(&listener);
  rig.start();
  rig.run(1.3);
  ASSERT_EQ(rig.app().state(), DaemonState::kFault);
  EXPECT_TRUE(listener.seen.empty());
  ASSERT_TRUE(rig.app().commands().submit(ControlCommand{1, CommandType::kFaultReset, 0.0}));
  rig.run(0.5);
  ASSERT_EQ(rig.app().counters().fault_resets, 1U);
  EXPECT_EQ(listener.seen, (std::vector<std::string>{"fault reset", "end"}));
  rig.app().shutdown();
  EXPECT_EQ(rig.app().state(), DaemonState::kStopped);
  EXPECT_EQ(listener.seen, (std::vector<std::string>{"fault reset", "end", "quick stop", "disable",
                                                     "master stop"}));
}

}  // namespace
}  // namespace teleop::daemon
