#pragma once
// 2nd-order Butterworth low-pass, per axis, designed by the bilinear transform with prewarping so
// that the digital filter is exactly -3 dB at the cutoff:
//   K = tan(pi fc / fs), n = 1 / (1 + sqrt2 K + K^2)
//   b0 = K^2 n, b1 = 2 b0, b2 = b0, a1 = 2 (K^2 - 1) n, a2 = (1 - sqrt2 K + K^2) n
// Realised in transposed direct form II.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <string>

#include "teleop/control/filter_rules.hpp"

namespace teleop::control {

/// Vector 2nd-order Butterworth low-pass for a fixed sample rate.
template <int N>
class ButterworthFilter {
 public:
  /// Value type.
  using Vec = Eigen::Matrix<double, N, 1>;

  /// Cutoff `cutoff_hz` (0 < fc < fs/2) at sample rate `sample_rate_hz`; throws
  /// ParameterError naming the parameter.
  ButterworthFilter(double cutoff_hz, double sample_rate_hz) {
    throw_if_invalid("butterworth filter", butterworth_issues(cutoff_hz, sample_rate_hz));
    const double k = std::tan(std::numbers::pi * cutoff_hz / sample_rate_hz);
    const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
    b0_ = k * k * norm;
    b1_ = 2.0 * b0_;
    b2_ = b0_;
    a1_ = 2.0 * (k * k - 1.0) * norm;
    a2_ = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
    reset(Vec::Zero());
  }

  /// Sets the state to steady output `value`.
  void reset(const Vec& value) noexcept {
    z2_ = (b2_ - a2_) * value;
    z1_ = (b1_ - a1_) * value + z2_;
  }

  /// Filters sample `x`.
  Vec filter(const Vec& x) noexcept {
    Vec y = b0_ * x + z1_;
    z1_ = b1_ * x - a1_ * y + z2_;
    z2_ = b2_ * x - a2_ * y;
    return y;
  }

 private:
  double b0_{1.0};
  double b1_{0.0};
  double b2_{0.0};
  double a1_{0.0};
  double a2_{0.0};
  Vec z1_{Vec::Zero()};
  Vec z2_{Vec::Zero()};
};

}  // namespace teleop::control
