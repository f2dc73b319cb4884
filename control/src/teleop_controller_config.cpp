// TeleopController construction: the rules of the configuration against the chain (validate(),
// also used by the configuration loader) and the constructor that throws with them. Issues name
// the fields by their path in TeleopControllerConfig, which is the key of teleopd.yaml.
#include <cmath>
#include <numbers>
#include <string>

#include "teleop/control/parameter_error.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

namespace {

std::string joint_field(const char* field, int i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

JointLimits merge_limits(const SerialChain& chain, const TeleopControllerConfig& c) {
  JointLimits l;
  l.position_min = c.position_min.value_or(chain.position_min());
  l.position_max = c.position_max.value_or(chain.position_max());
  l.velocity_max = c.velocity_limits.value_or(chain.velocity_max());
  l.max_increment = c.slave.ik.max_increment;
  return l;
}

void limit_issues(const ChainDescription& chain, const TeleopControllerConfig& c,
                  std::vector<FieldIssue>& out) {
  for (int i = 0; i < kSlaveJoints; ++i) {
    const DhJoint& j = chain.joints[static_cast<std::size_t>(i)];
    const double vmax = c.velocity_limits ? (*c.velocity_limits)[i] : j.max_velocity;
    const double pmin = c.position_min ? (*c.position_min)[i] : j.min;
    const double pmax = c.position_max ? (*c.position_max)[i] : j.max;
    if (!std::isfinite(vmax) || !(vmax > 0.0) || vmax > j.max_velocity) {
      out.push_back({joint_field("velocity_limits", i),
                     "'" + format_number(vmax) +
                         "' is not allowed; allowed: > 0 and <= the chain's "
                         "max_velocity " +
                         format_number(j.max_velocity)});
    }
    if (!std::isfinite(pmin) || pmin < j.min) {
      out.push_back(
          {joint_field("position_min", i), "'" + format_number(pmin) +
                                               "' is not allowed; allowed: finite and >= the "
                                               "chain's min " +
                                               format_number(j.min)});
    }
    if (!std::isfinite(pmax) || pmax > j.max) {
      out.push_back(
          {joint_field("position_max", i), "'" + format_number(pmax) +
                                               "' is not allowed; allowed: finite and <= the "
                                               "chain's max " +
                                               format_number(j.max)});
    }
    if (!(pmin < pmax)) {
      out.push_back(
          {joint_field("position_min", i), "must be < " + joint_field("position_max", i)});
    }
    const double increment = c.slave.ik.max_increment[i];
    if (!std::isfinite(increment) || !(increment > 0.0)) {
      out.push_back({joint_field("slave.ik.max_increment", i),
                     "'" + format_number(increment) +
                         "' is not allowed; allowed: finite and > 0 [rad|m per cycle]"});
    }
  }
}

void gain_issues(const TeleopControllerConfig& config, std::vector<FieldIssue>& out) {
  const double t = config.nominal_period_s();
  const ControllerMapping& c = config.mapping;
  if (!std::isfinite(c.kp) || c.kp < 0.0) {
    out.push_back(
        {"mapping.kp", "'" + format_number(c.kp) + "' is not allowed; allowed: finite and >= 0"});
  }
  if (!std::isfinite(c.kd) || !(c.kd > 0.0)) {
    out.push_back({"mapping.kd",
                   "'" + format_number(c.kd) + "' is not allowed; allowed: finite and > 0 [s]"});
  } else if (std::isfinite(c.kp) && c.kp >= 0.0 && !(c.kp / c.kd * t < 2.0)) {
    // Discrete error dynamics e[k+1] = (1 - Kp/Kd T) e[k]: stable iff 0 <= Kp/Kd T < 2.
    out.push_back(
        {"mapping.kp", "kp/kd * nominal_period_s = " + format_number(c.kp / c.kd * t) +
                           " must be < 2 (discrete error pole 1 - Kp/Kd*T outside the unit "
                           "circle); allowed: kp < 2 * kd / nominal_period_s = " +
                           format_number(2.0 * c.kd / t) + " (kd = " + format_number(c.kd) +
                           " s, nominal_period_s = " + format_number(t) + " s)"});
  }
  const double gain = c.orientation_gain_per_s;
  if (!std::isfinite(gain) || gain < 0.0 || !(gain * t < 2.0)) {
    out.push_back({"mapping.orientation_gain_per_s",
                   "'" + format_number(gain) + "' is not allowed; allowed: >= 0 and < 2 / " +
                       "nominal_period_s = " + format_number(2.0 / t) + " [1/s]"});
  }
}

/// The IK's rules: its two solvers' (fields named as the `slave.ik` keys) and the weighting's.
void ik_issues(const ControllerIk& ik, std::vector<FieldIssue>& out) {
  append_prefixed(out, "slave.ik.",
                  DampedLeastSquares::validate(ik.damping_max_m, ik.manipulability_threshold));
  for (const FieldIssue& issue :
       validate(PriorityIkConfig{ik.damping_max_m, ik.singular_value_threshold})) {
    if (issue.field != "damping_max_m") {  // reported once, by DampedLeastSquares above
      out.push_back({"slave.ik." + issue.field, issue.message});
    }
  }
  if (!std::isfinite(ik.orientation_weight) || !(ik.orientation_weight > 0.0) ||
      ik.orientation_weight > 100.0) {
    out.push_back(
        {"slave.ik.orientation_weight", "'" + format_number(ik.orientation_weight) +
                                            "' is not allowed; allowed: > 0, <= 100 [m/rad]"});
  }
}

}  // namespace

std::vector<FieldIssue> validate(const ChainDescription& chain, const TeleopControllerConfig& c) {
  std::vector<FieldIssue> out;
  const double rate_hz = c.loop.rate_hz;
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    out.push_back({"loop.rate_hz", "'" + format_number(rate_hz) +
                                       "' is not allowed; allowed: finite and > 0 [Hz]"});
    return out;  // every gain rule below is relative to the period
  }
  const double period_s = c.nominal_period_s();
  if (!(c.max_dt_s >= period_s) || !std::isfinite(c.max_dt_s)) {
    out.push_back({"max_dt_s", "'" + format_number(c.max_dt_s) +
                                   "' is not allowed; allowed: finite and >= nominal_period_s (" +
                                   format_number(period_s) + " s)"});
  }
  const ControllerWorkspace& box = c.slave.workspace;
  for (int i = 0; i < 3; ++i) {
    const std::string axis = "[" + std::to_string(i) + "]";
    if (!std::isfinite(c.mapping.k[i]) || !(c.mapping.k[i] > 0.0)) {
      out.push_back({"mapping.k" + axis, "'" + format_number(c.mapping.k[i]) +
                                             "' is not allowed; allowed: finite and > 0"});
    }
    if (!std::isfinite(box.min_m[i]) || !std::isfinite(box.max_m[i]) ||
        !(box.min_m[i] < box.max_m[i])) {
      out.push_back({"slave.workspace.min_m" + axis,
                     "must be < max_m" + axis + ", both finite [m] (got " +
                         format_number(box.min_m[i]) + " >= " + format_number(box.max_m[i]) + ")"});
    }
  }
  const Matrix3& r = c.mapping.registration;
  if (!r.allFinite() || !(r.transpose() * r).isApprox(Matrix3::Identity(), 1e-6) ||
      r.determinant() < 0.0) {
    out.push_back(
        {"mapping.registration", "must be a proper rotation matrix (orthonormal, det = +1)"});
  }
  gain_issues(c, out);
  append_prefixed(out, "filters.master.", validate(c.filters.master, rate_hz));
  append_prefixed(out, "filters.slave.", validate(c.filters.slave, rate_hz));
  ik_issues(c.slave.ik, out);
  append_prefixed(out, "safety.", TipSpeedLimiter::validate(c.safety.max_tip_speed_m_s));
  append_prefixed(out, "mapping.latency_compensation.",
                  validate(c.mapping.latency_compensation, period_s));
  if (chain.joints.size() == static_cast<std::size_t>(kSlaveJoints)) {
    limit_issues(chain, c, out);
  }
  if (box.min_m.allFinite() && box.max_m.allFinite()) {
    append_prefixed(out, "fixtures.", validate(c.fixtures, box.min_m, box.max_m));
  }
  return out;
}

