// PriorityIk: tip-first task-priority IK with the joint limits inside the solver (priority_ik.hpp).
#include "teleop/control/priority_ik.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "teleop/control/filter_rules.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {
namespace {

using Matrix36 = Eigen::Matrix<double, 3, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

/// How far outside the box a candidate may lie (rounding of b + s a) [rad|m].
constexpr double kBoxTolerance = 1e-12;
/// Singular values below this fraction of the largest are treated as zero (rank cut-off).
constexpr double kRankCutoff = 1e-7;
/// A task met to this fraction of its demand counts as met (not limited).
constexpr double kResidualTolerance = 1e-9;
/// The primary's achieved motion must be kept to this (relative) by the secondary task.
constexpr double kEqualityTolerance = 1e-9;

/// Pseudo-inverse of `m` (3x6) through the eigen-decomposition of m m^T = U S^2 U^T:
/// m^# = m^T U diag(g) U^T, g_i = 1 / (s_i^2 + lambda_i^2), lambda_i^2 = lambda_max^2 (1 -
/// (s_i / s0)^2) below s0 (0 above), g_i = 0 below the rank cut-off. `min_sigma` and `damped`
/// report the smallest singular value and whether any was damped.
Matrix63 filtered_pinv(const Matrix36& m, double lambda_max, double sigma0, double& min_sigma,
                       bool& damped) noexcept {
  const Eigen::SelfAdjointEigenSolver<Matrix3> es(m * m.transpose());
  const Vector3 ev = es.eigenvalues().cwiseMax(0.0);
  const double cutoff = kRankCutoff * kRankCutoff * std::max(ev.maxCoeff(), 1e-300);
  Vector3 g = Vector3::Zero();
  min_sigma = std::sqrt(ev.minCoeff());
  damped = false;
  for (int i = 0; i < 3; ++i) {
    const double s2 = ev[i];
    double lambda2 = 0.0;
    if (s2 <= cutoff) {
      damped = damped || sigma0 > 0.0;  // a zero singular value: that direction is not solved
      continue;
    }
    if (sigma0 > 0.0 && s2 < sigma0 * sigma0) {
      lambda2 = lambda_max * lambda_max * (1.0 - s2 / (sigma0 * sigma0));
      damped = damped || lambda2 > 0.0;
    }
    g[i] = 1.0 / (s2 + lambda2);
  }
  return m.transpose() * es.eigenvectors() * g.asDiagonal() * es.eigenvectors().transpose();
}

/// Inverse of `a` by Gauss-Jordan elimination with partial pivoting, done as column operations on
/// a^T so that each one runs down a contiguous column (inv(a) = inv(a^T)^T). Eigen's
/// PartialPivLU::inverse() takes its blocked general-size path for 6x6: 2.5x slower, a fifth of
/// the whole control step. Returns |det a|; 0 (and `inv` unspecified) when a pivot is exactly 0.
double invert(const Matrix6& a, Matrix6& inv) noexcept {
  Matrix6 m = a.transpose();
  Matrix6 x = Matrix6::Identity();
  double det = 1.0;
  for (int c = 0; c < 6; ++c) {
    int p = c;
    for (int r = c + 1; r < 6; ++r) {
      if (std::abs(m(c, r)) > std::abs(m(c, p))) {
        p = r;
      }
    }
    const double pivot = m(c, p);
    if (pivot == 0.0) {
      return 0.0;
    }
    if (p != c) {
      m.col(p).swap(m.col(c));
      x.col(p).swap(x.col(c));
    }
    det *= pivot;
    const double scale = 1.0 / pivot;
    m.col(c) *= scale;
    x.col(c) *= scale;
    // Entries 0..c of m's column c are e_c now, so only its tail below c changes the others.
    const int tail = 5 - c;
    for (int r = 0; r < 6; ++r) {
      if (r != c) {
        const double f = m(c, r);
        m.col(r).tail(tail) -= f * m.col(c).tail(tail);
        m(c, r) = 0.0;
        x.col(r) -= f * x.col(c);
      }
    }
  }
  inv = x.transpose();
  return std::abs(det);
}

/// Undamped pseudo-inverse (rank cut-off only).
Matrix63 exact_pinv(const Matrix36& m) noexcept {
  double unused_sigma = 0.0;
  bool unused_damped = false;
  return filtered_pinv(m, 0.0, 0.0, unused_sigma, unused_damped);
}

/// The largest s in [0, 1] with b + s a inside the box, and the joint that bounds it.
struct Scaling {
  double s{1.0};
  int joint{-1};      ///< the joint whose bound limits s (or that is infeasible at every s)
  bool upper{false};  ///< ... at its upper bound
  bool feasible{true};
};

/// The violation of the box by `x` at joint i (> 0: outside) and the side.
double violation(const JointVector& x, const JointStepBounds& box, int i, bool& upper) noexcept {
  const double over = x[i] - box.upper[i];
  const double under = box.lower[i] - x[i];
  upper = over > under;
  return std::max(over, under);
}

Scaling task_scaling(const JointVector& a, const JointVector& b, const JointStepBounds& box,
                     const JointVector& free) noexcept {
  Scaling out;
  double s_lo = 0.0;
  double s_up = 1.0;
  for (int i = 0; i < kSlaveJoints; ++i) {
    const double lo = box.lower[i] - kBoxTolerance;
    const double hi = box.upper[i] + kBoxTolerance;
    if (std::abs(a[i]) < 1e-300) {
      if (b[i] < lo || b[i] > hi) {
        out.feasible = false;
      }
      continue;
    }
    const double to_hi = (hi - b[i]) / a[i];
    const double to_lo = (lo - b[i]) / a[i];
    const double smax = a[i] > 0.0 ? to_hi : to_lo;
    const double smin = a[i] > 0.0 ? to_lo : to_hi;
    s_lo = std::max(s_lo, smin);
    if (smax < s_up) {
      s_up = smax;
      out.joint = i;
      out.upper = a[i] > 0.0;
    }
  }
  if (s_lo > s_up || s_up < 0.0) {
    out.feasible = false;
  }
  out.s = std::clamp(s_up, 0.0, 1.0);
  if (!out.feasible) {
    // No fraction of the task fits with this set: the joint to fix is the free one furthest out
    // of its box at the full task (or, if none is, without the task).
    out.joint = -1;
    for (const JointVector& x : {JointVector(b + a), b}) {
      double worst = kBoxTolerance;
      for (int i = 0; i < kSlaveJoints; ++i) {
        bool up = false;
        const double v = violation(x, box, i, up);
        if (free[i] > 0.0 && v > worst) {
          worst = v;
          out.joint = i;
          out.upper = up;
        }
      }
      if (out.joint >= 0) {
        break;
      }
    }
  }
  return out;
}

/// One level of the SNS: the task J dq = dx (3 rows), optionally holding A dq = A dq_prev.
struct Level {
  JointVector dq{JointVector::Zero()};
  TaskOutcome outcome;
  double min_sigma{0.0};
  bool damped{false};
};

Level solve_level(const Matrix36& j, const Vector3& dx, const Matrix36* a_eq,
                  const JointVector& fallback, const JointStepBounds& box,
                  const PriorityIkConfig& cfg) noexcept {
  Level best;
  best.dq = fallback;
  best.outcome.scale = 0.0;
  best.outcome.residual = (j * fallback - dx).norm();
  JointVector free = JointVector::Ones();
  JointVector fixed = JointVector::Zero();
  bool first = true;
  for (int iter = 0; iter <= kSlaveJoints; ++iter) {
    const Matrix6 w = free.asDiagonal();
    JointVector p = fixed;
    Matrix6 n = w;
    if (a_eq != nullptr) {
      const Matrix36 af = *a_eq * w;
      const Matrix63 af_pinv = exact_pinv(af);
      const Vector3 c = *a_eq * (fallback - fixed);
      const JointVector part = af_pinv * c;
      if ((af * part - c).norm() > kEqualityTolerance * (1.0 + c.norm())) {
        break;  // the remaining joints cannot keep the primary's motion: no further saturation
      }
      p += w * part;
      n = w * (Matrix6::Identity() - af_pinv * af) * w;
    }
    const Matrix36 jn = j * n;
    double min_sigma = 0.0;
    bool damped = false;
    const Matrix63 jn_pinv =
        filtered_pinv(jn, cfg.damping_max, cfg.singular_value_threshold, min_sigma, damped);
    if (first) {
      best.min_sigma = min_sigma;
    }
    const JointVector a = n * (jn_pinv * dx);
    const JointVector b = p - n * (jn_pinv * (j * p));
    const Scaling sc = task_scaling(a, b, box, free);
    if (sc.feasible && a.allFinite() && b.allFinite()) {
      const JointVector cand = b + sc.s * a;
      const double r = (j * cand - dx).norm();
      if (r < best.outcome.residual || (first && r <= best.outcome.residual)) {
        best.dq = cand;
        best.outcome.residual = r;
        best.outcome.scale = sc.s;
        best.damped = damped;  // the chosen candidate's pseudo-inverse
      }
      if (sc.s >= 1.0) {
        break;  // the whole task fits with this set of joints
      }
    }
    best.outcome.limited = true;
    if (sc.joint < 0 || free[sc.joint] == 0.0) {
      break;
    }
    if (best.outcome.limit_joint < 0) {  // the first joint that limited the task
      best.outcome.limit_joint = sc.joint;
      best.outcome.limit_upper = sc.upper;
      const auto k = static_cast<std::size_t>(sc.joint);
      best.outcome.limit_position = sc.upper ? box.upper_is_position[k] : box.lower_is_position[k];
    }
    free[sc.joint] = 0.0;
    fixed[sc.joint] = sc.upper ? box.upper[sc.joint] : box.lower[sc.joint];
    first = false;
    if (free.sum() == 0.0) {
      break;
    }
  }
  // The candidate is inside the box up to rounding: put it inside exactly.
  best.dq = best.dq.cwiseMax(box.lower).cwiseMin(box.upper);
  // Limited means the task did not get its demand; a joint saturated while the others still met
  // it in full (re-distribution) is not.
  const bool met =
      best.outcome.scale >= 1.0 && best.outcome.residual <= kResidualTolerance * dx.norm() + 1e-15;
  if (met) {
    best.outcome.limited = false;
    best.outcome.limit_joint = -1;
  }
  return best;
}

}  // namespace

