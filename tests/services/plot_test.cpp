// tools/plot/teleop-plot on a recording written by the Recorder (a conical-pendulum motion with a
// small lag): both PNGs are written, are real PNG files and are not trivially small; a file
// without the documented columns is refused with a message.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "teleop/daemon/recorder.hpp"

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
      r.scale_k = 1.0;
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

}  // namespace
}  // namespace teleop::daemon
