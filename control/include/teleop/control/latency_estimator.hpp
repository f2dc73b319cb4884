#pragma once
// Online identification of the servo latency: the delay between the joint command sent to the
// drives and the joint position they report. For every candidate delay d = 0..D cycles it keeps
// an exponentially forgotten cost
//   J_d = sum_k w_k |e_d,k - mean_w(e_d)|^2,   e_d,k = measured_k - commanded_(k-d)
// (the per-joint weighted mean is removed, so a constant tracking offset such as gravity sag does
// not bias the delay), accumulated only on cycles where some commanded joint moves. The latency is
// the minimum of J over d, refined to fractional cycles by the parabola through J_(d*-1), J_d*,
// J_(d*+1) (exact for a ramp). Per update: O((D + 1) * 6) flops, no allocation, noexcept.
// Equations, parameters and limits: docs/control.md "Servo latency identification".
#include <cstddef>
#include <vector>

#include "teleop/core/field_issue.hpp"
#include "teleop/core/types.hpp"

namespace teleop::control {

/// Parameters of a LatencyEstimator.
struct LatencyEstimatorConfig {
  double sample_period_s{0.001};  ///< period between update() calls [s]
  int max_delay_cycles{30};       ///< candidate delays 0..max_delay_cycles [cycles], 2..256
  double window_s{2.0};           ///< forgetting time constant of the costs [s]
  double min_joint_speed{0.005};  ///< [rad/s | m/s] a cycle counts only if some commanded joint
                                  ///< moves at least this fast
  double min_excitation_s{0.3};   ///< the estimate is valid after this much (forgetting-weighted)
                                  ///< moving time [s]
};

/// The rules of `config` (fields named as in LatencyEstimatorConfig); empty when it can be built.
std::vector<FieldIssue> validate(const LatencyEstimatorConfig& config);

/// Result of a LatencyEstimator.
struct LatencyEstimate {
  bool valid{false};         ///< enough excitation and an interior, well-defined minimum
  double latency_s{0.0};     ///< identified latency [s] (fractional cycles); a best guess if !valid
  double residual_rms{0.0};  ///< rms |measured - commanded delayed by latency| at the minimum
                             ///< [rad|m] (offset removed)
  double excitation_s{0.0};  ///< forgetting-weighted moving time so far [s]
};

/// Identifies measured(t) ~ commanded(t - latency) online, one update() per control cycle.
class LatencyEstimator {
 public:
  /// A minimum counts as well defined only if J_d* <= kMaxMinimumRatio * max_d J_d (the best
  /// delay explains at least 3/4 of the mismatch of the worst one).
  static constexpr double kMaxMinimumRatio = 0.25;
  /// The costs must spread by more than this fraction of the largest sum of squared errors (well
  /// above the rounding of the offset removal), else no delay is preferred.
  static constexpr double kResolution = 1e-9;

  /// Throws ParameterError naming the bad field; allocates its buffers here (and only here).
  explicit LatencyEstimator(const LatencyEstimatorConfig& config);

  /// Forgets the command history and every cost (excitation back to 0).
  void reset() noexcept;

  /// `commanded`: the joint command sent at this instant; `measured`: the slave's joint position
  /// at the same instant [rad|m]. Call once per sample period, also when a sample is bad: a
  /// non-finite `commanded` advances the history as a gap (the costs pause until
  /// max_delay_cycles + 1 finite commands follow, so the time alignment is kept); a non-finite
  /// `measured` only skips the cost update. Cycles where no commanded joint moves at
  /// min_joint_speed leave the costs (and the excitation) unchanged: rest does not forget.
  void update(const JointVector& commanded, const JointVector& measured) noexcept;

  /// The current estimate (O((D + 1) * 6) flops).
  [[nodiscard]] LatencyEstimate estimate() const noexcept;

  /// The configuration in use.
  [[nodiscard]] const LatencyEstimatorConfig& config() const noexcept { return config_; }

 private:
  /// Forgotten sums of one candidate delay.
  struct Candidate {
    JointVector sum_error{JointVector::Zero()};  ///< sum w e_d [rad|m]
    double sum_squared{0.0};                     ///< sum w |e_d|^2 [rad^2|m^2]
  };
  void clear_costs() noexcept;

  LatencyEstimatorConfig config_;
  double forgetting_;                  // lambda = exp(-T / window) per moving cycle
  double min_step_;                    // min_joint_speed * T [rad|m per cycle]
  std::vector<JointVector> history_;   // ring of the last D + 1 commands
  std::vector<Candidate> candidates_;  // index d = delay [cycles]
  std::size_t newest_{0};              // index of the newest command in history_
  std::size_t finite_run_{0};          // consecutive finite commands stored (saturates at D + 1)
  double weight_{0.0};                 // sum w over the moving cycles (the excitation / T)
};

}  // namespace teleop::control
