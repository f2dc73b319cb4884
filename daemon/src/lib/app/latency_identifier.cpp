// LatencyIdentifier: the online servo-latency estimate and the latency the controller uses.
#include "teleop/daemon/app/latency_identifier.hpp"

#include <cmath>
#include <limits>

namespace teleop::daemon {
namespace {

/// The estimate is re-read every this many cycles (it costs as much as an update).
constexpr std::uint32_t kEstimateEveryCycles = 10;

control::LatencyEstimatorConfig estimator_config(double period_s) {
  control::LatencyEstimatorConfig c;
  c.sample_period_s = period_s;
  // 30 ms at 1 kHz covers transport, interpolation and servo of any drive we expect; the
  // candidates stay about 30 ms at other rates.
  c.max_delay_cycles = static_cast<int>(std::lround(0.03 / period_s));
  return c;
}

}  // namespace

LatencyIdentifier::LatencyIdentifier(const LatencyCompensationSection& section, double period_s)
    : estimator_(estimator_config(period_s)), mode_(section.mode) {
  report_.mode = section.mode;
  report_.configured_s = section.latency_ms * 1e-3;
  report_.compensated_s = section.mode == LatencyMode::kOff ? 0.0 : report_.configured_s;
}

double LatencyIdentifier::update(const teleop::JointVector& sent, bool have_sent,
                                 const teleop::JointVector& measured) noexcept {
  if (have_sent) {
    estimator_.update(sent, measured);
  } else {
    estimator_.update(teleop::JointVector::Constant(std::numeric_limits<double>::quiet_NaN()),
                      measured);
  }
  if (++cycles_since_estimate_ < kEstimateEveryCycles) {
    return -1.0;
  }
  cycles_since_estimate_ = 0;
  const control::LatencyEstimate e = estimator_.estimate();
  report_.identified_valid = e.valid;
  report_.identified_s = e.latency_s;
  report_.residual_rms = e.residual_rms;
  report_.excitation_s = e.excitation_s;
  if (!e.valid) {
    return -1.0;
  }
  if (reported_s_ < 0.0 || std::abs(e.latency_s - reported_s_) >= kReportChangeS) {
    reported_s_ = e.latency_s;
    report_edge_ = true;
  }
  return mode_ == LatencyMode::kIdentified ? e.latency_s : -1.0;
}

bool LatencyIdentifier::take_report_edge() noexcept {
  const bool edge = report_edge_;
  report_edge_ = false;
  return edge;
}

}  // namespace teleop::daemon
