// TeleopController construction: the rules of the configuration against the chain (validate(),
// also used by the configuration loader) and the constructor that throws with them.
#include <cmath>
#include <numbers>
#include <string>

#include "teleop/core/number_text.hpp"
#include "teleop/control/parameter_error.hpp"
#include "teleop/control/teleop_controller.hpp"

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
  l.max_increment = c.max_increment;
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
    if (!std::isfinite(c.max_increment[i]) || !(c.max_increment[i] > 0.0)) {
      out.push_back({joint_field("max_increment", i), "'" + format_number(c.max_increment[i]) +
                                                          "' is not allowed; allowed: finite and "
                                                          "> 0 [rad|m per cycle]"});
    }
  }
}

void gain_issues(const TeleopControllerConfig& c, std::vector<FieldIssue>& out) {
  const double t = c.nominal_period_s;
  if (!std::isfinite(c.kp) || c.kp < 0.0) {
    out.push_back({"kp", "'" + format_number(c.kp) + "' is not allowed; allowed: finite and >= 0"});
  }
  if (!std::isfinite(c.kd) || !(c.kd > 0.0)) {
    out.push_back(
        {"kd", "'" + format_number(c.kd) + "' is not allowed; allowed: finite and > 0 [s]"});
  } else if (std::isfinite(c.kp) && c.kp >= 0.0 && !(c.kp / c.kd * t < 2.0)) {
    // Discrete error dynamics e[k+1] = (1 - Kp/Kd T) e[k]: stable iff 0 <= Kp/Kd T < 2.
    out.push_back({"kp", "kp/kd * nominal_period_s = " + format_number(c.kp / c.kd * t) +
                             " must be < 2 (discrete error pole 1 - Kp/Kd*T outside the unit "
                             "circle); allowed: kp < 2 * kd / nominal_period_s = " +
                             format_number(2.0 * c.kd / t) + " (kd = " + format_number(c.kd) +
                             " s, nominal_period_s = " + format_number(t) + " s)"});
  }
  if (!std::isfinite(c.orientation_gain) || c.orientation_gain < 0.0 ||
      !(c.orientation_gain * t < 2.0)) {
    out.push_back({"orientation_gain", "'" + format_number(c.orientation_gain) +
                                           "' is not allowed; allowed: >= 0 and < 2 / "
                                           "nominal_period_s = " +
                                           format_number(2.0 / t) + " [1/s]"});
  }
}

}  // namespace

std::vector<FieldIssue> validate(const ChainDescription& chain, const TeleopControllerConfig& c) {
  std::vector<FieldIssue> out;
  if (!(c.nominal_period_s > 0.0) || !std::isfinite(c.nominal_period_s)) {
    out.push_back({"nominal_period_s", "'" + format_number(c.nominal_period_s) +
                                           "' is not allowed; allowed: finite and > 0 [s]"});
    return out;  // every gain rule below is relative to the period
  }
  if (!(c.max_dt_s >= c.nominal_period_s) || !std::isfinite(c.max_dt_s)) {
    out.push_back({"max_dt_s", "'" + format_number(c.max_dt_s) +
                                   "' is not allowed; allowed: finite and >= nominal_period_s (" +
                                   format_number(c.nominal_period_s) + " s)"});
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(c.scale[i]) || !(c.scale[i] > 0.0)) {
      out.push_back(
          {"scale[" + std::to_string(i) + "]",
           "'" + format_number(c.scale[i]) + "' is not allowed; allowed: finite and > 0"});
    }
    if (!std::isfinite(c.workspace_min[i]) || !std::isfinite(c.workspace_max[i]) ||
        !(c.workspace_min[i] < c.workspace_max[i])) {
      out.push_back({"workspace_min[" + std::to_string(i) + "]",
                     "must be < workspace_max[" + std::to_string(i) + "], both finite [m] (got " +
                         format_number(c.workspace_min[i]) +
                         " >= " + format_number(c.workspace_max[i]) + ")"});
    }
  }
  const Matrix3& r = c.registration;
  if (!r.allFinite() || !(r.transpose() * r).isApprox(Matrix3::Identity(), 1e-6) ||
      r.determinant() < 0.0) {
    out.push_back({"registration", "must be a proper rotation matrix (orthonormal, det = +1)"});
  }
  gain_issues(c, out);
  append_prefixed(out, "master_filter.", validate(c.master_filter));
  append_prefixed(out, "slave_filter.", validate(c.slave_filter));
  append_prefixed(out, "",
                  DampedLeastSquares::validate(c.ik_damping_max, c.manipulability_threshold));
  PriorityIkConfig pik;
  pik.damping_max = c.ik_damping_max;
  pik.singular_value_threshold = c.singular_value_threshold;
  for (const FieldIssue& issue : validate(pik)) {
    if (issue.field != "ik_damping_max") {  // reported once, by DampedLeastSquares above
      out.push_back(issue);
    }
  }
  if (!std::isfinite(c.orientation_weight) || !(c.orientation_weight > 0.0) ||
      c.orientation_weight > 100.0) {
    out.push_back({"orientation_weight", "'" + format_number(c.orientation_weight) +
                                             "' is not allowed; allowed: > 0, <= 100 [m/rad]"});
  }
  append_prefixed(out, "", TipSpeedLimiter::validate(c.max_tip_speed_m_s));
  append_prefixed(out, "latency_compensation.",
                  validate(c.latency_compensation, c.nominal_period_s));
  if (chain.joints.size() == static_cast<std::size_t>(kSlaveJoints)) {
    limit_issues(chain, c, out);
  }
  if (c.workspace_min.allFinite() && c.workspace_max.allFinite()) {
    append_prefixed(out, "fixtures.", validate(c.fixtures, c.workspace_min, c.workspace_max));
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
      ik_(config_.ik_damping_max, config_.manipulability_threshold),
      priority_ik_(PriorityIkConfig{config_.ik_damping_max, config_.singular_value_threshold}),
      tip_limiter_(config_.max_tip_speed_m_s),
      master_filter_(config_.master_filter),
      slave_filter_(config_.slave_filter),
      tracker_(
          std::exp(-2.0 * std::numbers::pi * config_.latency_compensation.tracker_bandwidth_hz *
                   config_.nominal_period_s)),
      predictor_(config_.latency_compensation, config_.nominal_period_s),
      fixtures_(config_.workspace_min, config_.workspace_max) {
  (void)fixtures_.configure(config_.fixtures);  // validated above
  JointVector mid = 0.5 * (limits_.position_min + limits_.position_max);
  reset(mid);
}

}  // namespace teleop::control