namespace {

/// `config` when it passes validate() against `chain`; throws naming every bad field otherwise.
const TeleopControllerConfig& validated(const ChainDescription& chain,
                                        const TeleopControllerConfig& config) {
  const std::vector<FieldIssue> issues = validate(chain, config);
  if (!issues.empty()) {
    throw ParameterError("teleop controller config: " + describe(issues));
  }
  return config;
}

}  // namespace

// chain_ validates the chain first (SerialChain throws); config_ is then checked in one pass, so
// the members built from it below cannot throw.
TeleopController::TeleopController(const ChainDescription& chain,
                                   const TeleopControllerConfig& config)
    : chain_(chain),
      config_(validated(chain, config)),
      limits_(merge_limits(chain_, config_)),
      ik_(config_.slave.ik.damping_max_m, config_.slave.ik.manipulability_threshold),
      priority_ik_(PriorityIkConfig{config_.slave.ik.damping_max_m,
                                    config_.slave.ik.singular_value_threshold}),
      tip_limiter_(config_.safety.max_tip_speed_m_s),
      master_filter_(config_.filters.master, config_.loop.rate_hz),
      slave_filter_(config_.filters.slave, config_.loop.rate_hz),
      tracker_(std::exp(-2.0 * std::numbers::pi *
                        config_.mapping.latency_compensation.tracker_bandwidth_hz *
                        config_.nominal_period_s())),
      predictor_(config_.mapping.latency_compensation, config_.nominal_period_s()),
      fixtures_(config_.slave.workspace.min_m, config_.slave.workspace.max_m) {
  (void)fixtures_.configure(config_.fixtures);  // validated above
  JointVector mid = 0.5 * (limits_.position_min + limits_.position_max);
  reset(mid);
}

}  // namespace teleop::control
