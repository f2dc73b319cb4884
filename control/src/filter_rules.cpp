// Rules of the filter parameters (one place: constructors and the configuration loader use them).
#include "teleop/control/filter_rules.hpp"

#include <cmath>

#include "teleop/control/parameter_error.hpp"
#include "teleop/control/vector_filter.hpp"
#include "teleop/core/number_text.hpp"

namespace teleop::control {

std::vector<FieldIssue> moving_average_issues(int order) {
  std::vector<FieldIssue> out;
  if (order < 1 || order > 100000) {
    out.push_back({"order", "moving_average order " + std::to_string(order) +
                                " is not allowed; allowed: 1..100000 samples"});
  }
  return out;
}

std::vector<FieldIssue> butterworth_issues(double cutoff_hz, double sample_rate_hz) {
  std::vector<FieldIssue> out;
  if (!(sample_rate_hz > 0.0) || !std::isfinite(sample_rate_hz)) {
    out.push_back({"sample_rate_hz", "butterworth sample rate " + format_number(sample_rate_hz) +
                                         " Hz is not allowed; allowed: > 0 Hz"});
    return out;
  }
  if (!(cutoff_hz > 0.0) || !(cutoff_hz < 0.5 * sample_rate_hz)) {
    out.push_back(
        {"cutoff_hz", "butterworth cutoff " + format_number(cutoff_hz) +
                          " Hz is not allowed; allowed: > 0 and < half the sample rate (" +
                          format_number(0.5 * sample_rate_hz) + " Hz at " +
                          format_number(sample_rate_hz) + " Hz)"});
  }
  return out;
}

std::vector<FieldIssue> one_euro_issues(double min_cutoff_hz, double beta, double d_cutoff_hz) {
  std::vector<FieldIssue> out;
  if (!(min_cutoff_hz > 0.0) || !std::isfinite(min_cutoff_hz)) {
    out.push_back({"min_cutoff_hz", "one_euro min cutoff " + format_number(min_cutoff_hz) +
                                        " Hz is not allowed; allowed: > 0 Hz"});
  }
  if (!(beta >= 0.0) || !std::isfinite(beta)) {
    out.push_back(
        {"beta", "one_euro beta " + format_number(beta) + " is not allowed; allowed: >= 0"});
  }
  if (!(d_cutoff_hz > 0.0) || !std::isfinite(d_cutoff_hz)) {
    out.push_back({"derivative_cutoff_hz", "one_euro derivative cutoff " +
                                               format_number(d_cutoff_hz) +
                                               " Hz is not allowed; allowed: > 0 Hz"});
  }
  return out;
}

void throw_if_invalid(const std::string& what, const std::vector<FieldIssue>& issues) {
  if (!issues.empty()) {
    throw ParameterError(what + ": " + describe(issues));
  }
}

std::vector<FieldIssue> validate(const FilterConfig& config, double sample_rate_hz) {
  switch (config.type) {
    case FilterKind::kNone:
      break;
    case FilterKind::kMovingAverage:
      return moving_average_issues(config.order);
    case FilterKind::kButterworth:
      return butterworth_issues(config.cutoff_hz, sample_rate_hz);
    case FilterKind::kOneEuro:
      return one_euro_issues(config.min_cutoff_hz, config.beta, config.derivative_cutoff_hz);
    case FilterKind::kTremorCanceller:
      return tremor_model_issues(tremor_model_config(config, sample_rate_hz));
  }
  return {};
}

}  // namespace teleop::control
