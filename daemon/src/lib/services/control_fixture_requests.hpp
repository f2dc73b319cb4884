#pragma once
// The fixture requests of the control protocol (control_protocol.hpp): fixture-axis,
// fixture-region, fixture-clear. Private to the protocol's parser.
#include <nlohmann/json.hpp>

#include "teleop/daemon/services/control_protocol.hpp"

namespace teleop::daemon::detail {

/// Reads the keys of a fixture request (`out.kind` one of kFixtureAxis, kFixtureRegion,
/// kFixtureClear) into `out.fixture`: refuses every key the request does not take (for a region,
/// the keys of another shape), arrays that are not 3 numbers, numbers outside the ranges of the
/// YAML keys under `fixtures:` and what the fixture's own rules refuse regardless of the
/// workspace (an axis shorter than kMinAxisLengthM, a zero normal, a box min >= max). Throws
/// ControlProtocolError.
void parse_fixture_request(const nlohmann::json& request, ControlRequest& out);

}  // namespace teleop::daemon::detail