JointStepBounds step_bounds(const JointLimits& limits, const JointVector& q, double dt_s) noexcept {
  JointStepBounds b;
  for (int i = 0; i < kSlaveJoints; ++i) {
    const double step = std::min(limits.velocity_max[i] * dt_s, limits.max_increment[i]);
    const double to_min = limits.position_min[i] - q[i];
    const double to_max = limits.position_max[i] - q[i];
    b.lower[i] = std::min(0.0, std::max(-step, to_min));
    b.upper[i] = std::max(0.0, std::min(step, to_max));
    b.lower_is_position[i] = to_min >= -step;
    b.upper_is_position[i] = to_max <= step;
    if (!std::isfinite(b.lower[i]) || !std::isfinite(b.upper[i])) {
      b.lower[i] = 0.0;
      b.upper[i] = 0.0;
    }
  }
  return b;
}

std::vector<FieldIssue> validate(const PriorityIkConfig& c) {
  std::vector<FieldIssue> out;
  if (!std::isfinite(c.damping_max) || c.damping_max < 0.0) {
    out.push_back({"damping_max_m", "'" + format_number(c.damping_max) +
                                        "' is not allowed; allowed: finite and >= 0"});
  }
  if (!std::isfinite(c.singular_value_threshold) || c.singular_value_threshold < 0.0) {
    out.push_back({"singular_value_threshold",
                   "'" + format_number(c.singular_value_threshold) +
                       "' is not allowed; allowed: finite and >= 0 (0 disables the damping)"});
  }
  return out;
}

