#pragma once
// Moving average of order n (the paper's eq. 10): y_i = (x_i + ... + x_{i-n+1}) / n, per axis.
// O(1) per sample and free of running-sum drift: besides the running sum (add new, subtract oldest)
// it accumulates a fresh sum of the samples written since the ring last wrapped; when the ring
// wraps, that fresh sum is exactly the sum of the window (only additions, n terms) and replaces the
// running sum, so rounding error never accumulates over more than n samples, however long it runs.
#include <Eigen/Core>
#include <cstddef>
#include <string>
#include <vector>

#include "teleop/control/filter_rules.hpp"

namespace teleop::control {

/// Vector moving-average filter of order n (allocates its ring in the constructor only).
template <int N>
class MovingAverageFilter {
 public:
  /// Value type.
  using Vec = Eigen::Matrix<double, N, 1>;

  /// Order `n` >= 1 samples; throws ParameterError otherwise.
  explicit MovingAverageFilter(int n) : ring_(check(n)) { reset(Vec::Zero()); }

  /// Fills the window with `value`: the output is `value` until new samples arrive.
  void reset(const Vec& value) noexcept {
    for (auto& v : ring_) {
      v = value;
    }
    head_ = 0;
    sum_ = value * static_cast<double>(ring_.size());
    fresh_ = Vec::Zero();
  }

  /// Adds sample `x`, returns the mean of the last n samples.
  Vec filter(const Vec& x) noexcept {
    sum_ += x - ring_[head_];
    fresh_ += x;
    ring_[head_] = x;
    if (++head_ == ring_.size()) {
      head_ = 0;
      sum_ = fresh_;  // exact re-summation of the window, O(1)
      fresh_.setZero();
    }
    return sum_ / static_cast<double>(ring_.size());
  }

  /// Order n.
  [[nodiscard]] int order() const noexcept { return static_cast<int>(ring_.size()); }

  /// Group delay [s] at sample period `dt_s`: (n - 1) / 2 samples.
  [[nodiscard]] double delay_s(double dt_s) const noexcept {
    return 0.5 * static_cast<double>(ring_.size() - 1) * dt_s;
  }

 private:
  static std::size_t check(int n) {
    throw_if_invalid("moving_average filter", moving_average_issues(n));
    return static_cast<std::size_t>(n);
  }

  std::vector<Vec> ring_;
  std::size_t head_{0};
  Vec sum_{Vec::Zero()};
  Vec fresh_{Vec::Zero()};
};

}  // namespace teleop::control
