// Force recording of the generated backends (GeneratedMaster: mock and replay): the history of the
// forces set_force() stored (clamped, stamped with the clock), preallocated so recording does not
// allocate, the count of non-finite commands and of commands past the capacity.
#include <gtest/gtest.h>
#include <unistd.h>

#include <alloc_counter.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/mock_master.hpp"
#include "teleop/hal/master/replay_master.hpp"

namespace {

using teleop::Vector3;
using teleop::hal::MasterConfig;
using teleop::hal::MasterError;
using teleop::hal::MasterForce;
using teleop::hal::MockMaster;
using teleop::hal::ProducerDrive;
using teleop::hal::ReplayMaster;
using teleop::hal::SimClock;
using teleop::hal::TimeNs;

constexpr TimeNs kT0 = 1'000'000'000;
constexpr TimeNs kMs = 1'000'000;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

MasterConfig stepped_mock() {
  MasterConfig c;
  c.mock.drive = ProducerDrive::kStepped;
  return c;
}

Vector3 as_vector(const MasterForce& f) {
  return {f.newton[0], f.newton[1], f.newton[2]};
}

TEST(ForceRecord, NothingIsRecordedByDefaultButNonFiniteCommandsAreCounted) {
  SimClock clock(kT0);
  MockMaster mock(stepped_mock(), clock);
  mock.open();
  mock.start();
  mock.set_force(Vector3(0.1, 0.0, 0.0));
  mock.set_force(Vector3(kNan, 0.0, 0.0));
  mock.set_force(Vector3(0.0, std::numeric_limits<double>::infinity(), 0.0));
  EXPECT_TRUE(mock.forces().empty());
  EXPECT_EQ(mock.forces_not_recorded(), 0U);
  EXPECT_EQ(mock.non_finite_forces(), 2U);
  EXPECT_EQ(mock.commanded_force().norm(), 0.0);  // the channel zeroed the last one
}

TEST(ForceRecord, KeepsTheStoredForcesWithTheClocksTimeUpToTheCapacity) {
  SimClock clock(kT0);
  MockMaster mock(stepped_mock(), clock);
  mock.open();
  mock.record_forces(5);
  mock.start();
  const std::vector<Vector3> commands = {
      Vector3(0.1, -0.2, 0.3),
      Vector3(3.0, 4.0, 0.0),   // 5 N: clamped to the mock's 3.3 N, direction kept
      Vector3(kNan, 0.0, 0.0),  // zero
      Vector3(0.0, 0.0, -0.5),
      Vector3(0.0, 0.88, 0.0),
      Vector3(1.0, 0.0, 0.0),     // past the capacity
      Vector3(kNan, kNan, kNan),  // past the capacity, still counted as non-finite
  };
  for (std::size_t i = 0; i < commands.size(); ++i) {
    clock.set_ns(kT0 + static_cast<TimeNs>(i) * kMs);
    mock.step_to(clock.now_ns());
    mock.set_force(commands[i]);
  }
  const std::vector<MasterForce>& f = mock.forces();
  ASSERT_EQ(f.size(), 5U);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_EQ(f[i].stamp_ns, kT0 + static_cast<TimeNs>(i) * kMs) << i;
  }
  EXPECT_LT((as_vector(f[0]) - commands[0]).norm(), 1e-15);
  EXPECT_NEAR(as_vector(f[1]).norm(), 3.3, 1e-12);
  EXPECT_NEAR(as_vector(f[1]).normalized().dot(Vector3(0.6, 0.8, 0.0)), 1.0, 1e-12);
  EXPECT_EQ(as_vector(f[2]).norm(), 0.0);
  EXPECT_LT((as_vector(f[3]) - commands[3]).norm(), 1e-15);
  EXPECT_LT((as_vector(f[4]) - commands[4]).norm(), 1e-15);
  EXPECT_EQ(mock.forces_not_recorded(), 2U);
  EXPECT_EQ(mock.non_finite_forces(), 2U);
  EXPECT_EQ(mock.commanded_force().norm(), 0.0);  // the device has the last: NaN -> zero
}

