// Recorder: CSV header and rows, no drops at 1 kHz, drops counted when overwhelmed, no allocation
// on the loop side, start/stop errors.
#include "teleop/daemon/services/recorder.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "alloc_counter.hpp"
#include "recorder_helpers.hpp"
#include "teleop/daemon/services/telemetry_csv.hpp"

namespace teleop::daemon {
namespace {

using namespace recorder_test;  // NOLINT(google-build-using-namespace)

TEST(TelemetryCsv, HeaderNamesTheDocumentedColumns) {
  const auto& cols = telemetry_columns();
  ASSERT_EQ(cols.size(), 8U + 15U + 12U + 3U + 6U + 2U + 3U + 4U + 3U + 1U);
  EXPECT_EQ(cols[0], "t_s");
  EXPECT_EQ(cols[5], "k_x");
  EXPECT_EQ(cols[7], "k_z");
  EXPECT_EQ(cols[8], "master_raw_x_m");
  EXPECT_EQ(cols[11], "master_filt_x_m");
  EXPECT_EQ(cols[22], "error_z_m");
  EXPECT_EQ(cols[23], "q_cmd_0");
  EXPECT_EQ(cols[37], "overruns");
  EXPECT_EQ(cols[38], "slave_ref_x_m");
  EXPECT_EQ(cols[43], "hand_ref_z_m");
  EXPECT_EQ(cols[44], "tip_limit_joint");
  EXPECT_EQ(cols[45], "orientation_limit_joint");
  EXPECT_EQ(cols[46], "demand_ref_x_m");
  EXPECT_EQ(cols[53], "force_x_n");
  EXPECT_EQ(cols.back(), "passivity_energy_j");
  std::string row;
  append_telemetry_csv_row(sample(3), 5'000'000'000, row);
  EXPECT_EQ(std::count(row.begin(), row.end(), ','), static_cast<long>(cols.size() - 1));
  EXPECT_EQ(row.rfind("0.003000,3,following,1,1,2,3,4,", 0), 0U) << row;  // k x, y, z
  TelemetryRecord nan_record;
  nan_record.slave_meas_m[1] = std::nan("");
  row.clear();
  append_telemetry_csv_row(nan_record, 0, row);
  EXPECT_NE(row.find(",nan,"), std::string::npos);
}

TEST(Recorder, WritesEveryRowAtOneKilohertzWithoutDrops) {
  const fs::path dir = temp_dir();
  Recorder rec({dir.string(), std::chrono::milliseconds(10)});
  EXPECT_FALSE(rec.push(sample(0)));  // not recording: ignored, not a drop
  const std::string path = rec.start("run1.csv");
  EXPECT_EQ(fs::path(path), dir / "run1.csv");
  // 3 s of data at 1 kHz, paced in real time like the loop.
  constexpr std::uint64_t kRows = 3000;
  auto next = std::chrono::steady_clock::now();
  for (std::uint64_t i = 0; i < kRows; ++i) {
    EXPECT_TRUE(rec.push(sample(i)));
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
  }
  const RecorderStatus st = rec.stop();
  EXPECT_EQ(st.rows_written, kRows);
  EXPECT_EQ(st.dropped, 0U);
  EXPECT_TRUE(st.error.empty()) << st.error;
  const auto rows = read_csv(path);
  ASSERT_EQ(rows.size(), kRows + 1);
  const auto& h = rows[0];
  EXPECT_EQ(h, telemetry_columns());
  const auto& last = rows.back();
  ASSERT_EQ(last.size(), h.size());
  EXPECT_DOUBLE_EQ(std::stod(last[column(h, "t_s")]), 2.999);
  EXPECT_EQ(last[column(h, "cycle")], "2999");
  EXPECT_EQ(last[column(h, "state")], "following");
  const TelemetryRecord expect = sample(kRows - 1);
  EXPECT_NEAR(std::stod(last[column(h, "master_raw_y_m")]), expect.master_raw_m[1], 1e-9);
  EXPECT_NEAR(std::stod(last[column(h, "slave_meas_z_m")]), expect.slave_meas_m[2], 1e-9);
  EXPECT_NEAR(std::stod(last[column(h, "q_meas_5")]), expect.joint_meas[5], 1e-8);
  EXPECT_EQ(last[column(h, "overruns")], "2");
  fs::remove_all(dir);
}

TEST(Recorder, CountsDropsWhenTheRingOverflows) {
  const fs::path dir = temp_dir();
  Recorder rec({dir.string(), std::chrono::milliseconds(200)});
  const std::string path = rec.start("burst.csv");
  std::uint64_t queued = 0;
  constexpr std::uint64_t kPushes = Recorder::kRingCapacity + 1000;
  for (std::uint64_t i = 0; i < kPushes; ++i) {
    queued += rec.push(sample(i)) ? 1U : 0U;
  }
  const RecorderStatus st = rec.stop();
  EXPECT_GT(st.dropped, 0U);
  EXPECT_EQ(st.waits, 0U);  // the default (real-clock) mode never waits for the writer
  EXPECT_EQ(st.dropped + queued, kPushes);
  EXPECT_EQ(st.rows_written, queued);
  EXPECT_EQ(read_csv(path).size(), queued + 1);
  fs::remove_all(dir);
}

TEST(Recorder, LoopSidePushDoesNotAllocate) {
  const fs::path dir = temp_dir();
  Recorder rec({dir.string(), std::chrono::milliseconds(500)});
  (void)rec.start("alloc.csv");
  const TelemetryRecord r = sample(1);
  std::uint64_t queued = 0;
  {
    teleop::test::AllocationScope scope;
    for (int i = 0; i < 1000; ++i) {
      queued += rec.push(r) ? 1U : 0U;
      queued += rec.active() ? 0U : 1000U;
    }
    EXPECT_EQ(scope.allocations(), 0U);
  }
  EXPECT_EQ(queued, 1000U);
  EXPECT_EQ(rec.stop().rows_written, 1000U);
  fs::remove_all(dir);
}

/// Pushes cycles [0, n) through a recorder with `decimation` and returns the CSV rows (header
/// first); `shape` may change a record before it is pushed.
template <typename Shape>
std::vector<std::vector<std::string>> record_decimated(const fs::path& dir, int decimation,
                                                       std::uint64_t n, Shape shape) {
  RecorderConfig cfg{dir.string(), std::chrono::milliseconds(5)};
  cfg.decimation = decimation;
  Recorder rec(cfg);
  const std::string path = rec.start("decimated.csv");
  for (std::uint64_t i = 0; i < n; ++i) {
    TelemetryRecord r = sample(i);
    shape(r);
    EXPECT_TRUE(rec.push(r));
    if (i % 1000 == 999) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));  // let the writer keep up
    }
  }
  const RecorderStatus st = rec.stop();
  EXPECT_EQ(st.dropped, 0U);
  auto rows = read_csv(path);
  EXPECT_EQ(st.rows_written + 1, rows.size());
  return rows;
}

