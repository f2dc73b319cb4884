#include "teleop/control/master_angular_speed_monitor.hpp"

#include <cmath>
#include <string>

#include "teleop/control/number_text.hpp"
#include "teleop/control/parameter_error.hpp"

namespace teleop::control {

MasterAngularSpeedMonitor::MasterAngularSpeedMonitor(std::int64_t window_ns, double limit_rad_s)
    : window_ns_(window_ns), limit_rad_s_(limit_rad_s) {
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
  head_ = 0;
  size_ = 0;
  speed_rad_s_ = 0.0;
  span_ns_ = 0;
}

double MasterAngularSpeedMonitor::update(std::int64_t t_ns,
                                         const Quaternion& orientation) noexcept {
  if (!orientation.coeffs().allFinite()) {
    reset();
    return speed_rad_s_;
  }
  Vector3 turned = Vector3::Zero();
  if (size_ > 0) {
    const Sample& newest = at(size_ - 1);
    if (t_ns <= newest.t_ns) {
      return speed_rad_s_;
    }
    turned = newest.turned_rad + rotation_between(last_, orientation);
  }
  last_ = orientation;
  if (size_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  ring_[(head_ + size_) % kCapacity] = Sample{t_ns, turned};
  ++size_;
  // Keep exactly one sample at or before t - window: the base of the rotation.
  const std::int64_t base_ns = t_ns - window_ns_;
  while (size_ >= 2 && at(1).t_ns <= base_ns) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  const Sample& base = at(0);
  const bool covered = size_ >= 2 && (base.t_ns <= base_ns || size_ == kCapacity);
  if (!covered) {
    speed_rad_s_ = 0.0;
    span_ns_ = 0;
    return speed_rad_s_;
  }
  span_ns_ = t_ns - base.t_ns;
  speed_rad_s_ = (turned - base.turned_rad).norm() / (static_cast<double>(span_ns_) * 1e-9);
  return speed_rad_s_;
}

}  // namespace teleop::control
