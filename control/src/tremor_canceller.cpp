// The tremor canceller's extended Kalman filter (model and equations: tremor_canceller.hpp and
// docs/control.md).
#include "teleop/control/tremor_canceller.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "teleop/control/filter_rules.hpp"
#include "teleop/control/number_text.hpp"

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
  const bool rate_ok = positive(c.sample_rate_hz, "sample_rate_hz", "sample rate [Hz]");
  const bool min_ok = positive(c.band_min_hz, "tremor_band_min_hz", "band minimum [Hz]");
  const bool max_ok = positive(c.band_max_hz, "tremor_band_max_hz", "band maximum [Hz]");
  if (min_ok && max_ok && !(c.band_min_hz < c.band_max_hz)) {
    out.push_back({"tremor_band_max_hz", "tremor canceller band [" + format_number(c.band_min_hz) +
                                             ", " + format_number(c.band_max_hz) +
                                             "] Hz is empty; allowed: min < max"});
  }
  if (rate_ok && max_ok && !(c.band_max_hz < 0.25 * c.sample_rate_hz)) {
    out.push_back(
        {"tremor_band_max_hz", "tremor canceller band maximum " + format_number(c.band_max_hz) +
                                   " Hz is not allowed; allowed: < a quarter of the sample rate (" +
                                   format_number(0.25 * c.sample_rate_hz) + " Hz)"});
  }
  positive(c.amplitude_m, "tremor_amplitude_m", "tremor amplitude [m]");
  if (positive(c.adapt_s, "tremor_adapt_s", "adaptation time [s]") && rate_ok &&
      !(c.adapt_s >= 2.0 / c.sample_rate_hz)) {
    out.push_back({"tremor_adapt_s", "tremor canceller adaptation time " +
                                         format_number(c.adapt_s) +
                                         " s is not allowed; allowed: >= two samples (" +
                                         format_number(2.0 / c.sample_rate_hz) + " s)"});
  }
  if (!(c.frequency_drift_hz_s >= 0.0) || !std::isfinite(c.frequency_drift_hz_s)) {
    out.push_back({"tremor_drift_hz_s", "tremor canceller frequency drift " +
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
  positive(c.noise_m, "noise_m", "sensor noise [m]");
  if (!(c.envelope_attack_s >= 0.0) || !(c.envelope_attack_s <= 100.0)) {
    out.push_back({"tremor_envelope_attack_s", "tremor canceller envelope attack " +
                                                   format_number(c.envelope_attack_s) +
                                                   " s is not allowed; allowed: 0..100"});
  } else if (rate_ok && c.envelope_attack_s > 0.0 &&
             !(c.envelope_attack_s >= 2.0 / c.sample_rate_hz)) {
    out.push_back({"tremor_envelope_attack_s",
                   "tremor canceller envelope attack " + format_number(c.envelope_attack_s) +
                       " s is not allowed; allowed: 0 (fixed cap) or >= two samples (" +
                       format_number(2.0 / c.sample_rate_hz) + " s)"});
  }
  return out;
}

TremorEstimator::TremorEstimator(const TremorModelConfig& c)
    : t_(0.0),
      rho_(0.0),
      w_min_(0.0),
      w_max_(0.0),
      r_(0.0),
      amplitude_m_(0.0),
      attack_gain_(0.0),
      release_gain_(0.0),
      w_var0_(0.0) {
  throw_if_invalid("tremor canceller", tremor_model_issues(c));
  t_ = 1.0 / c.sample_rate_hz;
  rho_ = std::exp(-t_ / c.adapt_s);
  w_min_ = kTwoPi * c.band_min_hz;
  w_max_ = kTwoPi * c.band_max_hz;
  r_ = c.noise_m * c.noise_m;
  amplitude_m_ = c.amplitude_m;
  attack_gain_ = c.envelope_attack_s > 0.0 ? t_ / c.envelope_attack_s : 0.0;
  release_gain_ = t_ / kEnvelopeReleaseS;
  // Voluntary: continuous white jerk of density s_j, exactly discretised. For three integrators
  // observed in white noise of density s_n = noise^2 T the Kalman poles lie on a circle of radius
  // (s_j / s_n)^(1/6): s_j puts them at voluntary_bandwidth_hz.
  const double s_j = r_ * t_ * std::pow(kTwoPi * c.voluntary_bandwidth_hz, 6.0);
  const double t2 = t_ * t_;
  const double t3 = t2 * t_;
  q_.setZero();
  q_.topLeftCorner<3, 3>() << t3 * t2 / 20.0, t2 * t2 / 8.0, t3 / 6.0, t2 * t2 / 8.0, t3 / 3.0,
      t2 / 2.0, t3 / 6.0, t2 / 2.0, t_;
  q_.topLeftCorner<3, 3>() *= s_j;
  // Tremor: stationary quadrature variance amplitude^2 / 2 under decay rho.
  const double var = 0.5 * c.amplitude_m * c.amplitude_m;
  q_(3, 3) = var * (1.0 - rho_ * rho_);
  q_(4, 4) = q_(3, 3);
  const double drift = kTwoPi * c.frequency_drift_hz_s;
  q_(5, 5) = drift * drift * t_;
  // After reset: position known to the noise, no motion, tremor of the expected size, frequency
  // anywhere in the band (uniform: variance width^2 / 12).
  w_var0_ = (w_max_ - w_min_) * (w_max_ - w_min_) / 12.0;
  p0_.setZero();
  p0_(0, 0) = r_;
  p0_(1, 1) = 1e-4;  // (10 mm/s)^2
  p0_(2, 2) = 1e-2;  // (0.1 m/s^2)^2
  p0_(3, 3) = var;
  p0_(4, 4) = var;
  p0_(5, 5) = w_var0_;
}

void TremorEstimator::reset(double value) noexcept {
  prior_.setZero();
  prior_[0] = value;
  prior_[5] = 0.5 * (w_min_ + w_max_);
  p_prior_ = p0_;
  post_ = prior_;
  envelope_ = 0.0;
  started_ = true;
}

double TremorEstimator::update(double y) noexcept {
  if (!std::isfinite(y)) {
    return post_[0];  // not taken: the state stays, the caller decides what an invalid sample means
  }
  if (!started_) {
    reset(y);
  }
  // Measurement y = p + c + n.
  const double s = p_prior_(0, 0) + 2.0 * p_prior_(0, 3) + p_prior_(3, 3) + r_;
  const State ph = p_prior_.col(0) + p_prior_.col(3);  // P H'
  const State k = ph / s;
  const double innovation = y - prior_[0] - prior_[3];
  post_ = prior_ + k * innovation;
  // Joseph form (I - K H) P (I - K H)' + K r K', kept symmetric.
  Eigen::Matrix<double, 1, kStates> h = Eigen::Matrix<double, 1, kStates>::Zero();
  h[0] = 1.0;
  h[3] = 1.0;
  const Covariance a = Covariance::Identity() - k * h;
  Covariance p_post = a * p_prior_ * a.transpose() + (r_ * k) * k.transpose();
  post_[5] = std::clamp(post_[5], w_min_, w_max_);
  // The tremor estimate is bounded to kMaxAmplitudeRatio times the envelope (at most times the
  // expected amplitude): a voluntary motion the white-jerk model does not explain (a fast reach)
  // must not be taken for a large tremor, and the EKF's linearisation in w would not survive it.
  const double amp_max = kMaxAmplitudeRatio * amplitude_m_;
  const double cap = attack_gain_ > 0.0 ? std::clamp(kMaxAmplitudeRatio * envelope_,
                                                     kCapFloor * amplitude_m_, amp_max)
                                        : amp_max;
  const double amp = std::hypot(post_[3], post_[4]);
  if (amp > cap) {
    post_[3] *= cap / amp;
    post_[4] *= cap / amp;
  }
  if (attack_gain_ > 0.0) {
    const double kept = std::min(amp, cap);
    envelope_ += (kept - envelope_) * (kept > envelope_ ? attack_gain_ : release_gain_);
    envelope_ = std::clamp(envelope_, 0.0, amplitude_m_);
  }
  if (!post_.allFinite() || !p_post.allFinite()) {
    reset(y);
    return y;
  }
  // Predict the next sample.
  prior_ = transition(post_, t_, rho_);
  const Covariance f = transition_jacobian(post_, t_, rho_);
  p_prior_ = f * p_post * f.transpose() + q_;
  p_prior_ = (0.5 * (p_prior_ + p_prior_.transpose())).eval();
  // Without tremor the frequency is not observable: its uncertainty is kept to that of the band
  // (row and column scaled together, so the covariance stays positive semi-definite).
  if (p_prior_(5, 5) > w_var0_) {
    const double scale = std::sqrt(w_var0_ / p_prior_(5, 5));
    p_prior_.row(5) *= scale;
    p_prior_.col(5) *= scale;
  }
  return post_[0];
}

TremorEstimator::State TremorEstimator::transition(const State& x, double t, double rho) noexcept {
  const double cs = rho * std::cos(x[5] * t);
  const double sn = rho * std::sin(x[5] * t);
  State out;
  out[0] = x[0] + t * x[1] + 0.5 * t * t * x[2];
  out[1] = x[1] + t * x[2];
  out[2] = x[2];
  out[3] = cs * x[3] - sn * x[4];
  out[4] = sn * x[3] + cs * x[4];
  out[5] = x[5];
  return out;
}

TremorEstimator::Covariance TremorEstimator::transition_jacobian(const State& x, double t,
                                                                 double rho) noexcept {
  const double cs = rho * std::cos(x[5] * t);
  const double sn = rho * std::sin(x[5] * t);
  Covariance f = Covariance::Identity();
  f(0, 1) = t;
  f(0, 2) = 0.5 * t * t;
  f(1, 2) = t;
  f(3, 3) = cs;
  f(3, 4) = -sn;
  f(4, 3) = sn;
  f(4, 4) = cs;
  f(3, 5) = -t * (sn * x[3] + cs * x[4]);  // d c' / d w = -t s'
  f(4, 5) = t * (cs * x[3] - sn * x[4]);   // d s' / d w =  t c'
  return f;
}

double TremorEstimator::frequency_hz() const noexcept {
  return post_[5] / kTwoPi;
}

double TremorEstimator::amplitude() const noexcept {
  return std::hypot(post_[3], post_[4]);
}

}  // namespace teleop::control
