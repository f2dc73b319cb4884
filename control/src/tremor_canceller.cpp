// The tremor canceller's extended Kalman filter (model and equations: tremor_canceller.hpp and
// docs/control.md).
#include "teleop/control/tremor_canceller.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>

#include "teleop/control/filter_rules.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

}  // namespace

std::vector<FieldIssue> tremor_model_issues(const TremorModelConfig& c) {
  std::vector<FieldIssue> out;
  auto positive = [&](double v, const char* field, const char* what) {
    if (!(v > 0.0) || !std::isfinite(v)) {
      out.push_back({field, std::string("tremor canceller ") + what + " " + format_number(v) +
                                " is not allowed; allowed: > 0"});
      return false;
    }
    return true;
  };
  // A time constant [s]: positive, and at least two samples long.
  auto time_constant = [&](double v, const char* field, const std::string& noun, bool rate_ok) {
    if (positive(v, field, (noun + " [s]").c_str()) && rate_ok && !(v >= 2.0 / c.sample_rate_hz)) {
      out.push_back({field, "tremor canceller " + noun + " " + format_number(v) +
                                " s is not allowed; allowed: >= two samples (" +
                                format_number(2.0 / c.sample_rate_hz) + " s)"});
    }
  };
  const bool rate_ok = positive(c.sample_rate_hz, "sample_rate_hz", "sample rate [Hz]");
  const bool min_ok = positive(c.band_min_hz, "band_min_hz", "band minimum [Hz]");
  const bool max_ok = positive(c.band_max_hz, "band_max_hz", "band maximum [Hz]");
  if (min_ok && max_ok && !(c.band_min_hz < c.band_max_hz)) {
    out.push_back({"band_max_hz", "tremor canceller band [" + format_number(c.band_min_hz) + ", " +
                                      format_number(c.band_max_hz) +
                                      "] Hz is empty; allowed: min < max"});
  }
  if (rate_ok && max_ok && !(c.band_max_hz < 0.25 * c.sample_rate_hz)) {
    out.push_back(
        {"band_max_hz", "tremor canceller band maximum " + format_number(c.band_max_hz) +
                            " Hz is not allowed; allowed: < a quarter of the sample rate (" +
                            format_number(0.25 * c.sample_rate_hz) + " Hz)"});
  }
  positive(c.tremor_amplitude_m, "tremor_amplitude_m", "tremor amplitude [m]");
  time_constant(c.adapt_s, "adapt_s", "adaptation time", rate_ok);
  if (!(c.frequency_drift_hz_s >= 0.0) || !std::isfinite(c.frequency_drift_hz_s)) {
    out.push_back({"frequency_drift_hz_s", "tremor canceller frequency drift " +
                                               format_number(c.frequency_drift_hz_s) +
                                               " Hz/sqrt(s) is not allowed; allowed: >= 0"});
  }
  if (positive(c.voluntary_bandwidth_hz, "voluntary_bandwidth_hz", "voluntary bandwidth [Hz]") &&
      rate_ok && !(c.voluntary_bandwidth_hz < 0.25 * c.sample_rate_hz)) {
    out.push_back({"voluntary_bandwidth_hz",
                   "tremor canceller voluntary bandwidth " +
                       format_number(c.voluntary_bandwidth_hz) +
                       " Hz is not allowed; allowed: < a quarter of the sample rate (" +
                       format_number(0.25 * c.sample_rate_hz) + " Hz)"});
  }
  time_constant(c.jerk_time_s, "jerk_time_s", "voluntary jerk time", rate_ok);
  positive(c.envelope_jerk_m_s3, "envelope_jerk_m_s3", "envelope jerk [m/s^3]");
  positive(c.noise_m, "noise_m", "sensor noise [m]");
  if (!(c.envelope_attack_s >= 0.0) || !(c.envelope_attack_s <= 100.0)) {
    out.push_back({"envelope_attack_s", "tremor canceller envelope attack " +
                                            format_number(c.envelope_attack_s) +
                                            " s is not allowed; allowed: 0..100"});
  } else if (rate_ok && c.envelope_attack_s > 0.0 &&
             !(c.envelope_attack_s >= 2.0 / c.sample_rate_hz)) {
    out.push_back({"envelope_attack_s",
                   "tremor canceller envelope attack " + format_number(c.envelope_attack_s) +
                       " s is not allowed; allowed: 0 (fixed cap) or >= two samples (" +
                       format_number(2.0 / c.sample_rate_hz) + " s)"});
  }
  return out;
}