TEST(ForceRecord, RecordingDoesNotAllocate) {
  SimClock clock(kT0);
  MockMaster mock(stepped_mock(), clock);
  mock.open();
  mock.record_forces(2000);
  mock.start();
  teleop::test::AllocationScope scope;
  for (int i = 0; i < 3000; ++i) {  // 2000 kept, 1000 past the capacity
    clock.set_ns(kT0 + i * kMs);
    mock.step_to(clock.now_ns());
    mock.set_force(Vector3(0.001 * (i % 100), 0.0, i % 7 == 0 ? kNan : 0.0));
  }
  EXPECT_EQ(scope.allocations(), 0U);
  EXPECT_EQ(mock.forces().size(), 2000U);
  EXPECT_EQ(mock.forces_not_recorded(), 1000U);
  EXPECT_EQ(mock.non_finite_forces(), 429U);  // i = 0, 7, ..., 2996
}

TEST(ForceRecord, IsSetUpBeforeStartAndStartsAfreshEachTime) {
  SimClock clock(kT0);
  MockMaster mock(stepped_mock(), clock);
  mock.open();
  mock.record_forces(3);
  mock.start();
  EXPECT_THROW(mock.record_forces(10), MasterError);
  mock.set_force(Vector3(0.2, 0.0, 0.0));
  mock.set_force(Vector3(0.3, 0.0, 0.0));
  mock.set_force(Vector3(0.4, 0.0, 0.0));
  mock.set_force(Vector3(0.5, 0.0, 0.0));
  ASSERT_EQ(mock.forces().size(), 3U);
  EXPECT_EQ(mock.forces_not_recorded(), 1U);
  mock.stop();
  mock.record_forces(1);  // clears the history and its overflow count
  EXPECT_TRUE(mock.forces().empty());
  EXPECT_EQ(mock.forces_not_recorded(), 0U);
  mock.start();
  mock.set_force(Vector3(0.0, 0.1, 0.0));
  ASSERT_EQ(mock.forces().size(), 1U);
  EXPECT_DOUBLE_EQ(mock.forces()[0].newton[1], 0.1);
  mock.stop();
  mock.record_forces(0);  // off again
  mock.start();
  mock.set_force(Vector3(0.0, 0.2, 0.0));
  EXPECT_TRUE(mock.forces().empty());
  EXPECT_EQ(mock.forces_not_recorded(), 0U);
}

TEST(ForceRecord, TheReplayBackendRecordsToo) {
  std::vector<teleop::hal::ReplayRow> rows(3);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    rows[i].t_ns = static_cast<TimeNs>(i) * kMs;
    rows[i].position_m = Vector3(0.0, -0.05, 0.0);
  }
  std::ostringstream csv;
  teleop::hal::write_replay_csv(csv, rows);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("teleop_force_record_" + std::to_string(::getpid()) + ".csv"))
                               .string();
  std::ofstream(path) << csv.str();
  MasterConfig c;
  c.backend = teleop::hal::MasterBackend::kReplay;
  c.replay.path = path;
  c.replay.drive = ProducerDrive::kStepped;
  SimClock clock(kT0);
  ReplayMaster replay(c, clock);
  replay.open();
  std::filesystem::remove(path);
  replay.record_forces(4);
  replay.start();
  clock.set_ns(kT0 + 2 * kMs);
  replay.set_force(Vector3(0.0, 0.0, 10.0));  // clamped to the replay device's peak force
  replay.set_force(Vector3(kNan, 0.0, 0.0));
  ASSERT_EQ(replay.forces().size(), 2U);
  EXPECT_EQ(replay.forces()[0].stamp_ns, kT0 + 2 * kMs);
  EXPECT_NEAR(as_vector(replay.forces()[0]).norm(), replay.info().max_force_n, 1e-12);
  EXPECT_EQ(as_vector(replay.forces()[1]).norm(), 0.0);
  EXPECT_EQ(replay.non_finite_forces(), 1U);
}

}  // namespace
