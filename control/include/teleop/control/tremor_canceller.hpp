#pragma once
// Adaptive tremor canceller: an extended Kalman filter on a model of the hand, per axis.
//
// Model (one axis, sample period T): the measured position is voluntary motion plus tremor plus
// sensor noise,
//   y_k = p_k + c_k + n_k,                                  n ~ N(0, noise_m^2)
// Voluntary motion is a chain of four integrators (state p, v, a, j) driven by white snap whose
// jerk is correlated over jerk_time_s (it decays by exp(-T / jerk_time_s) per sample), so ramps,
// parabolas and cubics are followed without lag while a reach that stops does not leave a jerk
// to extrapolate; the snap density is set so that this tracker alone would have its poles at
// voluntary_bandwidth_hz. Tremor is one oscillator (c, s) whose angular frequency w is itself a
// state: each sample it rotates by w T and decays by rho = exp(-T / adapt_s), driven by noise
// that keeps its stationary amplitude at tremor_amplitude_m, and w drifts as a random walk of
// frequency_drift_hz_s [Hz per sqrt(s)], bounded to [band_min_hz, band_max_hz]. The filter
// therefore estimates the tremor's frequency, amplitude and phase online (the weighted-frequency
// Fourier linear combiner of Riviere et al. 1998, for one harmonic, written as a state-space model
// and estimated by an EKF instead of LMS) and subtracts it: a notch that sits on the tremor's
// current frequency, narrow enough to pass voluntary motion without the phase lag of a low-pass.
//
// The output is the filtered voluntary estimate p_k|k. For prediction (latency compensation) the
// canceller differentiates that estimate with a critically damped third-order tracker at
// kPredictionTrackerHz (voluntary_velocity(), voluntary_acceleration()): the EKF's own velocity
// state carries about three times more of the tremor residual than the derivative of p does
// (measured: 0.8 dB of tremor passed by the compensation instead of 0.3 dB, docs/control.md).
//
// The tremor estimate is capped at kMaxAmplitudeRatio times an envelope of the tremor the filter
// has been estimating, and the cap stays within [kCapFloor, kMaxAmplitudeRatio] x
// tremor_amplitude_m. The envelope follows the (capped) estimate's amplitude, rising with time
// constant envelope_attack_s and falling with kEnvelopeReleaseS. A persistent tremor saturates the
// cap and so opens it exponentially (by e every attack / 2 once the envelope passes a third of the
// floor); a transient of a few hundred milliseconds on a hand without tremor, such as the 6-8 Hz
// content of a fast reach, cannot put more than a few hundredths of a millimetre into the
// oscillator, which would otherwise ring after the hand stops. While the voluntary jerk estimate j
// is large (a fast reach starting or stopping, where the model's mismatch lands in the tremor band)
// the envelope rises more slowly still: its attack gain is divided by 1 + (j /
// envelope_jerk_m_s3)^2.
//
// Real-time: fixed-size state (7) and covariance (7x7) per axis, no allocation at all; every
// per-sample call is noexcept; a non-finite input or state re-initialises the axis. Equations,
// parameters and measured figures: docs/control.md.
#include <Eigen/Core>
#include <array>
#include <utility>
#include <vector>

#include "teleop/control/motion_tracker.hpp"
#include "teleop/core/field_issue.hpp"

