#pragma once
// The master's angular speed judged over a sliding time window, the orientation's counterpart of
// MasterSpeedMonitor: a turn that stays under the per-sample step limit but is sustained (0.1 rad
// per 1 ms sample is 100 rad/s) is still seen. The rotation over the window is the sum of the
// sample-to-sample rotation vectors (device frame) from the newest sample back to the newest
// sample at least one window old, so a turn of more than half a revolution within the window is
// not folded back, and noise of one sample against the next cancels instead of adding up; the
// speed is its norm over the time between the two samples. The window is a MasterSpeedMonitor over
// that running sum (its fixed-size ring: no allocation at all).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "teleop/control/master_speed_monitor.hpp"
#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Sliding-window angular speed monitor of an orientation signal (the master stylus).
class MasterAngularSpeedMonitor {
 public:
  /// Samples kept (as MasterSpeedMonitor::kCapacity).
  static constexpr std::size_t kCapacity = MasterSpeedMonitor::kCapacity;

  /// `window_ns` [ns] > 0 and `limit_rad_s` [rad/s] > 0, both finite; throws ParameterError
  /// naming the bad argument.
  MasterAngularSpeedMonitor(std::int64_t window_ns, double limit_rad_s);

  /// The constructor's rules (fields "window_ns", "limit_rad_s"); empty = ok.
  static std::vector<FieldIssue> validate(std::int64_t window_ns, double limit_rad_s);

  /// The rotation vector [rad] (axis × angle, angle in [0, pi], device frame) that takes `from`
  /// to `to` (to = exp(v) from). Both unit quaternions; q and -q are the same rotation, so the
  /// result never exceeds pi in norm.
  static Vector3 rotation_between(const Quaternion& from, const Quaternion& to) noexcept;

  /// Adds the sample `orientation` (unit quaternion) taken at `t_ns` [ns] and returns the
  /// windowed angular speed [rad/s]. A sample not newer than the previous one is ignored; one
  /// that is not finite clears the history. Until the history covers one window the speed is 0.
  double update(std::int64_t t_ns, const Quaternion& orientation) noexcept;

  /// Forgets every sample (the next window starts afresh).
  void reset() noexcept;

  /// Angular speed of the last update [rad/s] (0 while the window is not covered).
  [[nodiscard]] double speed_rad_s() const noexcept { return window_.speed_m_s(); }
  /// True if the last speed is above the limit.
  [[nodiscard]] bool over_limit() const noexcept { return speed_rad_s() > limit_rad_s_; }
  /// Time the last speed was judged over [ns] (0 while not covered).
  [[nodiscard]] std::int64_t span_ns() const noexcept { return window_.span_ns(); }
  /// The configured window [ns].
  [[nodiscard]] std::int64_t window_ns() const noexcept { return window_ns_; }
  /// The configured limit [rad/s].
  [[nodiscard]] double limit_rad_s() const noexcept { return limit_rad_s_; }

 private:
  /// Throws ParameterError for what validate() refuses (before the window is built).
  static void throw_if_invalid(std::int64_t window_ns, double limit_rad_s);

  std::int64_t window_ns_;
  double limit_rad_s_;
  /// The window over the running sum of rotation vectors, judged as a displacement [rad].
  MasterSpeedMonitor window_;
  Vector3 turned_rad_{Vector3::Zero()};      // sum of the rotation vectors since the first sample
  Quaternion last_{Quaternion::Identity()};  // orientation of the newest sample
  std::int64_t last_t_ns_{0};                // its time
  bool have_last_{false};
};

}  // namespace teleop::control
