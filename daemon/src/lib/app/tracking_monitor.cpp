// Tracking statistics: command and measured error against the reference, and the measured bound.
#include "teleop/daemon/app/tracking_monitor.hpp"

#include <algorithm>
#include <cmath>

namespace teleop::daemon {

namespace {
double rms(double sum_sq, std::uint64_t n) noexcept {
  return n == 0 ? 0.0 : std::sqrt(sum_sq / static_cast<double>(n));
}
}  // namespace

double TrackingStats::command_rms() const noexcept {
  return rms(command_sum_sq, samples);
}

double TrackingStats::measured_rms() const noexcept {
  return rms(measured_sum_sq, measured_samples);
}

double TrackingStats::hand_command_rms() const noexcept {
  return rms(hand_command_sum_sq, samples);
}

double TrackingStats::hand_measured_rms() const noexcept {
  return rms(hand_measured_sum_sq, measured_samples);
}

TrackingCheck TrackingMonitor::follow(const control::StepOutput& out,
                                      const teleop::Vector3& measured_tip) noexcept {
  if (out.flags.held || !out.reference_position.allFinite() ||
      !out.hand_reference_position.allFinite() || !out.shaped_reference_position.allFinite()) {
    gap();
    return {};
  }
  const teleop::Vector3& commanded = out.commanded_pose.position;
  const double ec = (commanded - out.shaped_reference_position).norm();
  const double hc = (commanded - out.hand_reference_position).norm();
  ++stats_.samples;
  stats_.command_sum_sq += ec * ec;
  stats_.command_max = std::max(stats_.command_max, ec);
  stats_.hand_command_sum_sq += hc * hc;
  stats_.hand_command_max = std::max(stats_.hand_command_max, hc);
  TrackingCheck check;
  if (have_reference_) {
    const double em = (measured_tip - reference_).norm();
    const double hm = (measured_tip - hand_reference_).norm();
    ++stats_.measured_samples;
    stats_.measured_sum_sq += em * em;
    stats_.measured_max = std::max(stats_.measured_max, em);
    stats_.hand_measured_sum_sq += hm * hm;
    stats_.hand_measured_max = std::max(stats_.hand_measured_max, hm);
    if (following_cycles_ >= settle_cycles_) {
      stats_.measured_settled_max = std::max(stats_.measured_settled_max, em);
      stats_.hand_measured_settled_max = std::max(stats_.hand_measured_settled_max, hm);
    }
    check = {em > max_error_m_, em};
  }
  reference_ = out.reference_position;
  hand_reference_ = out.hand_reference_position;
  have_reference_ = true;
  ++following_cycles_;
  return check;
}

}  // namespace teleop::daemon
