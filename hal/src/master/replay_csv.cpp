// CSV reading and writing of master recordings (format: docs/master-hal.md).
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "teleop/core/number_text.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/replay_master.hpp"

namespace teleop::hal {
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) {
    s.remove_prefix(1);
  }
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) {
    s.remove_suffix(1);
  }
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string_view::npos) {
      return out;
    }
    start = comma + 1;
  }
}

std::optional<double> to_double(std::string_view s) {
  double v = 0.0;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || ptr != s.data() + s.size() || s.empty()) {
    return std::nullopt;
  }
  return v;
}

[[noreturn]] void fail(const std::string& source, std::size_t line, const std::string& what) {
  throw MasterError("replay file '" + source + "' line " + std::to_string(line) + ": " + what);
}

/// As fail(), naming the 1-based column and its header name.
[[noreturn]] void fail_at(const std::string& source, std::size_t line, std::size_t column,
                          std::string_view name, const std::string& what) {
  throw MasterError("replay file '" + source + "' line " + std::to_string(line) + " column " +
                    std::to_string(column + 1) + " (" + std::string(name) + "): " + what);
}

/// Figures of a replay file's errors, with the 12 significant digits its time column can need.
std::string replay_figure(double v) {
  return teleop::format_number(v, 12);
}

/// Column roles and the names accepted for each (native first, then recorder spellings).
enum Role : std::uint8_t { kTime, kX, kY, kZ, kQw, kQx, kQy, kQz, kButtons, kRoles };
constexpr std::array<std::string_view, kRoles> kNativeNames{"t_s", "x_m", "y_m", "z_m",    "qw",
                                                            "qx",  "qy",  "qz",  "buttons"};

int role_of(std::string_view name, bool& time_in_ns) {
  for (int r = 0; r < kRoles; ++r) {
    if (name == kNativeNames[static_cast<std::size_t>(r)]) {
      return r;
    }
  }
  if (name == "time_s") {
    return kTime;
  }
  if (name == "t_ns" || name == "time_ns") {
    time_in_ns = true;
    return kTime;
  }
  if (name == "master_buttons") {
    return kButtons;
  }
  for (const std::string_view prefix : {"master_", "master_raw_"}) {
    if (name.substr(0, prefix.size()) != prefix) {
      continue;
    }
    const std::string_view rest = name.substr(prefix.size());
    for (int r = kX; r <= kQz; ++r) {
      if (rest == kNativeNames[static_cast<std::size_t>(r)]) {
        return r;
      }
    }
  }
  return -1;
}

bool is_header(const std::vector<std::string_view>& fields) {
  for (const std::string_view f : fields) {
    if (!to_double(f)) {
      return true;
    }
  }
  return false;
}

/// Where each role's field is in a line and what its header calls it, and the time unit.
struct ReplayColumns {
  std::array<int, kRoles> index{};         ///< 0-based field of each role, -1 when absent
  std::array<std::string, kRoles> name{};  ///< the role's column name (for the messages)
  bool time_in_ns{false};                  ///< the time column is t_ns / time_ns
  std::size_t n_fields{0};                 ///< fields of every line

  explicit ReplayColumns(std::size_t fields) : n_fields(fields) {
    index.fill(-1);
    for (std::size_t r = 0; r < kRoles; ++r) {
      name.at(r) = std::string(kNativeNames.at(r));
    }
  }
};

/// The columns a header line names (the first of each role counts); throws when a required one
/// is missing or the quaternion is given in part.
ReplayColumns columns_from_header(const std::vector<std::string_view>& fields,
                                  const std::string& source, std::size_t line_no) {
  ReplayColumns c(fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const int role = role_of(fields[i], c.time_in_ns);
    if (role >= 0 && c.index.at(static_cast<std::size_t>(role)) < 0) {
      c.index.at(static_cast<std::size_t>(role)) = static_cast<int>(i);
      c.name.at(static_cast<std::size_t>(role)) = std::string(fields[i]);
    }
  }
  for (const Role r : {kTime, kX, kY, kZ}) {
    if (c.index.at(r) < 0) {
      fail(source, line_no,
           "header has no column '" + std::string(kNativeNames.at(r)) +
               "' (required: t_s or t_ns, x_m, y_m, z_m; optional: qw, qx, qy, qz, "
               "buttons; recorder names master_x_m / master_raw_x_m also accepted)");
    }
  }
  const int quat =
      (c.index[kQw] >= 0) + (c.index[kQx] >= 0) + (c.index[kQy] >= 0) + (c.index[kQz] >= 0);
  if (quat != 0 && quat != 4) {
    fail(source, line_no, "header has only part of the quaternion (need qw, qx, qy, qz)");
  }
  return c;
}

