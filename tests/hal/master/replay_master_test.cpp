// Replay backend: round trip (mock -> CSV -> replay), recorded timing, looping, the recorder's
// column names, and malformed files with line numbers.
#include "teleop/hal/master/replay_master.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "mock_helpers.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/omni_kinematics.hpp"

namespace {

using teleop::Vector3;
using teleop::hal::MasterConfig;
using teleop::hal::MasterError;
using teleop::hal::MasterSample;
using teleop::hal::MasterStatus;
using teleop::hal::ProducerDrive;
using teleop::hal::ReplayMaster;
using teleop::hal::ReplayRow;
using teleop::hal::ReplayStart;
using teleop::hal::SimClock;
using teleop::hal::TimeNs;

constexpr TimeNs kMs = 1'000'000;

class TempFile {
 public:
  explicit TempFile(const std::string& content) {
    path_ =
        (std::filesystem::temp_directory_path() / ("teleop_replay_" + std::to_string(::getpid()) +
                                                   "_" + std::to_string(counter_++) + ".csv"))
            .string();
    std::ofstream(path_) << content;
  }
  ~TempFile() { std::filesystem::remove(path_); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  TempFile(TempFile&&) = delete;
  TempFile& operator=(TempFile&&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  static inline int counter_ = 0;
  std::string path_;
};

/// Stepped replay of `path`; time 0 at start() unless `start` says otherwise (the timing tests
/// below step from start(); the time origins have their own tests).
MasterConfig replay_config(const std::string& path, bool loop = false,
                           ReplayStart start = ReplayStart::kStart) {
  MasterConfig c;
  c.backend = teleop::hal::MasterBackend::kReplay;
  c.replay.path = path;
  c.replay.loop = loop;
  c.replay.drive = ProducerDrive::kStepped;
  c.replay.start = start;
  return c;
}

std::string open_error(const std::string& content) {
  const TempFile f(content);
  SimClock clock;
  ReplayMaster replay(replay_config(f.path()), clock);
  try {
    replay.open();
  } catch (const MasterError& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayMaster, RoundTripOfAMockRecording) {
  MasterConfig mc;
  mc.mock.scenario = teleop::hal::MockScenario::kCircle;
  mc.mock.frequency_hz = 0.5;
  mc.mock.orientation_wxyz = {std::cos(0.3), std::sin(0.3), 0.0, 0.0};
  mc.mock.tremor.components = {{10.0, 100.0, 0.0, Vector3(0, 1, 0)}};
  mc.mock.buttons = {{0.2, 1}, {0.4, 0}};
  const auto recorded = teleop::test::run_stepped(mc, 0.5);
  std::vector<ReplayRow> rows;
  for (const MasterSample& s : recorded) {
    ReplayRow r;
    r.t_ns = s.timestamp_ns;
    r.position_m = s.position();
    r.orientation = s.orientation();
    r.buttons = s.buttons;
    rows.push_back(r);
  }
  std::ostringstream csv;
  teleop::hal::write_replay_csv(csv, rows);
  const TempFile f(csv.str());

  SimClock clock(7 * kMs);
  ReplayMaster replay(replay_config(f.path()), clock);
  replay.open();
  ASSERT_EQ(replay.rows().size(), recorded.size());
  replay.start();
  const teleop::hal::OmniKinematics model;
  for (std::size_t i = 0; i < recorded.size(); ++i) {
    clock.set_ns(7 * kMs + static_cast<TimeNs>(i) * kMs);
    replay.step_to(clock.now_ns());
    const MasterSample s = replay.latest(clock.now_ns());
    const MasterSample& e = recorded[i];
    ASSERT_EQ(s.status, MasterStatus::kOk);
    ASSERT_EQ(s.sequence, i + 1);
    ASSERT_EQ(s.timestamp_ns, 7 * kMs + static_cast<TimeNs>(i) * kMs);  // recorded timing
    ASSERT_LT((s.position() - e.position()).norm(), 1e-15) << i;        // max_digits10: exact
    ASSERT_LT(s.orientation().angularDistance(e.orientation()), 1e-12);
    ASSERT_EQ(s.buttons, e.buttons) << i;
    for (int j = 0; j < 3; ++j) {
      ASSERT_NEAR(s.joint_angles_rad[static_cast<std::size_t>(j)],
                  e.joint_angles_rad[static_cast<std::size_t>(j)], 1e-9);
      ASSERT_NEAR(s.gimbal_angles_rad[static_cast<std::size_t>(j)],
                  e.gimbal_angles_rad[static_cast<std::size_t>(j)], 1e-9);
    }
    if (i > 0) {  // backward difference of the recorded positions
      const Vector3 v = (e.position() - recorded[i - 1].position()) / 1e-3;
      ASSERT_LT((s.velocity() - v).norm(), 1e-9);
    }
  }
  // After the last row: no new sample, stale after the age.
  clock.set_ns(clock.now_ns() + 10 * kMs);
  replay.step_to(clock.now_ns());
  EXPECT_EQ(replay.latest(clock.now_ns()).status, MasterStatus::kStale);
  EXPECT_EQ(replay.latest(clock.now_ns()).sequence, recorded.size());
}

TEST(ReplayMaster, RecordedTimingWithGapsAndLoop) {
  // Rows 0, 10, 30 ms; loop period = 30 ms + mean interval 15 ms = 45 ms.
  const TempFile f(
      "# a comment\nt_s,x_m,y_m,z_m\n0.000,0.001,0,0\n0.010,0.002,0,0\n"
      "0.030,0.003,0,0\n");
  SimClock clock;
  ReplayMaster replay(replay_config(f.path(), true), clock);
  replay.open();
  EXPECT_EQ(replay.pass_ns(), 45 * kMs);
  replay.start();
  auto at = [&](TimeNs t) {
    clock.set_ns(t);
    replay.step_to(t);
    return replay.latest(t);
  };
  EXPECT_DOUBLE_EQ(at(9 * kMs).position_m[0], 0.001);
  EXPECT_EQ(at(9 * kMs).status, MasterStatus::kStale);  // 9 ms old, 5 ms age
  EXPECT_DOUBLE_EQ(at(10 * kMs).position_m[0], 0.002);
  EXPECT_EQ(at(10 * kMs).timestamp_ns, 10 * kMs);
  EXPECT_DOUBLE_EQ(at(31 * kMs).position_m[0], 0.003);
  EXPECT_EQ(at(31 * kMs).timestamp_ns, 30 * kMs);
  EXPECT_DOUBLE_EQ(at(45 * kMs).position_m[0], 0.001);  // second pass
  EXPECT_EQ(at(45 * kMs).timestamp_ns, 45 * kMs);
  EXPECT_DOUBLE_EQ(at(56 * kMs).position_m[0], 0.002);
  EXPECT_EQ(at(56 * kMs).sequence, 5U);
}

TEST(ReplayMaster, AcceptsTheRecorderColumnsByName) {
  const TempFile f(
      "t_ns,cycle,state,clutch,master_buttons,master_raw_x_m,master_raw_y_m,master_raw_z_m,"
      "slave_cmd_x_m\n"
      "1000000000,0,enabled,1,1,0.01,0.02,0.03,0.5\n"
      "1001000000,1,enabled,1,0,0.011,0.02,0.03,0.5\n");
  SimClock clock;
  ReplayMaster replay(replay_config(f.path()), clock);
  replay.open();
  ASSERT_EQ(replay.rows().size(), 2U);
  EXPECT_EQ(replay.rows()[1].t_ns - replay.rows()[0].t_ns, kMs);
  EXPECT_DOUBLE_EQ(replay.rows()[1].position_m.x(), 0.011);
  EXPECT_EQ(replay.rows()[0].buttons, 1U);
  EXPECT_EQ(replay.rows()[1].buttons, 0U);
}

TEST(ReplayMaster, HeaderlessNativeOrder) {
  const TempFile f("0,0.01,0,0,1,0,0,0,2\n0.001,0.02,0,0,1,0,0,0,0\n");
  SimClock clock;
  ReplayMaster replay(replay_config(f.path()), clock);
  replay.open();
  EXPECT_EQ(replay.rows()[0].buttons, 2U);
}

TEST(ReplayMaster, MalformedFilesNameFileLineAndProblem) {
  const std::string h = "t_s,x_m,y_m,z_m,qw,qx,qy,qz,buttons\n";
  const std::string ok = "0,0,0,0,1,0,0,0,0\n";
  std::string e = open_error(h + ok + "0.001,0,0,0,1,0,0\n");
  EXPECT_NE(e.find("line 3: expected 9 columns, found 7"), std::string::npos) << e;
  e = open_error(h + ok + "0.001,abc,0,0,1,0,0,0,0\n");
  EXPECT_NE(e.find("line 3 column 2 (x_m): 'abc' is not a finite number"), std::string::npos) << e;
  e = open_error(h + ok + "0.001,nan,0,0,1,0,0,0,0\n");
  EXPECT_NE(e.find("line 3"), std::string::npos) << e;
  e = open_error(h + ok + "0,0,0,0,1,0,0,0,0\n");
  EXPECT_NE(e.find("line 3 column 1 (t_s): time 0 s is not after the previous row's 0 s (line 2)"),
            std::string::npos)
      << e;
  e = open_error(h + ok + "0.001,0,0,0,0,0,0,0,0\n");
  EXPECT_NE(e.find("line 3 column 5 (qw..qz): the quaternion has norm 0"), std::string::npos) << e;
  e = open_error(h + ok + "0.001,0,0,0,1,0,0,0,1.5\n");
  EXPECT_NE(e.find("line 3 column 9 (buttons): '1.5' is out of range"), std::string::npos) << e;
  e = open_error("time,a,b\n0,1,2\n");
  EXPECT_NE(e.find("line 1: header has no column 't_s'"), std::string::npos) << e;
  e = open_error("t_s,x_m,y_m,z_m,qw\n0,0,0,0,1\n");
  EXPECT_NE(e.find("only part of the quaternion"), std::string::npos) << e;
  e = open_error("# only a comment\n");
  EXPECT_NE(e.find("no data rows"), std::string::npos) << e;
  e = open_error("0,1,2\n");
  EXPECT_NE(e.find("line 1: no header line and 3 columns"), std::string::npos) << e;
  EXPECT_NE(e.find("replay file '"), std::string::npos) << e;
}

/// The error of open() on `path` ("" when it opened).
std::string open_path_error(const std::string& path) {
  SimClock clock;
  ReplayMaster replay(replay_config(path), clock);
  try {
    replay.open();
  } catch (const MasterError& e) {
    return e.what();
  }
  return "";
}

TEST(ReplayMaster, MissingFile) {
  EXPECT_EQ(open_path_error("/nonexistent/rec.csv"),
            "replay file '/nonexistent/rec.csv': file not found");
}

// Each bad file is refused with the file, line, column and what is allowed.
void expect_refused(const std::string& content, const std::string& expected) {
  const std::string e = open_error(content);
  EXPECT_NE(e.find(expected), std::string::npos)
      << "expected '" << expected << "', got '" << e << "'";
}

// Times out of range used to overflow TimeNs (UBSan in open()) and so let time run backwards.
TEST(ReplayMaster, TimesMustBeInRangeAndStrictlyIncreasing) {
  const std::string h = "t_s,x_m,y_m,z_m\n";
  expect_refused(h + "1e300,0,0,0\n0.001,0,0,0\n",
                 "line 2 column 1 (t_s): '1e300' is out of range; allowed: 0..100000000 [s]");
  expect_refused(h + "-1e10,0,0,0\n0.001,0,0,0\n",
                 "line 2 column 1 (t_s): '-1e10' is out of range; allowed: 0..100000000 [s]");
  expect_refused(h + "-0.5,0,0,0\n", "line 2 column 1 (t_s): '-0.5' is out of range");
  expect_refused("t_ns,x_m,y_m,z_m\n1e30,0,0,0\n",
                 "line 2 column 1 (t_ns): '1e30' is out of range; allowed: 0..1e+17 [ns]");
  expect_refused(h + "0.002,0,0,0\n0.001,0,0,0\n",
                 "line 3 column 1 (t_s): time 0.001 s is not after the previous row's 0.002 s "
                 "(line 2); allowed: strictly increasing times");
  expect_refused(h + "0.002,0,0,0\n0.002,0,0,0\n", "line 3 column 1 (t_s): time 0.002 s is not");
  expect_refused(h + "0,0,0,0\n90000,0,0,0\n",
                 "line 3 column 1 (t_s): the recording spans 90000 s from its first row (line "
                 "2); allowed: at most 86400 s (24 h)");
}

TEST(ReplayMaster, ValuesMustBeWithinTheirBounds) {
  const std::string h = "t_s,x_m,y_m,z_m,qw,qx,qy,qz,buttons\n";
  const std::string ok = "0,0,0,0,1,0,0,0,0\n";
  expect_refused(h + ok + "0.001,5,0,0,1,0,0,0,0\n",
                 "line 3 column 2 (x_m): '5' is out of range; allowed: -2..2 [m]");
  expect_refused(h + ok + "0.001,0,0,-1e300,1,0,0,0,0\n",
                 "line 3 column 4 (z_m): '-1e300' is out of range; allowed: -2..2 [m]");
  expect_refused(h + ok + "0.001,0,0,0,1e200,1e200,0,0,0\n",
                 "line 3 column 5 (qw): '1e200' is out of range; allowed: -1.5..1.5");
  expect_refused(h + ok + "0.001,0,0,0,0.1,0,0,0,0\n",
                 "line 3 column 5 (qw..qz): the quaternion has norm 0.1; allowed: 0.5..1.5 "
                 "(normalised on reading)");
  expect_refused(h + ok + "0.001,0,0,0,1,0,0,0,256\n",
                 "line 3 column 9 (buttons): '256' is out of range; allowed: an integer bitmask "
                 "0..255");
  expect_refused(h + ok + "0.001,0,0,0,1,0,0,0,-1\n", "line 3 column 9 (buttons): '-1'");
  expect_refused(h + ok + "0.001,0,0,0,1,0,0,0,1.5\n", "line 3 column 9 (buttons): '1.5'");
  expect_refused(h + ok + "0.001,inf,0,0,1,0,0,0,0\n",
                 "line 3 column 2 (x_m): 'inf' is not a finite number");
}

TEST(ReplayMaster, LinesAndColumnsAreBounded) {
  std::string wide = "t_s,x_m,y_m,z_m";
  for (int i = 0; i < 300; ++i) {
    wide += ",c" + std::to_string(i);
  }
  expect_refused(wide + "\n", "line 1: 304 columns; allowed: at most 256");
  expect_refused("t_s,x_m,y_m,z_m\n0,0,0,0" + std::string(20000, ' ') + "\n",
                 "line 2: 20007 characters; allowed: at most 16384 per line");
  // Rows: a small limit stands in for the default (a million rows).
  std::string rows = "t_s,x_m,y_m,z_m\n";
  for (int i = 0; i < 11; ++i) {
    rows += std::to_string(i) + ",0,0,0\n";
  }
  teleop::hal::ReplayLimits limits;
  limits.max_rows = 10;
  try {
    (void)teleop::hal::parse_replay_csv(rows, "many.csv", limits);
    FAIL() << "accepted 11 rows with a limit of 10";
  } catch (const MasterError& e) {
    EXPECT_EQ(std::string(e.what()),
              "replay file 'many.csv' line 12: more than 10 data rows; allowed: at most 10");
  }
  EXPECT_EQ(teleop::hal::parse_replay_csv(rows, "many.csv").size(), 11U);
}

// Non-regular files used to block (a FIFO) or read forever, growing memory (/dev/zero).
TEST(ReplayMaster, NonRegularFilesAreRefusedAtOnce) {
  EXPECT_EQ(open_path_error("/dev/zero"),
            "replay file '/dev/zero': not a regular file (a character device); allowed: a "
            "regular file of at most 268435456 bytes (256 MiB)");
  const std::string dir = std::filesystem::temp_directory_path().string();
  EXPECT_EQ(open_path_error(dir), "replay file '" + dir +
                                      "': not a regular file (a directory); allowed: a regular "
                                      "file of at most 268435456 bytes (256 MiB)");
  const std::string fifo =
      (std::filesystem::temp_directory_path() / ("teleop_fifo_" + std::to_string(::getpid())))
          .string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0) << std::strerror(errno);
  const std::string e = open_path_error(fifo);  // no writer: must not block
  std::filesystem::remove(fifo);
  EXPECT_EQ(e, "replay file '" + fifo +
                   "': not a regular file (a FIFO); allowed: a regular file of at most "
                   "268435456 bytes (256 MiB)");
}

TEST(ReplayMaster, OversizeFileIsRefusedWithoutReadingIt) {
  const TempFile f("t_s,x_m,y_m,z_m\n0,0,0,0\n");
  std::filesystem::resize_file(f.path(), 256ULL * 1024 * 1024 + 1);  // sparse: no disk used
  EXPECT_EQ(open_path_error(f.path()),
            "replay file '" + f.path() +
                "': 268435457 bytes; allowed: a regular file of at most 268435456 bytes (256 "
                "MiB)");
}

/// A recording of 500 rows 1 ms apart whose x is 0.1 mm times the row index.
std::string ramp_recording() {
  std::string csv = "t_s,x_m,y_m,z_m\n";
  for (int i = 0; i < 500; ++i) {
    csv += std::to_string(i) + "e-3," + std::to_string(i) + "e-4,0,0\n";
  }
  return csv;
}

/// Replays ramp_recording() on a SimClock (drive sim_clock, as under teleopd --sim-time) whose
/// start-up takes 180 ms between start() and the first poll, as teleopd's drive start-up does;
/// returns the first sample read after that poll and checks what was there before it.
MasterSample first_sample_after_start_up(ReplayStart start, MasterStatus before_poll) {
  const TempFile f(ramp_recording());
  MasterConfig c = replay_config(f.path(), false, start);
  c.replay.drive = ProducerDrive::kSimClock;
  SimClock clock(1000 * kMs);
  ReplayMaster replay(c, clock);
  replay.open();
  replay.start();
  clock.advance_ns(180 * kMs);  // the advance hook steps the producer through the start-up
  EXPECT_EQ(replay.latest(clock.now_ns()).status, before_poll);
  replay.poll(clock.now_ns());
  const MasterSample first = replay.latest(clock.now_ns());
  // One cycle later the next row: the recorded timing goes on from the origin.
  clock.advance_ns(kMs);
  replay.poll(clock.now_ns());
  const MasterSample next = replay.latest(clock.now_ns());
  EXPECT_EQ(next.status, MasterStatus::kOk);
  EXPECT_NEAR(next.position_m[0] - first.position_m[0], 1e-4, 1e-15);
  EXPECT_EQ(next.timestamp_ns, first.timestamp_ns + kMs);
  replay.stop();
  return first;
}

TEST(ReplayMasterStart, FirstPollPlaysTheFirstRowAtTheLoopsFirstRequest) {
  // Nothing is produced during the start-up; the first poll is time 0 and publishes row 0.
  const MasterSample s =
      first_sample_after_start_up(ReplayStart::kFirstPoll, MasterStatus::kNotStarted);
  ASSERT_EQ(s.status, MasterStatus::kOk);
  EXPECT_EQ(s.sequence, 1U);
  EXPECT_EQ(s.position_m[0], 0.0);  // exactly the recording's first row
  EXPECT_EQ(s.timestamp_ns, 1180 * kMs);
}

TEST(ReplayMasterStart, StartPlaysFromStartSoTheStartUpsRowsAreSkipped) {
  // Time 0 at start(): rows 0..180 were produced during the start-up, the first read is row 180.
  const MasterSample s = first_sample_after_start_up(ReplayStart::kStart, MasterStatus::kOk);
  ASSERT_EQ(s.status, MasterStatus::kOk);
  EXPECT_EQ(s.sequence, 181U);
  EXPECT_NEAR(s.position_m[0], 180e-4, 1e-15);
  EXPECT_EQ(s.timestamp_ns, 1180 * kMs);
}

TEST(ReplayMasterStart, FirstPollIsTheDefaultAndEachStartWaitsForItsOwnFirstPoll) {
  EXPECT_EQ(MasterConfig{}.replay.start, ReplayStart::kFirstPoll);
  const TempFile f(ramp_recording());
  MasterConfig c = replay_config(f.path(), false, MasterConfig{}.replay.start);
  SimClock clock;
  ReplayMaster replay(c, clock);  // stepped: step_to() alone produces nothing before the poll
  replay.open();
  replay.start();
  clock.set_ns(50 * kMs);
  replay.step_to(clock.now_ns());
  EXPECT_EQ(replay.produced(), 0U);
  replay.poll(clock.now_ns());
  EXPECT_EQ(replay.latest(clock.now_ns()).position_m[0], 0.0);
  clock.set_ns(60 * kMs);
  replay.poll(clock.now_ns());
  EXPECT_NEAR(replay.latest(clock.now_ns()).position_m[0], 10e-4, 1e-15);  // row 10
  replay.stop();
  replay.start();  // a new start: time 0 waits again
  clock.set_ns(90 * kMs);
  replay.poll(clock.now_ns());
  EXPECT_EQ(replay.latest(clock.now_ns()).position_m[0], 0.0);
}

}  // namespace
