#pragma once
// A generated hand (hand_scenario.hpp) through the whole control path in simulated time: the
// TeleopController at 1 kHz (master filter, mapping with k, IK, latency compensation) and one
// JointServoPlant per joint of the PUMA-like arm (paper plant: 1 cycle delay, 1 ms lag, 2^17
// counts/rev). Figures are computed the way a reviewer would, against the ground truth the
// controller never sees: tremor band power 8-12 Hz of the slave displacement vs the master's
// (scaled), the least-squares delay of the slave vs the voluntary truth, and rms/max errors of the
// commanded and the measured slave tip vs the voluntary motion mapped by 1/k.
#include <algorithm>
#include <cmath>
#include <vector>

#include "closed_loop.hpp"
#include "hand_scenario.hpp"

namespace teleop::control::test {

/// Per-cycle tips of one run (slave base frame [m]), aligned with the recording's samples.
struct HandLoopTrace {
  std::vector<Vector3> commanded;  ///< FK of the command at sample k
  std::vector<Vector3> measured;   ///< FK of the plant's position at sample k
  std::vector<Vector3> voluntary;  ///< x0 + R voluntary_k / k (the truth)
  std::vector<Vector3> master;     ///< x0 + R measured_k / k (what the master reported)
};

/// Runs `rec` with `config` on the PUMA-like arm from the nominal pose, engaged from sample
/// `engage_at` on (the filter runs from sample 0). As in the daemon, the measured joints a step
/// receives are the plant's position one sample earlier (a synchronous TPDO read in the next
/// cycle). The truth is the voluntary motion since engagement, mapped: x0 + R (v_k - v_e) / k.
inline HandLoopTrace run_hand_loop(const TeleopControllerConfig& config, const HandRecording& rec,
                                   std::size_t engage_at = 0) {
  const ChainDescription desc = robots::puma560_like();
  TeleopController controller(desc, config);
  const SerialChain chain(desc);
  const JointVector q0 = puma_nominal();
  std::vector<JointServoPlant> plants;
  plants.reserve(kSlaveJoints);
  for (int i = 0; i < kSlaveJoints; ++i) {
    plants.emplace_back(paper_plant(chain.velocity_max()[i]), q0[i]);
  }
  controller.reset(q0);
  const Vector3 master_start(0.05, -0.02, 0.10);
  const Vector3 x0 = chain.forward(q0).translation();
  const double dt = 1.0 / rec.rate_hz;
  HandLoopTrace tr;
  const std::size_t n = rec.measured.size();
  tr.commanded.reserve(n);
  tr.measured.reserve(n);
  tr.voluntary.reserve(n);
  tr.master.reserve(n);
  JointVector q_meas = q0;  // the plant's position at this sample
  JointVector q_read = q0;  // what the step reads: the position one sample earlier
  const Vector3 v_engage = rec.voluntary[std::min(engage_at, n - 1)];
  for (std::size_t s = 0; s < n; ++s) {
    StepInput in;
    in.master_position = master_start + rec.measured[s];
    in.engaged = s >= engage_at;
    in.measured_joints = q_read;
    in.dt_s = dt;
    const StepOutput out = controller.step(in);
    tr.measured.push_back(chain.forward(q_meas).translation());
    q_read = q_meas;
    for (int i = 0; i < kSlaveJoints; ++i) {
      q_meas[i] = plants[static_cast<std::size_t>(i)].step(out.joint_command[i], dt);
    }
    tr.commanded.push_back(out.commanded_pose.position);
    tr.voluntary.push_back(x0 + (config.mapping.registration * (rec.voluntary[s] - v_engage))
                                    .cwiseQuotient(config.mapping.k));
    tr.master.push_back(x0 + (config.mapping.registration * (rec.measured[s] - v_engage))
                                 .cwiseQuotient(config.mapping.k));
  }
  return tr;
}

/// The figures of one trace from sample `from` on.
struct HandLoopFigures {
  double attenuation_db{0.0};   ///< 8-12 Hz power of the commanded slave vs the master [dB]
  double lag_ms{0.0};           ///< least-squares delay of the commanded slave vs voluntary [ms]
  double command_rms_mm{0.0};   ///< rms |commanded - voluntary| [mm]
  double measured_rms_mm{0.0};  ///< rms |measured - voluntary| [mm]
  double measured_max_mm{0.0};  ///< max |measured - voluntary| [mm]
  double measured_lag_ms{0.0};  ///< least-squares delay of the measured slave vs voluntary [ms]
};

inline HandLoopFigures hand_loop_figures(const HandLoopTrace& tr, double rate_hz,
                                         std::size_t from) {
  HandLoopFigures f;
  double p_in = 0.0;
  double p_out = 0.0;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> m;
    std::vector<double> c;
    std::vector<double> me;
    std::vector<double> v;
    for (std::size_t k = from; k < tr.commanded.size(); ++k) {
      m.push_back(tr.master[k][a]);
      c.push_back(tr.commanded[k][a]);
      me.push_back(tr.measured[k][a]);
      v.push_back(tr.voluntary[k][a]);
    }
    p_in += band_power(m, rate_hz, 8.0, 12.0);
    p_out += band_power(c, rate_hz, 8.0, 12.0);
    f.lag_ms += least_squares_delay(v, c, rate_hz, 150) * 1e3 / 3.0;
    f.measured_lag_ms += least_squares_delay(v, me, rate_hz, 150) * 1e3 / 3.0;
  }
  f.attenuation_db = 10.0 * std::log10(p_out / p_in);
  double sc = 0.0;
  double sm = 0.0;
  for (std::size_t k = from; k < tr.commanded.size(); ++k) {
    sc += (tr.commanded[k] - tr.voluntary[k]).squaredNorm();
    const double em = (tr.measured[k] - tr.voluntary[k]).norm();
    sm += em * em;
    f.measured_max_mm = std::max(f.measured_max_mm, em * 1e3);
  }
  const auto n = static_cast<double>(tr.commanded.size() - from);
  f.command_rms_mm = std::sqrt(sc / n) * 1e3;
  f.measured_rms_mm = std::sqrt(sm / n) * 1e3;
  return f;
}