namespace teleop::control {

/// The hand model's settings (all per axis): the keys of a filter of `type: tremor_canceller`
/// (filters.* in teleopd.yaml, each field named as its key).
struct TremorCancellerConfig {
  double band_min_hz{6.0};             ///< lowest tremor frequency the estimate may take [Hz]
  double band_max_hz{14.0};            ///< highest tremor frequency [Hz]
  double tremor_amplitude_m{3e-4};     ///< expected tremor amplitude [m]
  double adapt_s{3.0};                 ///< correlation time of the tremor's amplitude [s]
  double frequency_drift_hz_s{1.0};    ///< rms drift of the tremor frequency [Hz/sqrt(s)]
  double voluntary_bandwidth_hz{8.0};  ///< bandwidth of the voluntary tracker alone [Hz]
  double jerk_time_s{0.3};             ///< correlation time of the voluntary jerk [s]
  double noise_m{2e-5};                ///< sensor noise, quantization included, rms [m]
  /// Rise time constant of the tremor envelope that caps the estimate [s]; 0: fixed cap.
  double envelope_attack_s{0.5};
  /// Voluntary jerk at which the envelope rises half as fast [m/s^3].
  double envelope_jerk_m_s3{5.0};
};

/// The hand model at a sample rate: what the canceller is built from.
struct TremorModelConfig : TremorCancellerConfig {
  double sample_rate_hz{1000.0};  ///< sample rate [Hz]
};

/// The rules of `config` (fields named as in TremorModelConfig); empty when it can be built.
std::vector<FieldIssue> tremor_model_issues(const TremorModelConfig& config);

/// One axis of the canceller (the EKF). Use TremorCanceller<N> for vectors.
class TremorEstimator {
 public:
  /// State size: p, v, a, j (voluntary), c, s (tremor), w (its frequency).
  static constexpr int kStates = 7;
  /// Index of the jerk state.
  static constexpr int kJerk = 3;
  /// Index of the tremor's in-phase state c.
  static constexpr int kTremor = 4;
  /// Index of the tremor's frequency state w [rad/s].
  static constexpr int kFrequency = 6;
  /// The estimate's cap in multiples of the envelope (and of tremor_amplitude_m at most).
  static constexpr double kMaxAmplitudeRatio = 3.0;
  /// Fall time constant of the envelope [s].
  static constexpr double kEnvelopeReleaseS = 2.0;
  /// Lowest cap, in multiples of tremor_amplitude_m.
  static constexpr double kCapFloor = 0.1;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Covariance = Eigen::Matrix<double, kStates, kStates>;

  /// Throws ParameterError naming the bad parameter.
  explicit TremorEstimator(const TremorModelConfig& config);

  /// Steady voluntary motion at `value`, no tremor estimate, frequency uncertain over the band.
  void reset(double value) noexcept;
  /// Takes sample `y`; returns the voluntary estimate p_k|k.
  double update(double y) noexcept;

  /// Posterior state after the last update.
  [[nodiscard]] const State& state() const noexcept { return post_; }
  /// Tremor estimate c_k|k removed from the last sample.
  [[nodiscard]] double tremor() const noexcept { return post_[kTremor]; }
  /// Current tremor frequency estimate [Hz].
  [[nodiscard]] double frequency_hz() const noexcept;
  /// Tremor amplitude estimate [m].
  [[nodiscard]] double amplitude() const noexcept;
  /// The envelope the estimate is capped by (kMaxAmplitudeRatio times it) [m].
  [[nodiscard]] double envelope() const noexcept { return envelope_; }

  /// Starts a fixed-point smoother on the voluntary position of the last sample (p_e|e, the value
  /// update() just returned): from now on every sample also refines that past value, through the
  /// cross-covariance of the state with it (the model's state augmented by a constant; Kalman
  /// fixed-point smoothing). Used to refine the clutch anchor after engagement.
  void begin_smoothing() noexcept;
  /// Stops it.
  void end_smoothing() noexcept { smoothing_ = false; }
  /// The smoothed estimate of the voluntary position at the instant begin_smoothing() was called,
  /// from every sample since [m]; p_e|e until then.
  [[nodiscard]] double smoothed() const noexcept { return smoothed_; }

  /// The model's one-sample transition x_k+1 = f(x_k) for period `t` [s], oscillator decay `rho`
  /// and jerk decay `jerk_decay`.
  [[nodiscard]] static State transition(const State& x, double t, double rho,
                                        double jerk_decay) noexcept;
  /// Its Jacobian df/dx at `x`.
  [[nodiscard]] static Covariance transition_jacobian(const State& x, double t, double rho,
                                                      double jerk_decay) noexcept;

