// tools/plot/teleop-plot on a recording written by the Recorder (a conical-pendulum motion with a
// small lag): both PNGs are written, are real PNG files and are not trivially small; a file
// without the documented columns is refused with a message. And a recording with a clutch stroke:
// the trajectory data the script plots (--data) keeps master and slave together after the stroke.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

namespace fs = std::filesystem;

int run(const std::string& cmd, std::string& out) {
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) {
    return -1;
  }
  std::array<char, 1024> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) {
    out.append(buf.data(), n);
  }
  const int st = ::pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

bool is_png(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::array<char, 8> magic{};
  in.read(magic.data(), magic.size());
  return in && std::string(magic.data() + 1, 3) == "PNG";
}

TEST(TeleopPlot, WritesTrajectoryAndErrorPngs) {
  const fs::path dir = fs::temp_directory_path() / ("teleop-plot-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  {
    Recorder rec({dir.string()});
    (void)rec.start("cone.csv");
    for (int i = 0; i < 4000; ++i) {
      TelemetryRecord r;
      const double t = i * 1e-3;
      r.t_ns = static_cast<std::int64_t>(i) * 1'000'000;
      r.cycle = static_cast<std::uint64_t>(i);
      r.state = DaemonState::kFollowing;
      r.scale_k = {1.0, 1.0, 1.0};
      const double w = 2.0 * M_PI * 0.5;
      r.master_filt_m = {0.02 * std::cos(w * t), 0.02 * std::sin(w * t), 0.01 * std::sin(w * t)};
      r.master_raw_m = r.master_filt_m;
      const double tl = t - 0.003;
      r.slave_meas_m = {0.4 + 0.02 * std::cos(w * tl), 0.02 * std::sin(w * tl),
                        0.3 + 0.01 * std::sin(w * tl)};
      for (std::size_t a = 0; a < 3; ++a) {
        r.error_m[a] = (r.master_filt_m[a] - 0.02 * (a == 0 ? 1.0 : 0.0)) -
                       (r.slave_meas_m[a] - (a == 0   ? 0.42
                                             : a == 2 ? 0.3
                                                      : 0.0));
      }
      ASSERT_TRUE(rec.push(r));
    }
    EXPECT_EQ(rec.stop().dropped, 0U);
  }
  std::string out;
  const int rc = run(std::string(TELEOP_PLOT_PATH) + " -o " + (dir / "png").string() + " " +
                         (dir / "cone.csv").string(),
                     out);
  ASSERT_EQ(rc, 0) << out;
  for (const char* name : {"cone-trajectory.png", "cone-error.png"}) {
    const fs::path png = dir / "png" / name;
    ASSERT_TRUE(fs::exists(png)) << out;
    EXPECT_TRUE(is_png(png));
    EXPECT_GT(fs::file_size(png), 20'000U) << name;  // three/two panels of curves, not a blank
    EXPECT_NE(out.find(png.string()), std::string::npos);
  }
  // Not a recording: refused, naming the missing column.
  std::ofstream(dir / "bad.csv") << "a,b\n1,2\n3,4\n";
  std::string bad;
  EXPECT_NE(run(std::string(TELEOP_PLOT_PATH) + " " + (dir / "bad.csv").string(), bad), 0);
  EXPECT_NE(bad.find("has no column 't_s'"), std::string::npos) << bad;
  fs::remove_all(dir);
}

// Engaged 0..1 s (master +20 mm in x), clutch out 1..2 s (the stroke: master back to 0, slave
// holds), engaged 2..3 s (master +20 mm again); k = 2, the slave tracks exactly (it moves the
// master's engaged increments / k). Anchored at the first row, as the plot once was, the master
// would end at +20 mm and the scaled slave at +40 mm: a 20 mm offset after the stroke.
TEST(TeleopPlot, TrajectoryStaysTogetherAfterAClutchStroke) {
  const fs::path dir =
      fs::temp_directory_path() / ("teleop-plot-clutch-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  constexpr int kRows = 3000;
  constexpr double kK = 2.0;
  {
    Recorder rec({dir.string()});
    (void)rec.start("stroke.csv");
    std::array<double, 3> slave{0.4, 0.0, 0.3};
    std::array<double, 3> previous{};
    bool previous_engaged = false;
    for (int i = 0; i < kRows; ++i) {
      const double t = i * 1e-3;
      const bool engaged = i < 1000 || i >= 2000;
      const double x = i < 1000 ? 0.02 * t : i < 2000 ? 0.02 * (2.0 - t) : 0.02 * (t - 2.0);
      const std::array<double, 3> master{x, 0.005 * std::sin(2.0 * M_PI * t), -0.003 * t};
      if (engaged && previous_engaged) {  // increment control: engaged master motion / k
        for (std::size_t a = 0; a < 3; ++a) {
          slave[a] += (master[a] - previous[a]) / kK;
        }
      }
      previous = master;
      previous_engaged = engaged;
      TelemetryRecord r;
      r.t_ns = static_cast<std::int64_t>(i) * 1'000'000;
      r.cycle = static_cast<std::uint64_t>(i);
      r.state = engaged ? DaemonState::kFollowing : DaemonState::kReady;
      r.clutch = engaged;
      r.scale_k = {kK, kK, kK};
      r.master_raw_m = master;
      r.master_filt_m = master;
      r.slave_meas_m = slave;
      r.slave_cmd_m = slave;
      ASSERT_TRUE(rec.push(r));
    }
    EXPECT_EQ(rec.stop().dropped, 0U);
  }
  const fs::path data = dir / "stroke-trajectory.dat";
  std::string out;
  const int rc = run(std::string(TELEOP_PLOT_PATH) + " -o " + dir.string() + " --data " +
                         data.string() + " " + (dir / "stroke.csv").string(),
                     out);
  ASSERT_EQ(rc, 0) << out;
  EXPECT_TRUE(is_png(dir / "stroke-trajectory.png"));
  EXPECT_TRUE(is_png(dir / "stroke-error.png"));
  // t, master x y z, slave x y z [mm], engaged
  std::vector<std::array<double, 8>> rows;
  std::ifstream in(data);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      continue;
    }
    std::istringstream ss(line);
    std::array<double, 8> v{};
    for (double& x : v) {
      ss >> x;
    }
    ASSERT_TRUE(static_cast<bool>(ss)) << line;
    rows.push_back(v);
  }
  ASSERT_EQ(rows.size(), static_cast<std::size_t>(kRows));
  double worst = 0.0;
  for (const auto& v : rows) {
    for (int a = 0; a < 3; ++a) {
      worst = std::max(
          worst, std::abs(v[static_cast<std::size_t>(1 + a)] - v[static_cast<std::size_t>(4 + a)]));
    }
  }
  EXPECT_LT(worst, 1e-3) << "master and scaled slave curves apart by " << worst << " mm";
  // During the stroke both hold the first engaged motion in x (0 -> 19.98 mm at 0.999 s) and the
  // rows are marked clutch-out.
  const auto& mid = rows[1500];
  EXPECT_EQ(mid[7], 0.0);
  EXPECT_NEAR(mid[1], 19.98, 1e-3);
  EXPECT_NEAR(mid[4], 19.98, 1e-3);
  // At the end both show the whole engaged motion, 2 x 19.98 mm, though the master itself is
  // only 19.98 mm from where it started.
  const auto& last = rows.back();
  EXPECT_EQ(last[7], 1.0);
  EXPECT_NEAR(last[1], 39.96, 1e-3);
  EXPECT_NEAR(last[4], 39.96, 1e-3);
  EXPECT_NEAR(last[0], 2.999, 1e-9);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace teleop::daemon