PriorityIk::PriorityIk(const PriorityIkConfig& config) : config_(config) {
  throw_if_invalid("priority IK", validate(config));
}

PriorityIkResult PriorityIk::solve(const Matrix6& jac, const Vector6& dx,
                                   const JointStepBounds& bounds) const noexcept {
  PriorityIkResult r;
  if (!jac.allFinite() || !dx.allFinite()) {
    r.tip.limited = true;
    r.orientation.limited = true;
    r.tip.scale = 0.0;
    r.orientation.scale = 0.0;
    return r;
  }
  // Fast path: with J invertible and every singular value of J at or above the threshold (so of
  // J1 and of J2 on J1's null space too: |J2 v| = |J v| >= sigma_min(J) for J1 v = 0), both tasks
  // are met exactly and undamped by J^-1 dx; if that lies inside the box it is the solution.
  // sigma_min(J) >= 1 / |J^-1|_F (the Frobenius norm bounds the spectral one).
  Matrix6 inv;
  r.manipulability = invert(jac, inv);
  if (r.manipulability > 0.0 && inv.allFinite()) {
    const double sigma_bound = 1.0 / inv.norm();
    if (std::isfinite(sigma_bound) && sigma_bound >= config_.singular_value_threshold) {
      const JointVector exact = inv * dx;
      if ((exact.array() >= bounds.lower.array()).all() &&
          (exact.array() <= bounds.upper.array()).all()) {
        r.dq = exact;
        r.min_singular_value = sigma_bound;
        return r;
      }
    }
  }
  const Matrix36 j1 = jac.topRows<3>();
  const Matrix36 j2 = jac.bottomRows<3>();
  const Level tip = solve_level(j1, dx.head<3>(), nullptr, JointVector::Zero(), bounds, config_);
  const Level orient = solve_level(j2, dx.tail<3>(), &j1, tip.dq, bounds, config_);
  r.dq = orient.dq;
  r.tip = tip.outcome;
  r.tip.residual = (j1 * r.dq - dx.head<3>()).norm();
  r.orientation = orient.outcome;
  r.orientation.residual = (j2 * r.dq - dx.tail<3>()).norm();
  r.min_singular_value = tip.min_sigma;
  r.damped = tip.damped || orient.damped;
  return r;
}

PriorityIkResult PriorityIk::solve_tip_only(const Matrix6& jac, const Vector3& dp,
                                            const JointStepBounds& bounds) const noexcept {
  PriorityIkResult r;
  if (!jac.allFinite() || !dp.allFinite()) {
    r.tip.limited = true;
    r.tip.scale = 0.0;
    return r;
  }
  const Matrix36 j1 = jac.topRows<3>();
  const Level tip = solve_level(j1, dp, nullptr, JointVector::Zero(), bounds, config_);
  r.dq = tip.dq;
  r.tip = tip.outcome;
  r.min_singular_value = tip.min_sigma;
  r.damped = tip.damped;
  return r;
}

}  // namespace teleop::control