TEST(Recorder, DecimationWritesEveryNthCycle) {
  const fs::path dir = temp_dir();
  constexpr std::uint64_t kCycles = 5000;
  const auto rows = record_decimated(dir, 10, kCycles, [](TelemetryRecord&) {});
  const auto cycles = cycles_of(rows);
  ASSERT_EQ(cycles.size(), kCycles / 10);
  for (std::size_t i = 0; i < cycles.size(); ++i) {
    ASSERT_EQ(cycles[i], 10 * i) << "row " << i;
  }
  // t_s still counts from the first row, on the loop clock: row i is cycle 10 i, 10 i ms.
  const std::size_t t = column(rows[0], "t_s");
  EXPECT_DOUBLE_EQ(std::stod(rows.back()[t]), 4.99);
  EXPECT_DOUBLE_EQ(std::stod(rows[3][t]), 0.02);  // rows[0] is the header
  fs::remove_all(dir);
}

TEST(Recorder, DecimationKeepsStateAndClutchChanges) {
  const fs::path dir = temp_dir();
  // following until cycle 503, clutch out (ready) 503..706, following again from 707, a fault at
  // 901: each change is written although it is off the 10-cycle grid; the grid stays put.
  const auto rows = record_decimated(dir, 10, 1000, [](TelemetryRecord& r) {
    if (r.cycle >= 503 && r.cycle < 707) {
      r.state = DaemonState::kReady;
      r.clutch = false;
    }
    if (r.cycle >= 901) {
      r.state = DaemonState::kFault;
      r.clutch = false;
    }
  });
  const auto cycles = cycles_of(rows);
  ASSERT_EQ(cycles.size(), 100U + 3U);
  std::vector<std::uint64_t> extra;
  for (const std::uint64_t c : cycles) {
    if (c % 10 != 0) {
      extra.push_back(c);
    }
  }
  EXPECT_EQ(extra, (std::vector<std::uint64_t>{503, 707, 901}));
  const std::size_t st = column(rows[0], "state");
  const std::size_t cl = column(rows[0], "clutch");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    const std::uint64_t c = cycles[i - 1];
    const char* expect = c >= 901 ? "fault" : (c >= 503 && c < 707) ? "ready" : "following";
    EXPECT_EQ(rows[i][st], expect) << "cycle " << c;
    EXPECT_EQ(rows[i][cl], std::string(expect) == "following" ? "1" : "0") << "cycle " << c;
  }
  fs::remove_all(dir);
}