/// The native columns in their order, for a file without a header (exactly 9 fields a line).
ReplayColumns positional_columns(std::size_t n_fields, const std::string& source,
                                 std::size_t line_no) {
  if (n_fields != kRoles) {
    fail(source, line_no,
         "no header line and " + std::to_string(n_fields) +
             " columns; without a header exactly 9 are expected: t_s,x_m,y_m,z_m,qw,qx,qy,"
             "qz,buttons");
  }
  ReplayColumns c(n_fields);
  for (int r = 0; r < kRoles; ++r) {
    c.index.at(static_cast<std::size_t>(r)) = r;
  }
  return c;
}

/// Throws when a line is longer than `limits.max_line_chars`.
void check_line_length(std::size_t chars, const ReplayLimits& limits, const std::string& source,
                       std::size_t line_no) {
  if (chars > limits.max_line_chars) {
    fail(source, line_no,
         std::to_string(chars) + " characters; allowed: at most " +
             std::to_string(limits.max_line_chars) + " per line");
  }
}

/// Throws when a line has more fields than `limits.max_columns`.
void check_field_count(std::size_t fields, const ReplayLimits& limits, const std::string& source,
                       std::size_t line_no) {
  if (fields > limits.max_columns) {
    fail(source, line_no,
         std::to_string(fields) + " columns; allowed: at most " +
             std::to_string(limits.max_columns));
  }
}

/// Throws when a data line has another number of fields than the first line, or there are
/// already `limits.max_rows` rows.
void check_data_line(std::size_t fields, const ReplayColumns& c, std::size_t rows,
                     const ReplayLimits& limits, const std::string& source, std::size_t line_no) {
  if (fields != c.n_fields) {
    fail(source, line_no,
         "expected " + std::to_string(c.n_fields) + " columns, found " + std::to_string(fields));
  }
  if (rows >= limits.max_rows) {
    fail(source, line_no,
         "more than " + std::to_string(limits.max_rows) + " data rows; allowed: at most " +
             std::to_string(limits.max_rows));
  }
}

/// Every used field of a data line: a finite number within its role's bounds (0 for the absent
/// roles). Throws naming the column and what is allowed.
std::array<double, kRoles> read_values(const std::vector<std::string_view>& fields,
                                       const ReplayColumns& c, const std::string& source,
                                       std::size_t line_no) {
  const double time_max = c.time_in_ns ? kReplayMaxTimeS * 1e9 : kReplayMaxTimeS;
  const std::array<std::pair<double, const char*>, kRoles> bounds{{
      {time_max, c.time_in_ns ? " [ns]" : " [s]"},
      {kReplayMaxPositionM, " [m]"},
      {kReplayMaxPositionM, " [m]"},
      {kReplayMaxPositionM, " [m]"},
      {kReplayMaxQuaternionComponent, ""},
      {kReplayMaxQuaternionComponent, ""},
      {kReplayMaxQuaternionComponent, ""},
      {kReplayMaxQuaternionComponent, ""},
      {255.0, ""},
  }};
  std::array<double, kRoles> v{};
  for (std::size_t r = 0; r < kRoles; ++r) {
    const int index = c.index.at(r);
    if (index < 0) {
      continue;
    }
    const auto col = static_cast<std::size_t>(index);
    const std::string_view f = fields[col];
    const std::optional<double> d = to_double(f);
    if (!d || !std::isfinite(*d)) {
      fail_at(source, line_no, col, c.name.at(r),
              "'" + std::string(f) + "' is not a finite number");
    }
    const double hi = bounds.at(r).first;
    const double lo = (r == kTime || r == kButtons) ? 0.0 : -hi;
    if (r == kButtons) {
      if (*d < lo || *d > hi || *d != std::floor(*d)) {
        fail_at(source, line_no, col, c.name.at(r),
                "'" + std::string(f) + "' is out of range; allowed: an integer bitmask 0..255");
      }
    } else if (*d < lo || *d > hi) {
      fail_at(source, line_no, col, c.name.at(r),
              "'" + std::string(f) + "' is out of range; allowed: " + replay_figure(lo) + ".." +
                  replay_figure(hi) + bounds.at(r).second);
    }
    v.at(r) = *d;
  }
  return v;
}

