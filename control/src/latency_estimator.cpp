// LatencyEstimator: forgotten, offset-free delay costs per candidate delay, argmin and parabolic
// refinement (docs/control.md "Servo latency identification").
#include "teleop/control/latency_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "teleop/control/filter_rules.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

namespace {

constexpr int kMinDelayCycles = 2;
constexpr int kMaxDelayCycles = 256;

}  // namespace

std::vector<FieldIssue> validate(const LatencyEstimatorConfig& c) {
  std::vector<FieldIssue> out;
  const bool period_ok = std::isfinite(c.sample_period_s) && c.sample_period_s > 0.0;
  if (!period_ok) {
    out.push_back({"sample_period_s", "latency estimator sample period '" +
                                          format_number(c.sample_period_s) +
                                          "' s is not allowed; allowed: finite and > 0 s"});
  }
  if (c.max_delay_cycles < kMinDelayCycles || c.max_delay_cycles > kMaxDelayCycles) {
    out.push_back({"max_delay_cycles",
                   "latency estimator max delay " + std::to_string(c.max_delay_cycles) +
                       " cycles is not allowed; allowed: " + std::to_string(kMinDelayCycles) +
                       ".." + std::to_string(kMaxDelayCycles) + " cycles"});
  }
  const bool window_ok = std::isfinite(c.window_s) && c.window_s > 0.0 &&
                         (!period_ok || c.window_s > c.sample_period_s);
  if (!window_ok) {
    out.push_back({"window_s", "latency estimator window '" + format_number(c.window_s) +
                                   "' s is not allowed; allowed: finite and longer than the "
                                   "sample period (" +
                                   format_number(c.sample_period_s) + " s)"});
  }
  if (!std::isfinite(c.min_joint_speed) || c.min_joint_speed < 0.0) {
    out.push_back({"min_joint_speed", "latency estimator min joint speed '" +
                                          format_number(c.min_joint_speed) +
                                          "' is not allowed; allowed: finite and >= 0 rad/s "
                                          "(m/s for prismatic joints)"});
  }
  // The excitation saturates at about window_s: a threshold at or above it is never reached.
  if (!std::isfinite(c.min_excitation_s) || c.min_excitation_s < 0.0 ||
      (window_ok && c.min_excitation_s >= c.window_s)) {
    out.push_back({"min_excitation_s", "latency estimator min excitation '" +
                                           format_number(c.min_excitation_s) +
                                           "' s is not allowed; allowed: >= 0 s and below "
                                           "window_s (" +
                                           format_number(c.window_s) + " s)"});
  }
  return out;
}

LatencyEstimator::LatencyEstimator(const LatencyEstimatorConfig& config)
    : config_(config), forgetting_(0.0), min_step_(0.0) {
  throw_if_invalid("latency estimator", validate(config));
  forgetting_ = std::exp(-config.sample_period_s / config.window_s);
  min_step_ = config.min_joint_speed * config.sample_period_s;
  const auto size = static_cast<std::size_t>(config.max_delay_cycles) + 1;
  history_.assign(size, JointVector::Zero());
  candidates_.assign(size, Candidate{});
}

void LatencyEstimator::clear_costs() noexcept {
  for (Candidate& c : candidates_) {
    c = Candidate{};
  }
  weight_ = 0.0;
}

void LatencyEstimator::reset() noexcept {
  for (JointVector& h : history_) {
    h.setZero();
  }
  newest_ = 0;
  finite_run_ = 0;
  clear_costs();
}

void LatencyEstimator::update(const JointVector& commanded, const JointVector& measured) noexcept {
  const std::size_t size = history_.size();
  const std::size_t previous = newest_;
  newest_ = (newest_ + 1) % size;
  if (!commanded.allFinite()) {
    // A gap in the history: time advances, but no cost may use this slot.
    history_[newest_] = history_[previous];
    finite_run_ = 0;
    return;
  }
  history_[newest_] = commanded;
  finite_run_ = std::min(finite_run_ + 1, size);
  if (finite_run_ < size || !measured.allFinite()) {
    return;
  }
  const double step = (commanded - history_[previous]).cwiseAbs().maxCoeff();
  if (!(step >= min_step_)) {
    return;
  }
  const double lambda = forgetting_;
  weight_ = lambda * weight_ + 1.0;
  double total = 0.0;
  for (std::size_t d = 0; d < size; ++d) {
    const JointVector e = measured - history_[(newest_ + size - d) % size];
    Candidate& c = candidates_[d];
    c.sum_error = lambda * c.sum_error + e;
    c.sum_squared = lambda * c.sum_squared + e.squaredNorm();
    total += c.sum_squared;
  }
  if (!std::isfinite(total)) {
    clear_costs();  // finite but huge inputs overflowed: start the costs afresh
  }
}

LatencyEstimate LatencyEstimator::estimate() const noexcept {
  LatencyEstimate out;
  const double period = config_.sample_period_s;
  out.excitation_s = weight_ * period;
  if (!(weight_ > 0.0)) {
    return out;
  }
  // J_d = sum w |e_d|^2 - |sum w e_d|^2 / sum w (the weighted scatter about the per-joint mean).
  const auto cost = [&](std::size_t d) {
    const Candidate& c = candidates_[d];
    return std::max(0.0, c.sum_squared - c.sum_error.squaredNorm() / weight_);
  };
  const std::size_t last = candidates_.size() - 1;
  std::size_t best = 0;
  double best_cost = cost(0);
  double worst_cost = best_cost;
  double largest_sum = candidates_[0].sum_squared;
  for (std::size_t d = 1; d <= last; ++d) {
    const double j = cost(d);
    if (j < best_cost) {
      best = d;
      best_cost = j;
    }
    worst_cost = std::max(worst_cost, j);
    largest_sum = std::max(largest_sum, candidates_[d].sum_squared);
  }
  out.latency_s = static_cast<double>(best) * period;
  out.residual_rms = std::sqrt(best_cost / weight_);
  if (best == 0 || best == last) {
    return out;  // the minimum is on the edge: the latency is outside the candidates
  }
  const double before = cost(best - 1);
  const double after = cost(best + 1);
  const double curvature = before - 2.0 * best_cost + after;
  if (!(curvature > 0.0) || !std::isfinite(curvature)) {
    return out;
  }
  // Vertex of the parabola through (-1, before), (0, best), (1, after): offset in [-1/2, 1/2].
  const double slope = 0.5 * (after - before);
  const double offset = std::clamp(-slope / curvature, -0.5, 0.5);
  const double vertex_cost = std::max(0.0, best_cost - 0.5 * slope * slope / curvature);
  out.latency_s = (static_cast<double>(best) + offset) * period;
  out.residual_rms = std::sqrt(vertex_cost / weight_);
  // The costs must differ by more than the rounding of Q_d - |S_d|^2 / W (a pure ramp makes them
  // all equal: delay and offset cannot be told apart), and the minimum must be a clear dip.
  out.valid = out.excitation_s >= config_.min_excitation_s &&
              worst_cost - best_cost > kResolution * largest_sum &&
              best_cost <= kMaxMinimumRatio * worst_cost;
  return out;
}

}  // namespace teleop::control