TEST(Recorder, DecimationOneWritesEveryCycleAndZeroIsRefused) {
  const fs::path dir = temp_dir();
  const auto cycles = cycles_of(record_decimated(dir, 1, 250, [](TelemetryRecord&) {}));
  ASSERT_EQ(cycles.size(), 250U);
  EXPECT_EQ(cycles.back(), 249U);
  RecorderConfig bad{dir.string()};
  bad.decimation = 0;
  try {
    Recorder rec(bad);
    FAIL() << "decimation 0 accepted";
  } catch (const RecorderError& e) {
    EXPECT_NE(std::string(e.what()).find("decimation must be at least 1"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

TEST(Recorder, StartErrorsNameTheProblem) {
  const fs::path dir = temp_dir();
  Recorder rec({dir.string()});
  (void)rec.start("a.csv");
  try {
    (void)rec.start("b.csv");
    FAIL() << "second start accepted";
  } catch (const RecorderError& e) {
    EXPECT_NE(std::string(e.what()).find("already recording to"), std::string::npos);
  }
  (void)rec.stop();
  try {
    (void)rec.start("a.csv");  // exists: never overwritten
    FAIL() << "overwrote an existing recording";
  } catch (const RecorderError& e) {
    EXPECT_NE(std::string(e.what()).find("File exists"), std::string::npos) << e.what();
  }
  try {
    (void)rec.start("/nonexistent-dir/x.csv");
    FAIL();
  } catch (const RecorderError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create /nonexistent-dir/x.csv"), std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(rec.status().active);
  fs::remove_all(dir);
}

TEST(Recorder, NamedStartsStayInTheRecordingDirectory) {
  const fs::path dir = temp_dir();
  const fs::path inner = dir / "rec";
  fs::create_directories(inner);
  Recorder rec({inner.string()});
  for (const std::string bad : {"../up.csv", "/tmp/abs.csv", "..", ".", "", "a\nb", "x/y.csv"}) {
    try {
      (void)rec.start_named(bad);
      FAIL() << "accepted '" << bad << "'";
    } catch (const RecorderError& e) {
      EXPECT_NE(std::string(e.what()).find("record start: recording name"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(rec.status().active);
  EXPECT_FALSE(fs::exists(dir / "up.csv"));
  EXPECT_EQ(rec.start_named("run-01.csv"), (inner / "run-01.csv").string());
  (void)rec.stop();
  EXPECT_TRUE(fs::is_regular_file(inner / "run-01.csv"));
  EXPECT_EQ(recording_name_problem("run-01.csv"), "");
  EXPECT_EQ(recording_name_problem(std::string(kMaxRecordingNameBytes, 'a')), "");
  EXPECT_NE(recording_name_problem(std::string(kMaxRecordingNameBytes + 1, 'a')).find("too long"),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
