#pragma once
// Stage 4 of TeleopController::step(), the fixtures (fixtures.hpp, docs/fixtures.md): the
// reference the hand demands through FixtureSet::shape() plus the capture offset that brings an
// anchor off a fixture onto it, and the shortcuts that skip FixtureSet's work where it cannot act
// (no fixture beyond the workspace box and the point inside the box), bit for bit the same.
// Pure functions (and TeleopController::shaped()); noexcept, allocation-free.
#include "teleop/control/fixtures.hpp"
#include "teleop/control/teleop_controller.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control::detail {

/// Whether `p` lies in the closed box [lo, hi] [m] (false for a NaN coordinate).
[[nodiscard]] inline bool in_box(const Vector3& p, const Vector3& lo, const Vector3& hi) noexcept {
  return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
}

/// `fixtures.shape(x)` [m], bit for bit. Without a fixture beyond the workspace box [lo, hi]
/// (the box `fixtures` was built with) a point inside it is its own shape: that is returned
/// without running shape()'s passes.
[[nodiscard]] inline Vector3 shape_fast(const FixtureSet& fixtures, const Vector3& lo,
                                        const Vector3& hi, const Vector3& x) noexcept {
  if (!fixtures.active() && in_box(x, lo, hi)) {
    return x;
  }
  return fixtures.shape(x);
}

/// `fixtures.admissible(from, to)`, the same way: without a fixture beyond the workspace box a
/// finite `to` inside the box violates nothing (the tolerance is >= 0).
[[nodiscard]] inline bool admissible_fast(const FixtureSet& fixtures, const Vector3& lo,
                                          const Vector3& hi, const Vector3& from,
                                          const Vector3& to) noexcept {
  if (!fixtures.active() && in_box(to, lo, hi)) {
    return true;
  }
  return fixtures.admissible(from, to);
}

/// Moves the capture offset `offset` [m] toward zero by `step` [m] (its length shrinks by
/// step, never past zero). A zero offset stays as it is (the common case: no work).
inline void decay_capture_offset(Vector3& offset, double step) noexcept {
  if ((offset.array() == 0.0).all()) {
    return;
  }
  const double n = offset.norm();
  offset *= n > step ? 1.0 - step / n : 0.0;
}

/// The reference points of one step in slave units [m, base frame], before the fixtures.
struct ReferencePoints {
  Vector3 prev{Vector3::Zero()};  ///< r_k-1: the reference at the start of the period
  Vector3 pd{Vector3::Zero()};    ///< r_pd,k-1: the reference the PD error compares with
  bool pd_is_prev{true};          ///< r_pd,k-1 is r_k-1 (commanded feedback): shaped once
  Vector3 now{Vector3::Zero()};   ///< r_k: the reference at the end of the period
};

/// The same through the fixtures: S(r) = shape(r) + capture offset [m, base frame].
struct ShapedReference {
  Vector3 prev{Vector3::Zero()};     ///< S(r_k-1)
  Vector3 pd{Vector3::Zero()};       ///< S(r_pd,k-1)
  Vector3 now_raw{Vector3::Zero()};  ///< shape(r_k), without the capture offset
  Vector3 now{Vector3::Zero()};      ///< S(r_k)
  bool limited{false};               ///< a fixture moved r_k (StepFlags::fixture_limited)
};

/// Stage 4 on `r`: S(r_k-1) and S(r_pd,k-1) with the capture offset `capture_offset` [m] of the
/// start of the period, which then decays by `capture_step` [m] (capture speed x period), and
/// S(r_k) with the decayed one. `anchor_tip` (non-null at an anchoring step) is the slave tip at
/// the anchor [m]: the capture offset is set to its distance from its own shape first, so that
/// the anchoring step holds and a tip off a fixture is brought onto it at the capture speed.
/// `lo`, `hi`: the workspace box of `fixtures` [m].
[[nodiscard]] inline ShapedReference shape_references(const FixtureSet& fixtures, const Vector3& lo,
                                                      const Vector3& hi, const ReferencePoints& r,
                                                      const Vector3* anchor_tip,
                                                      double capture_step,
                                                      Vector3& capture_offset) noexcept {
  // The reference the hand demands, r, becomes S(r) = shape(r) + o, where o brings an anchor off
  // a fixture onto it at the capture speed. Where no fixture acts S(r) = r.
  if (anchor_tip != nullptr) {
    capture_offset = *anchor_tip - shape_fast(fixtures, lo, hi, *anchor_tip);
  }
  ShapedReference s;
  s.prev = shape_fast(fixtures, lo, hi, r.prev) + capture_offset;
  s.pd = r.pd_is_prev ? s.prev : Vector3(shape_fast(fixtures, lo, hi, r.pd) + capture_offset);
  decay_capture_offset(capture_offset, capture_step);
  s.now_raw = shape_fast(fixtures, lo, hi, r.now);
  s.limited = (s.now_raw - r.now).squaredNorm() > 1e-24;
  s.now = s.now_raw + capture_offset;
  return s;
}

}  // namespace teleop::control::detail

namespace teleop::control {

inline Vector3 TeleopController::shaped(const Vector3& x) const noexcept {
  return detail::shape_fast(fixtures_, config_.slave.workspace.min_m, config_.slave.workspace.max_m,
                            x) +
         capture_offset_;
}

}  // namespace teleop::control