/// The row of a data line's values: its time after the previous row's and within
/// kReplayMaxSpanNs of the first row's, its quaternion's norm in range (then normalised).
ReplayRow make_row(const std::array<double, kRoles>& v, const ReplayColumns& c,
                   const std::vector<ReplayRow>& rows, const std::string& source,
                   std::size_t line_no) {
  ReplayRow row;
  row.line = line_no;
  // In range (<= 1e17 ns), so the conversion and every later difference fit in TimeNs.
  row.t_ns = static_cast<TimeNs>(std::llround(c.time_in_ns ? v[kTime] : v[kTime] * 1e9));
  const auto time_col = static_cast<std::size_t>(c.index[kTime]);
  if (!rows.empty() && row.t_ns <= rows.back().t_ns) {
    fail_at(source, line_no, time_col, c.name[kTime],
            "time " + replay_figure(static_cast<double>(row.t_ns) * 1e-9) +
                " s is not after the previous row's " +
                replay_figure(static_cast<double>(rows.back().t_ns) * 1e-9) + " s (line " +
                std::to_string(rows.back().line) + "); allowed: strictly increasing times");
  }
  if (!rows.empty() && row.t_ns - rows.front().t_ns > kReplayMaxSpanNs) {
    fail_at(source, line_no, time_col, c.name[kTime],
            "the recording spans " +
                replay_figure(static_cast<double>(row.t_ns - rows.front().t_ns) * 1e-9) +
                " s from its first row (line " + std::to_string(rows.front().line) +
                "); allowed: at most " +
                replay_figure(static_cast<double>(kReplayMaxSpanNs) * 1e-9) + " s (24 h)");
  }
  row.position_m = teleop::Vector3(v[kX], v[kY], v[kZ]);
  if (c.index[kQw] >= 0) {
    const teleop::Quaternion q(v[kQw], v[kQx], v[kQy], v[kQz]);
    const double norm = q.norm();
    if (norm < kReplayMinQuaternionNorm || norm > kReplayMaxQuaternionNorm) {
      fail_at(source, line_no, static_cast<std::size_t>(c.index[kQw]), "qw..qz",
              "the quaternion has norm " + replay_figure(norm) +
                  "; allowed: " + replay_figure(kReplayMinQuaternionNorm) + ".." +
                  replay_figure(kReplayMaxQuaternionNorm) + " (normalised on reading)");
    }
    row.orientation = q.normalized();
  }
  if (c.index[kButtons] >= 0) {
    row.buttons = static_cast<std::uint32_t>(v[kButtons]);
  }
  return row;
}

}  // namespace

std::vector<ReplayRow> parse_replay_csv(std::string_view text, const std::string& source,
                                        const ReplayLimits& limits) {
  std::optional<ReplayColumns> columns;  // from the first line that is not a comment
  std::vector<ReplayRow> rows;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view raw = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    check_line_length(raw.size(), limits, source, line_no);
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') {
      continue;
    }
    const std::vector<std::string_view> fields = split(line);
    check_field_count(fields.size(), limits, source, line_no);
    if (!columns) {
      if (is_header(fields)) {
        columns = columns_from_header(fields, source, line_no);
        continue;
      }
      columns = positional_columns(fields.size(), source, line_no);
    }
    check_data_line(fields.size(), *columns, rows.size(), limits, source, line_no);
    rows.push_back(
        make_row(read_values(fields, *columns, source, line_no), *columns, rows, source, line_no));
  }
  if (rows.empty()) {
    fail(source, line_no, "no data rows (expected a header and at least one row)");
  }
  return rows;
}

void write_replay_csv(std::ostream& out, const std::vector<ReplayRow>& rows) {
  std::ostringstream s;
  s << std::setprecision(std::numeric_limits<double>::max_digits10);
  s << "t_s,x_m,y_m,z_m,qw,qx,qy,qz,buttons\n";
  for (const ReplayRow& r : rows) {
    s << static_cast<double>(r.t_ns) * 1e-9 << ',' << r.position_m.x() << ',' << r.position_m.y()
      << ',' << r.position_m.z() << ',' << r.orientation.w() << ',' << r.orientation.x() << ','
      << r.orientation.y() << ',' << r.orientation.z() << ',' << r.buttons << '\n';
  }
  out << s.str();
}

}  // namespace teleop::hal
