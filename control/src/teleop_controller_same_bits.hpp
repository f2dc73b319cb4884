#pragma once
// Whether two fixed-size Eigen matrices hold the same bits, coefficient by coefficient (signed
// zeros and NaN payloads included): a result computed from either is then the same, so the step may
// keep or share it instead of computing it again. noexcept, allocation-free.
#include <Eigen/Core>
#include <bit>
#include <cstdint>

namespace teleop::control::detail {

/// `a` and `b` hold the same bits.
template <int Rows, int Cols>
[[nodiscard]] bool same_bits(const Eigen::Matrix<double, Rows, Cols>& a,
                             const Eigen::Matrix<double, Rows, Cols>& b) noexcept {
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (std::bit_cast<std::uint64_t>(a.coeff(i)) != std::bit_cast<std::uint64_t>(b.coeff(i))) {
      return false;
    }
  }
  return true;
}

}  // namespace teleop::control::detail
