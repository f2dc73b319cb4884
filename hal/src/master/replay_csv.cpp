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

}  // namespace

std::vector<ReplayRow> parse_replay_csv(std::string_view text, const std::string& source,
                                        const ReplayLimits& limits) {
  std::array<int, kRoles> column{};
  column.fill(-1);
  std::array<std::string, kRoles> name{};
  for (std::size_t r = 0; r < kRoles; ++r) {
    name.at(r) = std::string(kNativeNames.at(r));
  }
  bool time_in_ns = false;
  bool have_columns = false;
  std::size_t n_fields = 0;
  std::vector<ReplayRow> rows;
  std::size_t line_no = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    const std::size_t eol = std::min(text.find('\n', pos), text.size());
    const std::string_view raw = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (raw.size() > limits.max_line_chars) {
      fail(source, line_no,
           std::to_string(raw.size()) + " characters; allowed: at most " +
               std::to_string(limits.max_line_chars) + " per line");
    }
    const std::string_view line = trim(raw);
    if (line.empty() || line.front() == '#') {
      continue;
    }
    const std::vector<std::string_view> fields = split(line);
    if (fields.size() > limits.max_columns) {
      fail(source, line_no,
           std::to_string(fields.size()) + " columns; allowed: at most " +
               std::to_string(limits.max_columns));
    }
    if (!have_columns) {
      have_columns = true;
      n_fields = fields.size();
      if (is_header(fields)) {
        for (std::size_t i = 0; i < fields.size(); ++i) {
          const int role = role_of(fields[i], time_in_ns);
          if (role >= 0 && column.at(static_cast<std::size_t>(role)) < 0) {
            column.at(static_cast<std::size_t>(role)) = static_cast<int>(i);
            name.at(static_cast<std::size_t>(role)) = std::string(fields[i]);
          }
        }
        for (const Role r : {kTime, kX, kY, kZ}) {
          if (column.at(r) < 0) {
            fail(source, line_no,
                 "header has no column '" + std::string(kNativeNames.at(r)) +
                     "' (required: t_s or t_ns, x_m, y_m, z_m; optional: qw, qx, qy, qz, "
                     "buttons; recorder names master_x_m / master_raw_x_m also accepted)");
          }
        }
        const int quat =
            (column[kQw] >= 0) + (column[kQx] >= 0) + (column[kQy] >= 0) + (column[kQz] >= 0);
        if (quat != 0 && quat != 4) {
          fail(source, line_no, "header has only part of the quaternion (need qw, qx, qy, qz)");
        }
        continue;
      }
      if (n_fields != kRoles) {
        fail(source, line_no,
             "no header line and " + std::to_string(n_fields) +
                 " columns; without a header exactly 9 are expected: t_s,x_m,y_m,z_m,qw,qx,qy,"
                 "qz,buttons");
      }
      for (int r = 0; r < kRoles; ++r) {
        column.at(static_cast<std::size_t>(r)) = r;
      }
    }
    if (fields.size() != n_fields) {
      fail(source, line_no,
           "expected " + std::to_string(n_fields) + " columns, found " +
               std::to_string(fields.size()));
    }
    if (rows.size() >= limits.max_rows) {
      fail(source, line_no,
           "more than " + std::to_string(limits.max_rows) + " data rows; allowed: at most " +
               std::to_string(limits.max_rows));
    }
    // Every used field: a finite number within its role's bounds.
    const double time_max = time_in_ns ? kReplayMaxTimeS * 1e9 : kReplayMaxTimeS;
    const std::array<std::pair<double, const char*>, kRoles> bounds{{
        {time_max, time_in_ns ? " [ns]" : " [s]"},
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
      const int c = column.at(r);
      if (c < 0) {
        continue;
      }
      const auto col = static_cast<std::size_t>(c);
      const std::string_view f = fields[col];
      const std::optional<double> d = to_double(f);
      if (!d || !std::isfinite(*d)) {
        fail_at(source, line_no, col, name.at(r),
                "'" + std::string(f) + "' is not a finite number");
      }
      const double hi = bounds.at(r).first;
      const double lo = (r == kTime || r == kButtons) ? 0.0 : -hi;
      if (r == kButtons) {
        if (*d < lo || *d > hi || *d != std::floor(*d)) {
          fail_at(source, line_no, col, name.at(r),
                  "'" + std::string(f) + "' is out of range; allowed: an integer bitmask 0..255");
        }
      } else if (*d < lo || *d > hi) {
        fail_at(source, line_no, col, name.at(r),
                "'" + std::string(f) + "' is out of range; allowed: " + replay_figure(lo) + ".." +
                    replay_figure(hi) + bounds.at(r).second);
      }
      v.at(r) = *d;
    }
    ReplayRow row;
    row.line = line_no;
    // In range (<= 1e17 ns), so the conversion and every later difference fit in TimeNs.
    row.t_ns = static_cast<TimeNs>(std::llround(time_in_ns ? v[kTime] : v[kTime] * 1e9));
    const auto time_col = static_cast<std::size_t>(column[kTime]);
    if (!rows.empty() && row.t_ns <= rows.back().t_ns) {
      fail_at(source, line_no, time_col, name[kTime],
              "time " + replay_figure(static_cast<double>(row.t_ns) * 1e-9) +
                  " s is not after the previous row's " +
                  replay_figure(static_cast<double>(rows.back().t_ns) * 1e-9) + " s (line " +
                  std::to_string(rows.back().line) + "); allowed: strictly increasing times");
    }
    if (!rows.empty() && row.t_ns - rows.front().t_ns > kReplayMaxSpanNs) {
      fail_at(source, line_no, time_col, name[kTime],
              "the recording spans " +
                  replay_figure(static_cast<double>(row.t_ns - rows.front().t_ns) * 1e-9) +
                  " s from its first row (line " + std::to_string(rows.front().line) +
                  "); allowed: at most " +
                  replay_figure(static_cast<double>(kReplayMaxSpanNs) * 1e-9) + " s (24 h)");
    }
    row.position_m = teleop::Vector3(v[kX], v[kY], v[kZ]);
    if (column[kQw] >= 0) {
      const teleop::Quaternion q(v[kQw], v[kQx], v[kQy], v[kQz]);
      const double norm = q.norm();
      if (norm < kReplayMinQuaternionNorm || norm > kReplayMaxQuaternionNorm) {
        fail_at(source, line_no, static_cast<std::size_t>(column[kQw]), "qw..qz",
                "the quaternion has norm " + replay_figure(norm) +
                    "; allowed: " + replay_figure(kReplayMinQuaternionNorm) + ".." +
                    replay_figure(kReplayMaxQuaternionNorm) + " (normalised on reading)");
      }
      row.orientation = q.normalized();
    }
    if (column[kButtons] >= 0) {
      row.buttons = static_cast<std::uint32_t>(v[kButtons]);
    }
    rows.push_back(row);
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
