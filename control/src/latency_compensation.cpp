// ReferencePredictor: the bounded prediction of the master reference (latency_compensation.hpp).
#include "teleop/control/latency_compensation.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "teleop/control/filter_rules.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

namespace {

void check(std::vector<FieldIssue>& out, const char* field, double v, double lo, bool lo_open,
           double hi, const std::string& allowed) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
  if (!ok) {
    out.push_back({field, "'" + format_number(v) + "' is not allowed; allowed: " + allowed});
  }
}

}  // namespace

std::vector<FieldIssue> validate(const LatencyCompensationConfig& c, double period_s) {
  std::vector<FieldIssue> out;
  check(out, "max_horizon_s", c.max_horizon_s, 0.0, false, 0.1, "0..0.1 [s]");
  check(out, "latency_s", c.latency_s, 0.0, false, std::max(c.max_horizon_s, 0.0),
        "0..max_horizon_s [s]");
  check(out, "min_speed_m_s", c.min_speed_m_s, 0.0, false, 1.0, "0..1 [m/s]");
  check(out, "ramp_in_s", c.ramp_in_s, 0.0, false, 5.0, "0..5 [s]");
  check(out, "max_offset_m", c.max_offset_m, 0.0, true, 0.05, "> 0, <= 0.05 [m]");
  const double nyquist_quarter = period_s > 0.0 ? 0.25 / period_s : 0.0;
  check(out, "tracker_bandwidth_hz", c.tracker_bandwidth_hz, 0.0, true, nyquist_quarter,
        "> 0, < a quarter of the control rate (" + format_number(nyquist_quarter) + " Hz)");
  return out;
}

ReferencePredictor::ReferencePredictor(const LatencyCompensationConfig& config, double period_s)
    : config_(config) {
  throw_if_invalid("latency compensation", validate(config, period_s));
  target_s_ = config.latency_s;
  horizon_s_ = config.latency_s;
}

bool ReferencePredictor::set_latency(double latency_s) noexcept {
  if (!std::isfinite(latency_s)) {
    return false;
  }
  target_s_ = std::clamp(latency_s, 0.0, config_.max_horizon_s);
  return true;
}

void ReferencePredictor::restart() noexcept {
  since_anchor_s_ = 0.0;
}

Vector3 ReferencePredictor::offset(const Vector3& v, const Vector3& a, double dt_s) noexcept {
  const double slew = kHorizonSlewPerS * dt_s;
  horizon_s_ += std::clamp(target_s_ - horizon_s_, -slew, slew);
  since_anchor_s_ += dt_s;
  if (!(horizon_s_ > 0.0) || !v.allFinite() || !a.allFinite()) {
    return Vector3::Zero();
  }
  double ramp = 1.0;
  if (config_.ramp_in_s > 0.0 && since_anchor_s_ < config_.ramp_in_s) {
    const double u = since_anchor_s_ / config_.ramp_in_s;
    ramp = u * u * (3.0 - 2.0 * u);  // smoothstep: no step in the offset or its rate
  }
  const double s2 = v.squaredNorm();
  const double s02 = config_.min_speed_m_s * config_.min_speed_m_s;
  const double fade = s2 + s02 > 0.0 ? s2 / (s2 + s02) : 1.0;
  const double h = horizon_s_;
  Vector3 off = (fade * ramp) * (v * h + 0.5 * h * h * a);
  const double n = off.norm();
  if (n > config_.max_offset_m) {
    off *= config_.max_offset_m / n;
  }
  return off;
}

}  // namespace teleop::control
