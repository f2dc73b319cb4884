#pragma once
// A filter chosen by configuration (none | moving_average | butterworth | one_euro |
// tremor_canceller), used on the
// master position and on the slave-side joint command. Allocation-free after construction.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "teleop/control/butterworth_filter.hpp"
#include "teleop/control/moving_average_filter.hpp"
#include "teleop/control/one_euro_filter.hpp"
#include "teleop/control/tremor_canceller.hpp"
#include "teleop/core/field_issue.hpp"

namespace teleop::control {

/// Kind of filter (YAML `type`, kFilterKindNames of config_names.hpp).
enum class FilterKind {
  kNone,             ///< pass-through
  kMovingAverage,    ///< eq. (10), MovingAverageConfig
  kButterworth,      ///< 2nd-order low-pass, ButterworthConfig
  kOneEuro,          ///< One Euro, OneEuroConfig
  kTremorCanceller,  ///< adaptive tremor canceller (EKF, tremor_canceller.hpp),
                     ///< TremorCancellerConfig
};

/// `type: moving_average`.
struct MovingAverageConfig {
  int order{15};  ///< n [samples] (paper: 15)
};

/// `type: butterworth` (designed at the filter's sample rate).
struct ButterworthConfig {
  double cutoff_hz{4.0};  ///< -3 dB cutoff [Hz]
};

/// `type: one_euro`.
struct OneEuroConfig {
  double min_cutoff_hz{1.0};  ///< cutoff at rest [Hz]
  /// Speed coefficient [Hz per unit/s]: positions in m, so 20 raises the cutoff by 2 Hz at 0.1 m/s
  /// (-3 dB of tremor 8-12 Hz at 15 ms lag, docs/control.md).
  double beta{20.0};
  double derivative_cutoff_hz{1.0};  ///< cutoff of the speed estimate [Hz]
};

/// One filter (YAML `filters.master:` / `filters.slave:`): its `type` and each kind's own settings.
/// The kinds' structs are bases, so every field is named as its key (`order`, `cutoff_hz`, `beta`,
/// `band_min_hz`, ...); only those of `type` are used (and validated), the others are kept so
/// switching type is one line. The sample rate is the filter's (the loop's), not a setting.
struct FilterConfig : MovingAverageConfig, ButterworthConfig, OneEuroConfig, TremorCancellerConfig {
  FilterKind type{FilterKind::kNone};  ///< which filter
};

/// The tremor canceller's model of `config` at `sample_rate_hz` [Hz].
[[nodiscard]] inline TremorModelConfig tremor_model_config(const FilterConfig& config,
                                                           double sample_rate_hz) noexcept {
  return TremorModelConfig{static_cast<const TremorCancellerConfig&>(config), sample_rate_hz};
}

/// The rules of the settings of `config.type` at `sample_rate_hz` [Hz] (fields named as in
/// FilterConfig, i.e. as the keys; the rate as "sample_rate_hz"); empty when the filter can be
/// built. The VectorFilter constructor throws with these issues.
std::vector<FieldIssue> validate(const FilterConfig& config, double sample_rate_hz);

/// Runtime-selected vector filter.
template <int N>
class VectorFilter {
 public:
  /// Value type.
  using Vec = Eigen::Matrix<double, N, 1>;

  /// Builds the configured filter for samples at `sample_rate_hz` [Hz] (the Butterworth's design
  /// rate and the canceller's model; the others ignore it); throws ParameterError naming the bad
  /// parameter.
  VectorFilter(const FilterConfig& config, double sample_rate_hz) : kind_(config.type) {
    throw_if_invalid("filter", validate(config, sample_rate_hz));
    switch (config.type) {
      case FilterKind::kNone:
        break;
      case FilterKind::kMovingAverage:
        moving_average_.emplace(config.order);
        break;
      case FilterKind::kButterworth:
        butterworth_.emplace(config.cutoff_hz, sample_rate_hz);
        break;
      case FilterKind::kOneEuro:
        one_euro_.emplace(config.min_cutoff_hz, config.beta, config.derivative_cutoff_hz);
        break;
      case FilterKind::kTremorCanceller:
        tremor_.emplace(tremor_model_config(config, sample_rate_hz));
        break;
    }
  }

  /// Resets to steady output `value`.
  void reset(const Vec& value) noexcept {
    switch (kind_) {
      case FilterKind::kNone:
        break;
      case FilterKind::kMovingAverage:
        moving_average_->reset(value);
        break;
      case FilterKind::kButterworth:
        butterworth_->reset(value);
        break;
      case FilterKind::kOneEuro:
        one_euro_->reset(value);
        break;
      case FilterKind::kTremorCanceller:
        tremor_->reset(value);
        break;
    }
  }

  /// Filters sample `x` taken `dt_s` [s] after the previous one.
  Vec filter(const Vec& x, double dt_s) noexcept {
    switch (kind_) {
      case FilterKind::kNone:
        return x;
      case FilterKind::kMovingAverage:
        return moving_average_->filter(x);
      case FilterKind::kButterworth:
        return butterworth_->filter(x);
      case FilterKind::kOneEuro:
        return one_euro_->filter(x, dt_s);
      case FilterKind::kTremorCanceller:
        return tremor_->filter(x);
    }
    return x;
  }

  /// Kind in use.
  [[nodiscard]] FilterKind kind() const noexcept { return kind_; }

  /// True if the filter estimates the voluntary motion's velocity and acceleration itself (the
  /// tremor canceller's state); otherwise the two accessors below return zero.
  [[nodiscard]] bool has_motion_model() const noexcept {
    return kind_ == FilterKind::kTremorCanceller;
  }
  /// Voluntary velocity after the last sample [unit/s] (has_motion_model()).
  [[nodiscard]] Vec voluntary_velocity() const noexcept {
    return tremor_ ? tremor_->voluntary_velocity() : Vec::Zero();
  }
  /// Voluntary acceleration after the last sample [unit/s^2] (has_motion_model()).
  [[nodiscard]] Vec voluntary_acceleration() const noexcept {
    return tremor_ ? tremor_->voluntary_acceleration() : Vec::Zero();
  }
  /// Starts refining the last output by fixed-point smoothing (has_motion_model(); otherwise
  /// nothing: smoothed() then stays at zero).
  void begin_smoothing() noexcept {
    if (tremor_) {
      tremor_->begin_smoothing();
    }
  }
  /// Stops it.
  void end_smoothing() noexcept {
    if (tremor_) {
      tremor_->end_smoothing();
    }
  }
  /// The smoothed value of the output at begin_smoothing() (has_motion_model()).
  [[nodiscard]] Vec smoothed() const noexcept {
    return tremor_ ? tremor_->smoothed() : Vec::Zero();
  }

 private:
  FilterKind kind_;
  std::optional<MovingAverageFilter<N>> moving_average_;
  std::optional<ButterworthFilter<N>> butterworth_;
  std::optional<OneEuroFilter<N>> one_euro_;
  std::optional<TremorCanceller<N>> tremor_;
};

}  // namespace teleop::control
