#pragma once
// One row of the per-cycle recording (docs/recording.md lists the CSV columns). Plain old data,
// pushed by the 1 kHz loop into Recorder::push().
#include <array>
#include <cstdint>

#include "teleop/daemon/exchange/status_snapshot.hpp"

namespace teleop::daemon {

/// Number of joints recorded per row.
inline constexpr int kTelemetryJoints = 6;

/// Per-cycle telemetry. Positions are in the frame named in docs/recording.md; NaN = unknown.
struct TelemetryRecord {
  std::int64_t t_ns{0};                   ///< cycle deadline on the loop clock [ns]
  std::uint64_t cycle{0};                 ///< cycle counter
  DaemonState state{DaemonState::kInit};  ///< state during this cycle
  bool clutch{false};                     ///< clutch engaged
  std::uint32_t master_buttons{0};        ///< raw button bits of the master
  /// Motion scale k per axis x, y, z (CSV columns k_x, k_y, k_z).
  std::array<double, 3> scale_k{1.0, 1.0, 1.0};
  std::array<double, 3> master_raw_m{};   ///< master tip position, unfiltered [m]
  std::array<double, 3> master_filt_m{};  ///< master tip position after the tremor filter [m]
  std::array<double, 3> slave_cmd_m{};    ///< commanded slave tip position [m]
  std::array<double, 3> slave_meas_m{};   ///< measured slave tip position (FK of feedback) [m]
  std::array<double, 3> error_m{};        ///< tracking error e = (Xm-Xm0) - k(Xs-Xs0) [m]
  std::array<double, kTelemetryJoints> joint_cmd{};   ///< joint commands [rad] or [m]
  std::array<double, kTelemetryJoints> joint_meas{};  ///< measured joints [rad] or [m]
  double wake_latency_us{0.0};                        ///< wake-up latency of this cycle [µs]
  double compute_us{0.0};                             ///< compute time of this cycle [µs]
  std::uint64_t overruns{0};                          ///< overruns so far
  /// The controller's reference (filtered master mapped into slave space) [m]; NaN unless
  /// following.
  std::array<double, 3> slave_ref_m{};
  /// The hand's reference (raw master mapped into slave space) [m]; NaN unless following.
  std::array<double, 3> hand_ref_m{};
  /// The joint that limited the tool tip this cycle (tip-first IK): +j at its upper bound, -j at
  /// its lower (1-based), 0 when not limited.
  int tip_limit_joint{0};
  int orientation_limit_joint{0};  ///< the same for the orientation
  /// The reference the hand demands before the fixtures (Xs0 + R (Xm - Xm0) / k, filtered and
  /// predicted) [m]; NaN unless following.
  std::array<double, 3> demand_ref_m{};
  double axis_distance_m{0.0};      ///< commanded tip's distance from the insertion axis [m]
  double depth_m{0.0};              ///< commanded tip's position along E -> T [m]
  double to_stop_m{0.0};            ///< distance left to the depth stop [m] (< 0: past it)
  int fixture_contact{-1};          ///< region touched (0-based; 8 workspace; 100 depth stop; -1)
  std::array<double, 3> force_n{};  ///< force commanded to the master, device frame [N]
  double passivity_energy_j{0.0};   ///< passivity observer energy [J]
};

}  // namespace teleop::daemon
