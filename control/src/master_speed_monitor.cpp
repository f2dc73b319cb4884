#include "teleop/control/master_speed_monitor.hpp"

#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

MasterSpeedMonitor::MasterSpeedMonitor(std::int64_t window_ns, double limit_m_s)
    : window_ns_(window_ns), limit_m_s_(limit_m_s) {
  const std::vector<FieldIssue> issues = validate(window_ns, limit_m_s);
  if (!issues.empty()) {
    throw ParameterError(describe(issues));
  }
}

std::vector<FieldIssue> MasterSpeedMonitor::validate(std::int64_t window_ns, double limit_m_s) {
  std::vector<FieldIssue> out;
  if (window_ns <= 0) {
    out.push_back({"window_ns", "master speed window " + std::to_string(window_ns) +
                                    " ns is not allowed; allowed: > 0 ns"});
  }
  if (!std::isfinite(limit_m_s) || limit_m_s <= 0.0) {
    out.push_back({"limit_m_s", "master speed limit '" + format_number(limit_m_s) +
                                    "' is not allowed; allowed: finite and > 0 m/s"});
  }
  return out;
}

void MasterSpeedMonitor::reset() noexcept {
  head_ = 0;
  size_ = 0;
  speed_m_s_ = 0.0;
  span_ns_ = 0;
}

double MasterSpeedMonitor::update(std::int64_t t_ns, const Vector3& position) noexcept {
  if (!position.allFinite()) {
    reset();
    return speed_m_s_;
  }
  if (size_ > 0 && t_ns <= at(size_ - 1).t_ns) {
    return speed_m_s_;
  }
  if (size_ == kCapacity) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  ring_[(head_ + size_) % kCapacity] = Sample{t_ns, position};
  ++size_;
  // Keep exactly one sample at or before t - window: the base of the displacement.
  const std::int64_t base_ns = t_ns - window_ns_;
  while (size_ >= 2 && at(1).t_ns <= base_ns) {
    head_ = (head_ + 1) % kCapacity;
    --size_;
  }
  const Sample& base = at(0);
  const bool covered = size_ >= 2 && (base.t_ns <= base_ns || size_ == kCapacity);
  if (!covered) {
    speed_m_s_ = 0.0;
    span_ns_ = 0;
    return speed_m_s_;
  }
  span_ns_ = t_ns - base.t_ns;
  speed_m_s_ = (position - base.position).norm() / (static_cast<double>(span_ns_) * 1e-9);
  return speed_m_s_;
}

}  // namespace teleop::control