TremorEstimator::TremorEstimator(const TremorModelConfig& c)
    : t_(0.0),
      rho_(0.0),
      jerk_decay_(0.0),
      w_min_(0.0),
      w_max_(0.0),
      r_(0.0),
      amplitude_m_(0.0),
      attack_gain_(0.0),
      release_gain_(0.0),
      jerk_gate_(0.0),
      w_var0_(0.0) {
  throw_if_invalid("tremor canceller", tremor_model_issues(c));
  t_ = 1.0 / c.sample_rate_hz;
  rho_ = std::exp(-t_ / c.adapt_s);
  w_min_ = kTwoPi * c.band_min_hz;
  w_max_ = kTwoPi * c.band_max_hz;
  r_ = c.noise_m * c.noise_m;
  amplitude_m_ = c.tremor_amplitude_m;
  attack_gain_ = c.envelope_attack_s > 0.0 ? t_ / c.envelope_attack_s : 0.0;
  release_gain_ = t_ / kEnvelopeReleaseS;
  jerk_decay_ = std::exp(-t_ / c.jerk_time_s);
  jerk_gate_ = 1.0 / c.envelope_jerk_m_s3;
  // Voluntary: continuous white snap of density s_s through four integrators, discretised exactly
  // (Q_ij = s_s T^(a+b+1) / (a! b! (a+b+1)), a = 3 - i, b = 3 - j). For n integrators observed in
  // white noise of density s_n = noise^2 T the Kalman poles lie on a circle of radius
  // (s / s_n)^(1/2n): s_s puts them at voluntary_bandwidth_hz. The jerk's decay is applied in the
  // transition only (T is three orders of magnitude below jerk_time_s).
  const double s_s = r_ * t_ * std::pow(kTwoPi * c.voluntary_bandwidth_hz, 8.0);
  constexpr std::array<double, 4> kFactorial{1.0, 1.0, 2.0, 6.0};
  q_.setZero();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const int a = 3 - i;
      const int b = 3 - j;
      q_(i, j) = s_s * std::pow(t_, a + b + 1) /
                 (kFactorial[static_cast<std::size_t>(a)] *
                  kFactorial[static_cast<std::size_t>(b)] * (a + b + 1));
    }
  }
  // Tremor: stationary quadrature variance amplitude^2 / 2 under decay rho.
  const double var = 0.5 * c.tremor_amplitude_m * c.tremor_amplitude_m;
  q_(kTremor, kTremor) = var * (1.0 - rho_ * rho_);
  q_(kTremor + 1, kTremor + 1) = q_(kTremor, kTremor);
  const double drift = kTwoPi * c.frequency_drift_hz_s;
  q_(kFrequency, kFrequency) = drift * drift * t_;
  // After reset: position known to the noise, no motion, tremor of the expected size, frequency
  // anywhere in the band (uniform: variance width^2 / 12).
  w_var0_ = (w_max_ - w_min_) * (w_max_ - w_min_) / 12.0;
  p0_.setZero();
  p0_(0, 0) = r_;
  p0_(1, 1) = 1e-4;         // (10 mm/s)^2
  p0_(2, 2) = 1e-2;         // (0.1 m/s^2)^2
  p0_(kJerk, kJerk) = 1.0;  // (1 m/s^3)^2
  p0_(kTremor, kTremor) = var;
  p0_(kTremor + 1, kTremor + 1) = var;
  p0_(kFrequency, kFrequency) = w_var0_;
}

void TremorEstimator::reset(double value) noexcept {
  prior_.setZero();
  prior_[0] = value;
  prior_[kFrequency] = 0.5 * (w_min_ + w_max_);
  p_prior_ = p0_;
  post_ = prior_;
  envelope_ = 0.0;
  post_cov_p_ = p0_.col(0);
  if (!smoothing_) {
    smoothed_ = value;
  }
  smoothing_ = false;  // a re-initialised axis keeps the last smoothed value
  started_ = true;
}

void TremorEstimator::begin_smoothing() noexcept {
  // Prior cross-covariance of the next state with p_e|e: F P_e|e e_0 (F taken at the posterior,
  // as the last prediction did).
  smoothed_ = post_[0];
  cross_ = transition_jacobian(post_, t_, rho_, jerk_decay_) * post_cov_p_;
  smoothing_ = started_;
}

