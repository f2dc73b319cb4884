// Validation of a ChainDescription, with messages that name the offending field.
#include "teleop/control/chain_description.hpp"

#include <cmath>
#include <string>

#include "teleop/control/parameter_error.hpp"

namespace teleop::control {

namespace {

[[noreturn]] void fail(const std::string& what) {
  throw ParameterError("chain: " + what);
}

void check_transform(const Isometry3& t, const std::string& field) {
  if (!t.matrix().allFinite()) {
    fail(field + " has non-finite entries");
  }
  const Matrix3 r = t.linear();
  if (!(r.transpose() * r).isApprox(Matrix3::Identity(), 1e-9) || r.determinant() < 0.0) {
    fail(field + " rotation is not a proper rotation matrix");
  }
}

}  // namespace

Isometry3 transform_from_xyz_rpy(const Vector3& xyz_m, const Vector3& rpy_rad) noexcept {
  Isometry3 t = Isometry3::Identity();
  t.linear() = (Eigen::AngleAxisd(rpy_rad.z(), Vector3::UnitZ()) *
                Eigen::AngleAxisd(rpy_rad.y(), Vector3::UnitY()) *
                Eigen::AngleAxisd(rpy_rad.x(), Vector3::UnitX()))
                   .toRotationMatrix();
  t.translation() = xyz_m;
  return t;
}

void validate(const ChainDescription& chain) {
  if (chain.convention != "standard_dh") {
    fail("convention '" + chain.convention + "' is not supported (allowed: standard_dh)");
  }
  if (chain.joints.size() != static_cast<std::size_t>(kSlaveJoints)) {
    fail("joints must have exactly " + std::to_string(kSlaveJoints) + " entries, got " +
         std::to_string(chain.joints.size()));
  }
  for (std::size_t i = 0; i < chain.joints.size(); ++i) {
    const DhJoint& j = chain.joints[i];
    const std::string f = "joints[" + std::to_string(i) + "].";
    if (!std::isfinite(j.a_m)) {
      fail(f + "a_m must be finite");
    }
    if (!std::isfinite(j.alpha_rad)) {
      fail(f + "alpha_rad must be finite");
    }
    if (!std::isfinite(j.d_m)) {
      fail(f + "d_m must be finite");
    }
    if (!std::isfinite(j.theta_offset_rad)) {
      fail(f + "theta_offset_rad must be finite");
    }
    if (!std::isfinite(j.min) || !std::isfinite(j.max) || !(j.min < j.max)) {
      fail(f + "min/max must be finite with min < max, got min=" + std::to_string(j.min) +
           " max=" + std::to_string(j.max));
    }
    if (!std::isfinite(j.max_velocity) || !(j.max_velocity > 0.0)) {
      fail(f + "max_velocity must be finite and > 0, got " + std::to_string(j.max_velocity));
    }
  }
  check_transform(chain.base, "base");
  check_transform(chain.tool, "tool");
}

}  // namespace teleop::control
