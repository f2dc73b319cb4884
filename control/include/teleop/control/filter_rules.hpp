#pragma once
// The parameter rules of the filters, as pure functions: the filter constructors throw with these
// issues, and the configuration loader reports the same issues against the YAML keys. Field names
// are those of FilterConfig (vector_filter.hpp), which are the keys.
#include <string>
#include <vector>

#include "teleop/core/field_issue.hpp"

namespace teleop::control {

/// Moving average: order 1..100000 samples (field "order").
std::vector<FieldIssue> moving_average_issues(int order);
/// Butterworth: sample rate > 0 ("sample_rate_hz"), 0 < cutoff < rate / 2 ("cutoff_hz").
std::vector<FieldIssue> butterworth_issues(double cutoff_hz, double sample_rate_hz);
/// One Euro: min cutoff > 0 ("min_cutoff_hz"), beta >= 0 ("beta"), derivative cutoff > 0
/// ("derivative_cutoff_hz"), all finite.
std::vector<FieldIssue> one_euro_issues(double min_cutoff_hz, double beta, double d_cutoff_hz);

/// Throws ParameterError "`what`: field: message; ..." when `issues` is not empty.
void throw_if_invalid(const std::string& what, const std::vector<FieldIssue>& issues);

}  // namespace teleop::control
