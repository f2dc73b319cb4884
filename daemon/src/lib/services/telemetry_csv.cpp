// CSV columns and row formatting of the recording (see telemetry_csv.hpp, docs/recording.md).
#include "teleop/daemon/services/telemetry_csv.hpp"

#include <spdlog/fmt/fmt.h>

#include <array>
#include <cmath>
#include <iterator>

namespace teleop::daemon {
namespace {

constexpr std::array<std::string_view, 3> kAxes{"x", "y", "z"};

void add_xyz(std::vector<std::string>& cols, std::string_view prefix) {
  for (const auto axis : kAxes) {
    cols.push_back(fmt::format("{}_{}_m", prefix, axis));
  }
}

void add_joints(std::vector<std::string>& cols, std::string_view prefix) {
  for (int j = 0; j < kTelemetryJoints; ++j) {
    cols.push_back(fmt::format("{}_{}", prefix, j));
  }
}

std::vector<std::string> make_columns() {
  std::vector<std::string> cols{"t_s", "cycle", "state", "clutch", "master_buttons"};
  for (const auto axis : kAxes) {
    cols.push_back(fmt::format("k_{}", axis));  // the motion scale k per axis
  }
  add_xyz(cols, "master_raw");
  add_xyz(cols, "master_filt");
  add_xyz(cols, "slave_cmd");
  add_xyz(cols, "slave_meas");
  add_xyz(cols, "error");
  add_joints(cols, "q_cmd");
  add_joints(cols, "q_meas");
  cols.emplace_back("wake_latency_us");
  cols.emplace_back("compute_us");
  cols.emplace_back("overruns");
  add_xyz(cols, "slave_ref");
  add_xyz(cols, "hand_ref");
  cols.emplace_back("tip_limit_joint");
  cols.emplace_back("orientation_limit_joint");
  add_xyz(cols, "demand_ref");
  cols.emplace_back("axis_distance_m");
  cols.emplace_back("depth_m");
  cols.emplace_back("to_stop_m");
  cols.emplace_back("fixture_contact");
  for (const auto axis : kAxes) {
    cols.push_back(fmt::format("force_{}_n", axis));
  }
  cols.emplace_back("passivity_energy_j");
  return cols;
}

template <typename Out>
void put(Out& it, double v) {
  if (std::isfinite(v)) {
    fmt::format_to(it, ",{:.9g}", v);
  } else {
    fmt::format_to(it, ",nan");
  }
}

template <typename Out, std::size_t N>
void put_all(Out& it, const std::array<double, N>& values) {
  for (const double v : values) {
    put(it, v);
  }
}

}  // namespace

const std::vector<std::string>& telemetry_columns() {
  static const std::vector<std::string> columns = make_columns();
  return columns;
}

std::string telemetry_csv_header() {
  std::string out;
  for (const auto& c : telemetry_columns()) {
    if (!out.empty()) {
      out += ',';
    }
    out += c;
  }
  out += '\n';
  return out;
}

void append_telemetry_csv_row(const TelemetryRecord& r, std::int64_t t0_ns, std::string& out) {
  auto it = std::back_inserter(out);
  fmt::format_to(it, "{:.6f},{},{},{},{}", static_cast<double>(r.t_ns - t0_ns) * 1e-9, r.cycle,
                 to_string(r.state), r.clutch ? 1 : 0, r.master_buttons);
  put_all(it, r.scale_k);
  put_all(it, r.master_raw_m);
  put_all(it, r.master_filt_m);
  put_all(it, r.slave_cmd_m);
  put_all(it, r.slave_meas_m);
  put_all(it, r.error_m);
  put_all(it, r.joint_cmd);
  put_all(it, r.joint_meas);
  put(it, r.wake_latency_us);
  put(it, r.compute_us);
  fmt::format_to(it, ",{}", r.overruns);
  put_all(it, r.slave_ref_m);
  put_all(it, r.hand_ref_m);
  fmt::format_to(it, ",{},{}", r.tip_limit_joint, r.orientation_limit_joint);
  put_all(it, r.demand_ref_m);
  put(it, r.axis_distance_m);
  put(it, r.depth_m);
  put(it, r.to_stop_m);
  fmt::format_to(it, ",{}", r.fixture_contact);
  put_all(it, r.force_n);
  put(it, r.passivity_energy_j);
  out += '\n';
}

}  // namespace teleop::daemon
