#pragma once
// CSV form of TelemetryRecord (docs/recording.md): one header line of column names, one row per
// record, comma-separated, '.' decimal point, "nan" for unknown values.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/daemon/exchange/telemetry_record.hpp"

namespace teleop::daemon {

/// Column names in file order (t_s, cycle, state, clutch, master_buttons, k_x, k_y, k_z,
/// master_raw_x_m, ..., passivity_energy_j).
[[nodiscard]] const std::vector<std::string>& telemetry_columns();

/// The header line (names joined by ',', ending in '\n').
[[nodiscard]] std::string telemetry_csv_header();

/// Appends one row for `record` (ending in '\n'); `t0_ns` is subtracted from t_ns to give t_s.
void append_telemetry_csv_row(const TelemetryRecord& record, std::int64_t t0_ns, std::string& out);

}  // namespace teleop::daemon
