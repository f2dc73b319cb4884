#pragma once
// One Euro filter (Casiez, Roussel, Vogel, CHI 2012), per axis: a first-order low-pass whose cutoff
// rises with the (low-passed) speed, fc = min_cutoff + beta |dx/dt|, so it smooths jitter at rest
// and lags little during fast motion. Uses the actual dt of each sample.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string>

#include "teleop/control/filter_rules.hpp"

namespace teleop::control {

/// Vector One Euro filter.
template <int N>
class OneEuroFilter {
 public:
  /// Value type.
  using Vec = Eigen::Matrix<double, N, 1>;

  /// `min_cutoff_hz` > 0, `beta` >= 0 [1/unit], `d_cutoff_hz` > 0; throws ParameterError.
  OneEuroFilter(double min_cutoff_hz, double beta, double d_cutoff_hz)
      : min_cutoff_hz_(min_cutoff_hz), beta_(beta), d_cutoff_hz_(d_cutoff_hz) {
    throw_if_invalid("one_euro filter", one_euro_issues(min_cutoff_hz, beta, d_cutoff_hz));
  }

  /// Output `value`, speed estimate zero.
  void reset(const Vec& value) noexcept {
    x_prev_ = value;
    dx_prev_.setZero();
  }

  /// Filters sample `x` taken `dt_s` [s] after the previous one (dt <= 0: output held).
  Vec filter(const Vec& x, double dt_s) noexcept {
    if (!(dt_s > 0.0)) {
      return x_prev_;
    }
    const Vec dx = (x - x_prev_) / dt_s;
    const double ad = alpha(d_cutoff_hz_, dt_s);
    dx_prev_ = dx_prev_ + ad * (dx - dx_prev_);
    for (int i = 0; i < N; ++i) {
      const double fc = min_cutoff_hz_ + beta_ * std::abs(dx_prev_[i]);
      const double a = alpha(fc, dt_s);
      x_prev_[i] += a * (x[i] - x_prev_[i]);
    }
    return x_prev_;
  }

 private:
  static double alpha(double cutoff_hz, double dt_s) noexcept {
    const double tau = 1.0 / (2.0 * std::numbers::pi * cutoff_hz);
    return 1.0 / (1.0 + tau / dt_s);
  }

  double min_cutoff_hz_;
  double beta_;
  double d_cutoff_hz_;
  Vec x_prev_{Vec::Zero()};
  Vec dx_prev_{Vec::Zero()};
};

}  // namespace teleop::control