/// The servo path's latency [s] identified independently of the controller: the least-squares
/// delay of the measured tip vs the commanded tip along the axis the command moves most on.
inline double identified_plant_latency(const HandLoopTrace& tr, double rate_hz) {
  Vector3 lo = Vector3::Constant(1e9);
  Vector3 hi = Vector3::Constant(-1e9);
  for (const Vector3& c : tr.commanded) {
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  Vector3::Index axis = 0;
  (hi - lo).maxCoeff(&axis);
  std::vector<double> c;
  std::vector<double> m;
  for (std::size_t k = 0; k < tr.commanded.size(); ++k) {
    c.push_back(tr.commanded[k][axis]);
    m.push_back(tr.measured[k][axis]);
  }
  return least_squares_delay(c, m, rate_hz, 20);
}

/// The paper's controller at scale k with the latency compensation set to `latency_s` (ramp-in
/// 30 ms).
inline TeleopControllerConfig paper_config(double k, double latency_s, FeedbackSource fb) {
  TeleopControllerConfig c;
  c.mapping.k = Vector3::Constant(k);
  c.slave.feedback = fb;
  c.mapping.latency_compensation.latency_s = latency_s;
  c.mapping.latency_compensation.ramp_in_s = 0.03;
  return c;
}

/// A scripted trajectory as a recording: the hand is exactly the trajectory (no tremor), from
/// `lead_in_s` before its start (the trajectory continued backwards: the hand already moving when
/// the run engages at sample lead_in_s * rate) to its end.
inline HandRecording as_recording(const MasterTrajectory& traj, double lead_in_s = 0.0) {
  HandRecording r;
  const auto n = static_cast<std::size_t>((traj.duration_s + lead_in_s) * r.rate_hz);
  for (std::size_t s = 0; s < n; ++s) {
    const Vector3 p = traj.position(static_cast<double>(s) / r.rate_hz - lead_in_s);
    r.voluntary.push_back(p);
    r.tremor.push_back(Vector3::Zero());
    r.measured.push_back(p);
  }
  return r;
}

/// The paper's three scenarios.
inline std::vector<MasterTrajectory> paper_trajectories() {
  return {x_axis("x slow (30 mm, 0.1 Hz)", 0.030, 0.1, 10.0),
          x_axis("x fast (30 mm, 1 Hz)", 0.030, 1.0, 3.0), cone(0.030, 0.5, 0.010, 0.1, 10.0)};
}

/// The hand's peak speed mapped into slave space [mm/s].
inline double max_speed_mm_s(const HandLoopTrace& tr) {
  double v = 0.0;
  for (std::size_t s = 1; s < tr.voluntary.size(); ++s) {
    v = std::max(v, (tr.voluntary[s] - tr.voluntary[s - 1]).norm() * 1e6);
  }
  return v;
}

}  // namespace teleop::control::test
