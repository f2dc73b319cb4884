#pragma once
// Stage 2 of TeleopController::step(), the anchor (clutch, increment control): the refinement of
// the master anchor by the tremor canceller's fixed-point smoother. Pure function; noexcept.
#include <cmath>

#include "teleop/core/types.hpp"

namespace teleop::control::detail {

/// The refined master anchor [m]: `seed` (the filtered master at the anchoring step) moved to
/// `smoothed` (the smoother's estimate of the voluntary master at that instant), by at most
/// `max_m` [m] (the direction kept); `seed` itself when the move is not finite.
[[nodiscard]] inline Vector3 refined_anchor(const Vector3& seed, const Vector3& smoothed,
                                            double max_m) noexcept {
  Vector3 d = smoothed - seed;
  const double n = d.norm();
  if (!std::isfinite(n)) {
    d.setZero();
  } else if (n > max_m) {
    d *= max_m / n;
  }
  return seed + d;
}

}  // namespace teleop::control::detail
