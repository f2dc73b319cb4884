// Tracking statistics: command and measured error against the reference, and the measured bound.
#include "teleop/daemon/tracking_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::daemon {

double TrackingStats::command_rms() const noexcept {
  return samples == 0 ? 0.0 : std::sqrt(command_sum_sq / static_cast<double>(samples));
}

double TrackingStats::measured_rms() const noexcept {
  return measured_samples == 0 ? 0.0
                               : std::sqrt(measured_sum_sq / static_cast<double>(measured_samples));
}

TrackingCheck TrackingMonitor::follow(const control::StepOutput& out,
                                      const control::Vector3& measured_tip) noexcept {
  const control::Vector3 error = out.error_slave.head<3>();
  const double ec = error.norm();
  ++stats_.samples;
  stats_.command_sum_sq += ec * ec;
  stats_.command_max = std::max(stats_.command_max, ec);
  TrackingCheck check;
  if (have_reference_) {
    const double em = (measured_tip - reference_).norm();
    ++stats_.measured_samples;
    stats_.measured_sum_sq += em * em;
    stats_.measured_max = std::max(stats_.measured_max, em);
    check = {em > max_error_m_, em};
  }
  reference_ = out.commanded_pose.position + error;
  have_reference_ = true;
  return check;
}

}  // namespace teleop::daemon
