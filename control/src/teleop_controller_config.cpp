// TeleopController construction: validation of the configuration against the chain.
#include <cmath>
#include <stdexcept>
#include <string>

#include "teleop/control/teleop_controller.hpp"

namespace teleop::control {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("teleop controller config: " + what);
}

std::string joint_field(const char* field, int i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

JointLimits merge_limits(const SerialChain& chain, const TeleopControllerConfig& c) {
  JointLimits l;
  l.position_min = c.position_min.value_or(chain.position_min());
  l.position_max = c.position_max.value_or(chain.position_max());
  l.velocity_max = c.velocity_limits.value_or(chain.velocity_max());
  l.max_increment = c.max_increment;
  for (int i = 0; i < kSlaveJoints; ++i) {
    if (!std::isfinite(l.velocity_max[i]) || !(l.velocity_max[i] > 0.0) ||
        l.velocity_max[i] > chain.velocity_max()[i]) {
      fail(joint_field("velocity_limits", i) + " = " + std::to_string(l.velocity_max[i]) +
           " must be > 0 and <= the chain's max_velocity " +
           std::to_string(chain.velocity_max()[i]));
    }
    if (!std::isfinite(l.position_min[i]) || l.position_min[i] < chain.position_min()[i]) {
      fail(joint_field("position_min", i) + " = " + std::to_string(l.position_min[i]) +
           " must be finite and >= the chain's min " + std::to_string(chain.position_min()[i]));
    }
    if (!std::isfinite(l.position_max[i]) || l.position_max[i] > chain.position_max()[i]) {
      fail(joint_field("position_max", i) + " = " + std::to_string(l.position_max[i]) +
           " must be finite and <= the chain's max " + std::to_string(chain.position_max()[i]));
    }
    if (!(l.position_min[i] < l.position_max[i])) {
      fail(joint_field("position_min", i) + " must be < " + joint_field("position_max", i));
    }
    if (!std::isfinite(l.max_increment[i]) || !(l.max_increment[i] > 0.0)) {
      fail(joint_field("max_increment", i) + " must be finite and > 0, got " +
           std::to_string(l.max_increment[i]));
    }
  }
  return l;
}

const TeleopControllerConfig& validated(const TeleopControllerConfig& c) {
  if (!(c.nominal_period_s > 0.0) || !std::isfinite(c.nominal_period_s)) {
    fail("nominal_period_s must be > 0 [s]");
  }
  if (!(c.max_dt_s >= c.nominal_period_s) || !std::isfinite(c.max_dt_s)) {
    fail("max_dt_s must be finite and >= nominal_period_s [s]");
  }
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(c.scale[i]) || !(c.scale[i] > 0.0)) {
      fail("scale[" + std::to_string(i) + "] must be finite and > 0, got " +
           std::to_string(c.scale[i]));
    }
    if (!std::isfinite(c.workspace_min[i]) || !std::isfinite(c.workspace_max[i]) ||
        !(c.workspace_min[i] < c.workspace_max[i])) {
      fail("workspace_min[" + std::to_string(i) + "] must be < workspace_max[" + std::to_string(i) +
           "], both finite [m]");
    }
  }
  const Matrix3& r = c.registration;
  if (!r.allFinite() || !(r.transpose() * r).isApprox(Matrix3::Identity(), 1e-6) ||
      r.determinant() < 0.0) {
    fail("registration must be a proper rotation matrix (orthonormal, det = +1)");
  }
  if (!std::isfinite(c.kp) || c.kp < 0.0) {
    fail("kp must be finite and >= 0, got " + std::to_string(c.kp));
  }
  if (!std::isfinite(c.kd) || !(c.kd > 0.0)) {
    fail("kd must be finite and > 0, got " + std::to_string(c.kd));
  }
  // Discrete error dynamics e[k+1] = (1 - Kp/Kd T) e[k]: stable iff 0 <= Kp/Kd T < 2.
  if (!(c.kp / c.kd * c.nominal_period_s < 2.0)) {
    fail("kp/kd * nominal_period_s = " + std::to_string(c.kp / c.kd * c.nominal_period_s) +
         " must be < 2 (discrete error pole 1 - Kp/Kd*T outside the unit circle)");
  }
  if (!std::isfinite(c.orientation_gain) || c.orientation_gain < 0.0 ||
      !(c.orientation_gain * c.nominal_period_s < 2.0)) {
    fail("orientation_gain must be >= 0 with orientation_gain * nominal_period_s < 2, got " +
         std::to_string(c.orientation_gain));
  }
  return c;
}

template <int N>
VectorFilter<N> make_filter(const FilterConfig& f, const char* field) {
  try {
    return VectorFilter<N>(f);
  } catch (const std::invalid_argument& e) {
    fail(std::string(field) + "." + e.what());
  }
}

DampedLeastSquares make_ik(const TeleopControllerConfig& c) {
  try {
    return {c.ik_damping_max, c.manipulability_threshold};
  } catch (const std::invalid_argument& e) {
    fail(e.what());
  }
}

TipSpeedLimiter make_tip_limiter(const TeleopControllerConfig& c) {
  try {
    return TipSpeedLimiter(c.max_tip_speed_m_s);
  } catch (const std::invalid_argument& e) {
    fail(std::string("max_tip_speed_m_s: ") + e.what());
  }
}

}  // namespace

TeleopController::TeleopController(const ChainDescription& chain,
                                   const TeleopControllerConfig& config)
    : chain_(chain),
      config_(validated(config)),
      limits_(merge_limits(chain_, config_)),
      ik_(make_ik(config_)),
      tip_limiter_(make_tip_limiter(config_)),
      master_filter_(make_filter<3>(config_.master_filter, "master_filter")),
      slave_filter_(make_filter<kSlaveJoints>(config_.slave_filter, "slave_filter")) {
  JointVector mid = 0.5 * (limits_.position_min + limits_.position_max);
  reset(mid);
}

}  // namespace teleop::control