double TremorEstimator::update(double y) noexcept {
  if (!std::isfinite(y)) {
    return post_[0];  // not taken: the state stays, the caller decides what an invalid sample means
  }
  if (!started_) {
    reset(y);
  }
  // Measurement y = p + c + n.
  const double s = p_prior_(0, 0) + 2.0 * p_prior_(0, kTremor) + p_prior_(kTremor, kTremor) + r_;
  const State ph = p_prior_.col(0) + p_prior_.col(kTremor);  // P H'
  const State k = ph / s;
  const double innovation = y - prior_[0] - prior_[kTremor];
  post_ = prior_ + k * innovation;
  // Joseph form (I - K H) P (I - K H)' + K r K', kept symmetric.
  Eigen::Matrix<double, 1, kStates> h = Eigen::Matrix<double, 1, kStates>::Zero();
  h[0] = 1.0;
  h[kTremor] = 1.0;
  const Covariance a = Covariance::Identity() - k * h;
  Covariance p_post = a * p_prior_ * a.transpose() + (r_ * k) * k.transpose();
  if (smoothing_) {
    // The smoothed value's gain is its cross-covariance with the measurement over S.
    smoothed_ += (cross_[0] + cross_[kTremor]) / s * innovation;
    cross_ = (a * cross_).eval();
  }
  post_[kFrequency] = std::clamp(post_[kFrequency], w_min_, w_max_);
  // The tremor estimate is bounded to kMaxAmplitudeRatio times the envelope (at most times the
  // expected amplitude): a voluntary motion the model does not explain (a fast reach) must not be
  // taken for a large tremor, and the EKF's linearisation in w would not survive it.
  const double amp_max = kMaxAmplitudeRatio * amplitude_m_;
  const double cap = attack_gain_ > 0.0 ? std::clamp(kMaxAmplitudeRatio * envelope_,
                                                     kCapFloor * amplitude_m_, amp_max)
                                        : amp_max;
  const double amp = std::hypot(post_[kTremor], post_[kTremor + 1]);
  if (amp > cap) {
    post_[kTremor] *= cap / amp;
    post_[kTremor + 1] *= cap / amp;
  }
  if (attack_gain_ > 0.0) {
    const double kept = std::min(amp, cap);
    const double jerk = post_[kJerk] * jerk_gate_;
    const double attack = attack_gain_ / (1.0 + jerk * jerk);
    envelope_ += (kept - envelope_) * (kept > envelope_ ? attack : release_gain_);
    envelope_ = std::clamp(envelope_, 0.0, amplitude_m_);
  }
  if (!post_.allFinite() || !p_post.allFinite()) {
    reset(y);
    return y;
  }
  // Predict the next sample.
  prior_ = transition(post_, t_, rho_, jerk_decay_);
  const Covariance f = transition_jacobian(post_, t_, rho_, jerk_decay_);
  p_prior_ = f * p_post * f.transpose() + q_;
  post_cov_p_ = p_post.col(0);
  if (smoothing_) {
    cross_ = (f * cross_).eval();
  }
  p_prior_ = (0.5 * (p_prior_ + p_prior_.transpose())).eval();
  // Without tremor the frequency is not observable: its uncertainty is kept to that of the band
  // (row and column scaled together, so the covariance stays positive semi-definite).
  if (p_prior_(kFrequency, kFrequency) > w_var0_) {
    const double scale = std::sqrt(w_var0_ / p_prior_(kFrequency, kFrequency));
    p_prior_.row(kFrequency) *= scale;
    p_prior_.col(kFrequency) *= scale;
  }
  return post_[0];
}

TremorEstimator::State TremorEstimator::transition(const State& x, double t, double rho,
                                                   double jerk_decay) noexcept {
  const double cs = rho * std::cos(x[kFrequency] * t);
  const double sn = rho * std::sin(x[kFrequency] * t);
  const double t2 = 0.5 * t * t;
  State out;
  out[0] = x[0] + t * x[1] + t2 * x[2] + (t2 * t / 3.0) * x[kJerk];
  out[1] = x[1] + t * x[2] + t2 * x[kJerk];
  out[2] = x[2] + t * x[kJerk];
  out[kJerk] = jerk_decay * x[kJerk];
  out[kTremor] = cs * x[kTremor] - sn * x[kTremor + 1];
  out[kTremor + 1] = sn * x[kTremor] + cs * x[kTremor + 1];
  out[kFrequency] = x[kFrequency];
  return out;
}

TremorEstimator::Covariance TremorEstimator::transition_jacobian(const State& x, double t,
                                                                 double rho,
                                                                 double jerk_decay) noexcept {
  const double cs = rho * std::cos(x[kFrequency] * t);
  const double sn = rho * std::sin(x[kFrequency] * t);
  const double t2 = 0.5 * t * t;
  Covariance f = Covariance::Identity();
  f(0, 1) = t;
  f(0, 2) = t2;
  f(0, kJerk) = t2 * t / 3.0;
  f(1, 2) = t;
  f(1, kJerk) = t2;
  f(2, kJerk) = t;
  f(kJerk, kJerk) = jerk_decay;
  const int c = kTremor;
  f(c, c) = cs;
  f(c, c + 1) = -sn;
  f(c + 1, c) = sn;
  f(c + 1, c + 1) = cs;
  f(c, kFrequency) = -t * (sn * x[c] + cs * x[c + 1]);     // d c' / d w = -t s'
  f(c + 1, kFrequency) = t * (cs * x[c] - sn * x[c + 1]);  // d s' / d w =  t c'
  return f;
}

double TremorEstimator::frequency_hz() const noexcept {
  return post_[kFrequency] / kTwoPi;
}

double TremorEstimator::amplitude() const noexcept {
  return std::hypot(post_[kTremor], post_[kTremor + 1]);
}

double prediction_tracker_pole(double sample_rate_hz) noexcept {
  const double f = std::min(kPredictionTrackerHz, 0.2 * sample_rate_hz);
  return std::exp(-kTwoPi * f / sample_rate_hz);
}

}  // namespace teleop::control
