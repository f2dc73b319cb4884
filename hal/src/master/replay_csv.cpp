// CSV reading and writing of master recordings (format: docs/master-hal.md).
#include <array>
#include <charconv>
#include <cmath>
#include <iomanip>
#include <istream>
#include <limits>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/hal/master_error.hpp"
#include "teleop/hal/replay_master.hpp"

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

std::vector<ReplayRow> parse_replay_csv(std::istream& in, const std::string& source) {
  std::array<int, kRoles> column{};
  column.fill(-1);
  bool time_in_ns = false;
  bool have_columns = false;
  std::size_t n_fields = 0;
  std::vector<ReplayRow> rows;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string_view text = trim(line);
    if (text.empty() || text.front() == '#') {
      continue;
    }
    const std::vector<std::string_view> fields = split(text);
    if (!have_columns) {
      have_columns = true;
      n_fields = fields.size();
      if (is_header(fields)) {
        for (std::size_t i = 0; i < fields.size(); ++i) {
          const int role = role_of(fields[i], time_in_ns);
          if (role >= 0 && column[static_cast<std::size_t>(role)] < 0) {
            column[static_cast<std::size_t>(role)] = static_cast<int>(i);
          }
        }
        for (const Role r : {kTime, kX, kY, kZ}) {
          if (column[r] < 0) {
            fail(source, line_no,
                 "header has no column '" + std::string(kNativeNames[r]) +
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
        column[static_cast<std::size_t>(r)] = r;
      }
    }
    if (fields.size() != n_fields) {
      fail(source, line_no,
           "expected " + std::to_string(n_fields) + " columns, found " +
               std::to_string(fields.size()));
    }
    std::array<double, kRoles> v{};
    for (int r = 0; r < kRoles; ++r) {
      const int c = column[static_cast<std::size_t>(r)];
      if (c < 0) {
        continue;
      }
      const std::string_view f = fields[static_cast<std::size_t>(c)];
      const std::optional<double> d = to_double(f);
      if (!d || !std::isfinite(*d)) {
        fail(source, line_no,
             "column " + std::to_string(c + 1) + " (" +
                 std::string(kNativeNames[static_cast<std::size_t>(r)]) + "): '" + std::string(f) +
                 "' is not a finite number");
      }
      v[static_cast<std::size_t>(r)] = *d;
    }
    ReplayRow row;
    row.line = line_no;
    const double t = v[kTime];
    row.t_ns = static_cast<TimeNs>(std::llround(time_in_ns ? t : t * 1e9));
    if (!rows.empty() && row.t_ns <= rows.back().t_ns) {
      fail(source, line_no,
           "time " + std::to_string(t) + " does not increase (previous row: line " +
               std::to_string(rows.back().line) + ")");
    }
    row.position_m = control::Vector3(v[kX], v[kY], v[kZ]);
    if (column[kQw] >= 0) {
      const control::Quaternion q(v[kQw], v[kQx], v[kQy], v[kQz]);
      if (q.norm() < 0.5 || q.norm() > 1.5) {
        fail(source, line_no,
             "quaternion (qw, qx, qy, qz) has norm " + std::to_string(q.norm()) +
                 ", expected a unit quaternion");
      }
      row.orientation = q.normalized();
    }
    if (column[kButtons] >= 0) {
      const double b = v[kButtons];
      if (b < 0.0 || b > 255.0 || b != std::floor(b)) {
        fail(source, line_no,
             "buttons '" + std::string(fields[static_cast<std::size_t>(column[kButtons])]) +
                 "' is not a bitmask 0..255");
      }
      row.buttons = static_cast<std::uint32_t>(b);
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
