#include "teleop/control/master_angular_speed_monitor.hpp"

#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

MasterAngularSpeedMonitor::MasterAngularSpeedMonitor(std::int64_t window_ns, double limit_rad_s)
    : window_ns_(window_ns),
      limit_rad_s_(limit_rad_s),
      window_((throw_if_invalid(window_ns, limit_rad_s), window_ns), limit_rad_s) {}

void MasterAngularSpeedMonitor::throw_if_invalid(std::int64_t window_ns, double limit_rad_s) {
  const std::vector<FieldIssue> issues = validate(window_ns, limit_rad_s);
  if (!issues.empty()) {
    throw ParameterError(describe(issues));
  }
}

std::vector<FieldIssue> MasterAngularSpeedMonitor::validate(std::int64_t window_ns,
                                                            double limit_rad_s) {
  std::vector<FieldIssue> out;
  if (window_ns <= 0) {
    out.push_back({"window_ns", "master angular speed window " + std::to_string(window_ns) +
                                    " ns is not allowed; allowed: > 0 ns"});
  }
  if (!std::isfinite(limit_rad_s) || limit_rad_s <= 0.0) {
    out.push_back({"limit_rad_s", "master angular speed limit '" + format_number(limit_rad_s) +
                                      "' is not allowed; allowed: finite and > 0 rad/s"});
  }
  return out;
}

Vector3 MasterAngularSpeedMonitor::rotation_between(const Quaternion& from,
                                                    const Quaternion& to) noexcept {
  Quaternion r = to * from.conjugate();  // device frame: to = r from
  if (r.w() < 0.0) {
    r.coeffs() = -r.coeffs();  // q and -q: the same rotation; take the short way (angle <= pi)
  }
  const Vector3 v = r.vec();
  const double n = v.norm();  // sin(angle / 2)
  if (n < 1e-12) {
    return 2.0 * v;  // first order: angle = 2 |v|, w = 1
  }
  return (2.0 * std::atan2(n, r.w()) / n) * v;
}

void MasterAngularSpeedMonitor::reset() noexcept {
  window_.reset();
  turned_rad_.setZero();
  have_last_ = false;
}

double MasterAngularSpeedMonitor::update(std::int64_t t_ns,
                                         const Quaternion& orientation) noexcept {
  if (!orientation.coeffs().allFinite()) {
    reset();
    return speed_rad_s();
  }
  if (have_last_) {
    if (t_ns <= last_t_ns_) {
      return speed_rad_s();
    }
    turned_rad_ += rotation_between(last_, orientation);
  }
  last_ = orientation;
  last_t_ns_ = t_ns;
  have_last_ = true;
  return window_.update(t_ns, turned_rad_);
}

}  // namespace teleop::control
