#pragma once
// The master monitor (cycle step 4): judges each master sample before it may drive the slave —
// device status, staleness against master.stale_fault_ms, finiteness and a unit quaternion, the
// per-sample position jump threshold, the per-sample orientation step limit, and the master's
// speed and angular speed over a sliding window (safety.max_master_speed_m_s,
// safety.max_master_angular_speed_rad_s). RT-safe: no allocation after construction, every call
// noexcept.
//
// The orientation step limit (master.orientation_jump_rad) is judged however mapping.
// lock_orientation is set: with the orientation locked the arm does not follow the stylus's
// turn, but a turn no hand can make in one sample means the device's reading is corrupt (a
// gimbal sensor, the transport, the driver), and its position comes from the same reading.
// A sample is allowed to have turned max(orientation_jump_rad, max_master_angular_speed_rad_s ×
// gap), the gap being the time between the two samples' device timestamps, capped by the loop
// time between reading them plus master.stale_age_ms (a device timestamp cannot widen it).
#include <cstdint>

#include "teleop/control/master_angular_speed_monitor.hpp"
#include "teleop/control/master_speed_monitor.hpp"
#include "teleop/daemon/config/config.hpp"
#include "teleop/daemon/exchange/fault_reason.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_sample.hpp"

namespace teleop::daemon {

/// What one sample is worth.
struct MasterVerdict {
  bool usable{false};  ///< the sample may drive the slave this cycle
  /// Why it may not (kNone: it may, or a gap that is not a fault yet: not started, short stale).
  FaultReason fault{FaultReason::kNone};
};

/// Judges master samples, one per cycle.
class MasterMonitor {
 public:
  /// Limits from `master` (stale_fault_ms, jump_threshold_m, orientation_jump_rad,
  /// hal.stale_age_ms) and `safety` (max_master_speed_m_s, max_master_angular_speed_rad_s,
  /// master_speed_window_ms), validated by the loader; throws control::ParameterError for a speed
  /// window or limit that is not finite and > 0.
  MasterMonitor(const MasterSection& master, const SafetyConfig& safety);

  /// Judges `sample` read at loop time `now_ns` [ns].
  MasterVerdict evaluate(const hal::MasterSample& sample, hal::TimeNs now_ns) noexcept;

  /// Forgets the last position and orientation (after a fault reset: the next sample is not
  /// judged as a jump).
  void forget_position() noexcept { have_last_ = false; }

  /// The windowed speed of the last fresh sample [m/s] (0 until one window is covered).
  [[nodiscard]] double speed_m_s() const noexcept { return speed_.speed_m_s(); }
  /// The time that speed was judged over [ns].
  [[nodiscard]] std::int64_t speed_span_ns() const noexcept { return speed_.span_ns(); }
  /// The configured speed limit [m/s].
  [[nodiscard]] double speed_limit_m_s() const noexcept { return speed_.limit_m_s(); }

  /// The stylus's turn from the previous new sample to the last one judged [rad] (0 before two).
  [[nodiscard]] double orientation_step_rad() const noexcept { return orientation_step_rad_; }
  /// The time that turn was allowed for [ns] (the gap, see the file comment).
  [[nodiscard]] std::int64_t orientation_gap_ns() const noexcept { return orientation_gap_ns_; }
  /// The step limit that applied to it [rad]: max(orientation_jump_rad, angular limit × gap).
  [[nodiscard]] double orientation_step_limit_rad() const noexcept {
    return orientation_step_limit_rad_;
  }
  /// The windowed angular speed of the last fresh sample [rad/s] (0 until one window is covered).
  [[nodiscard]] double angular_speed_rad_s() const noexcept { return angular_.speed_rad_s(); }
  /// The time that angular speed was judged over [ns].
  [[nodiscard]] std::int64_t angular_speed_span_ns() const noexcept { return angular_.span_ns(); }
  /// The configured angular speed limit [rad/s].
  [[nodiscard]] double angular_speed_limit_rad_s() const noexcept { return angular_.limit_rad_s(); }

  /// Largest deviation of |q| from 1 accepted as a unit quaternion (every backend normalises; a
  /// larger one is a backend fault, refused as kMasterInvalid).
  static constexpr double kUnitTolerance = 1e-3;

 private:
  /// Judges the turn from the last new sample to `q`; updates the figures above. True: too far.
  bool turned_too_far(const teleop::Quaternion& q, hal::TimeNs t_ns, hal::TimeNs now_ns) noexcept;

  hal::TimeNs stale_fault_ns_;
  hal::TimeNs stale_age_ns_;
  double jump_threshold_m_;
  double jump_limit_m_{0.0};  ///< the position step allowed for the last new sample [m]
  double orientation_jump_rad_;
  control::MasterSpeedMonitor speed_;
  control::MasterAngularSpeedMonitor angular_;
  std::uint64_t last_sequence_{0};
  teleop::Vector3 last_position_{teleop::Vector3::Zero()};
  teleop::Quaternion last_orientation_{teleop::Quaternion::Identity()};
  hal::TimeNs last_timestamp_ns_{0};  ///< device time of the last new sample [ns]
  hal::TimeNs last_new_ns_{0};        ///< loop time the last new sample was read [ns]
  bool have_last_{false};
  hal::TimeNs fresh_ns_{0};  ///< loop time of the last fresh sample [ns]
  double orientation_step_rad_{0.0};
  std::int64_t orientation_gap_ns_{0};
  double orientation_step_limit_rad_{0.0};
};

}  // namespace teleop::daemon
