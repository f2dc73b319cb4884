#pragma once
// The master monitor (cycle step 4): judges each master sample before it may drive the slave —
// device status, staleness against master.stale_fault_ms, finiteness, the per-sample jump
// threshold and the master's speed over a sliding window (safety.max_master_speed_m_s). RT-safe:
// no allocation after construction, every call noexcept.
#include <cstdint>

#include "teleop/control/master_speed_monitor.hpp"
#include "teleop/daemon/config.hpp"
#include "teleop/daemon/fault_reason.hpp"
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
  /// Limits from `master` (stale_fault_ms, jump_threshold_m) and `safety` (max_master_speed_m_s,
  /// master_speed_window_ms), validated by the loader; throws control::ParameterError for a
  /// speed window or limit that is not finite and > 0.
  MasterMonitor(const MasterSection& master, const SafetyConfig& safety);

  /// Judges `sample` read at loop time `now_ns` [ns].
  MasterVerdict evaluate(const hal::MasterSample& sample, hal::TimeNs now_ns) noexcept;

  /// Forgets the last position (after a fault reset: the next sample is not judged as a jump).
  void forget_position() noexcept { have_last_ = false; }

  /// The windowed speed of the last fresh sample [m/s] (0 until one window is covered).
  [[nodiscard]] double speed_m_s() const noexcept { return speed_.speed_m_s(); }
  /// The time that speed was judged over [ns].
  [[nodiscard]] std::int64_t speed_span_ns() const noexcept { return speed_.span_ns(); }
  /// The configured speed limit [m/s].
  [[nodiscard]] double speed_limit_m_s() const noexcept { return speed_.limit_m_s(); }

 private:
  hal::TimeNs stale_fault_ns_;
  double jump_threshold_m_;
  control::MasterSpeedMonitor speed_;
  std::uint64_t last_sequence_{0};
  control::Vector3 last_position_{control::Vector3::Zero()};
  bool have_last_{false};
  hal::TimeNs fresh_ns_{0};  ///< loop time of the last fresh sample [ns]
};

}  // namespace teleop::daemon