 private:
  double t_;             ///< sample period [s]
  double rho_;           ///< oscillator decay per sample
  double jerk_decay_;    ///< voluntary jerk decay per sample
  double w_min_;         ///< [rad/s]
  double w_max_;         ///< [rad/s]
  double r_;             ///< measurement noise variance [m^2]
  double amplitude_m_;   ///< expected tremor amplitude [m]
  double attack_gain_;   ///< envelope rise per sample (T / attack; 0: no envelope)
  double release_gain_;  ///< envelope fall per sample (T / release)
  double jerk_gate_;     ///< 1 / envelope_jerk_m_s3 [s^3/m]
  double w_var0_;        ///< prior variance of w [(rad/s)^2]
  Covariance q_;         ///< process noise per sample
  Covariance p0_;        ///< covariance after reset
  State prior_{State::Zero()};
  State post_{State::Zero()};
  Covariance p_prior_{Covariance::Zero()};
  State post_cov_p_{State::Zero()};  ///< P_k|k e_0: posterior covariance of the state with p
  State cross_{State::Zero()};       ///< prior cross-covariance of the state with the smoothed p
  double smoothed_{0.0};
  double envelope_{0.0};
  bool started_{false};
  bool smoothing_{false};
};

/// Bandwidth of the tracker that differentiates the voluntary estimate for prediction [Hz] (at
/// most a fifth of the sample rate).
inline constexpr double kPredictionTrackerHz = 30.0;

/// The prediction tracker's pole per sample at `sample_rate_hz`.
[[nodiscard]] double prediction_tracker_pole(double sample_rate_hz) noexcept;

/// The canceller on N independent axes.
template <int N>
class TremorCanceller {
 public:
  /// Value type.
  using Vec = Eigen::Matrix<double, N, 1>;

  /// Throws ParameterError naming the bad parameter.
  explicit TremorCanceller(const TremorModelConfig& config)
      : axes_(make_axes(config, std::make_integer_sequence<int, N>{})),
        period_s_(1.0 / config.sample_rate_hz),
        tracker_(prediction_tracker_pole(config.sample_rate_hz)) {}

  /// Steady voluntary motion at `value`, no tremor.
  void reset(const Vec& value) noexcept {
    for (int i = 0; i < N; ++i) {
      axes_[static_cast<std::size_t>(i)].reset(value[i]);
    }
    tracker_.reset(value);
  }
  /// Filters one sample; returns the voluntary estimate.
  Vec filter(const Vec& y) noexcept {
    Vec out;
    for (int i = 0; i < N; ++i) {
      out[i] = axes_[static_cast<std::size_t>(i)].update(y[i]);
    }
    tracker_.update(out, period_s_);
    return out;
  }
  /// Velocity of the voluntary estimate after the last sample, from the prediction tracker
  /// [unit/s].
  [[nodiscard]] const Vec& voluntary_velocity() const noexcept { return tracker_.velocity(); }
  /// Its acceleration [unit/s^2].
  [[nodiscard]] const Vec& voluntary_acceleration() const noexcept {
    return tracker_.acceleration();
  }
  /// Tremor estimate removed from the last sample [unit].
  [[nodiscard]] Vec tremor() const noexcept { return component(TremorEstimator::kTremor); }
  /// Fixed-point smoothing of the last voluntary estimate on every axis
  /// (TremorEstimator::begin_smoothing()).
  void begin_smoothing() noexcept {
    for (TremorEstimator& a : axes_) {
      a.begin_smoothing();
    }
  }
  /// Stops it.
  void end_smoothing() noexcept {
    for (TremorEstimator& a : axes_) {
      a.end_smoothing();
    }
  }
  /// The smoothed voluntary position at the instant begin_smoothing() was called [unit].
  [[nodiscard]] Vec smoothed() const noexcept {
    Vec out;
    for (int i = 0; i < N; ++i) {
      out[i] = axes_[static_cast<std::size_t>(i)].smoothed();
    }
    return out;
  }
  /// One axis.
  [[nodiscard]] const TremorEstimator& axis(int i) const noexcept {
    return axes_[static_cast<std::size_t>(i)];
  }

 private:
  template <int... I>
  static std::array<TremorEstimator, N> make_axes(const TremorModelConfig& c,
                                                  std::integer_sequence<int, I...> /*unused*/) {
    return {((void)I, TremorEstimator(c))...};
  }
  [[nodiscard]] Vec component(int s) const noexcept {
    Vec out;
    for (int i = 0; i < N; ++i) {
      out[i] = axes_[static_cast<std::size_t>(i)].state()[s];
    }
    return out;
  }

  std::array<TremorEstimator, N> axes_;
  double period_s_;           ///< sample period [s]
  MotionTracker<N> tracker_;  ///< differentiates the voluntary estimate for prediction
};

}  // namespace teleop::control
