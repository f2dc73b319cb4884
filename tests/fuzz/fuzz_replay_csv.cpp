// Fuzz target: the replay master's CSV parser (parse_replay_csv), its writer, and ReplayMaster's
// preparation of the rows (open() on the same text written to a private temporary file).
// Invariants: errors are MasterError only, naming the source; a parsed recording has at least one
// row, strictly increasing times whose differences to the first row fit in TimeNs, finite
// positions, unit quaternions and 8-bit button masks; writing it and parsing the result gives the
// same rows (times within 1 ns, or 4e-16 relative beyond 52 days); open() accepts it and its pass
// length is non-negative.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_check.hpp"
#include "teleop/hal/core/clock.hpp"
#include "teleop/hal/master/master_error.hpp"
#include "teleop/hal/master/replay_master.hpp"

namespace {

namespace th = teleop::hal;

void check_rows(const std::vector<th::ReplayRow>& rows) {
  FUZZ_CHECK(!rows.empty(), "a parsed recording has rows");
  const th::TimeNs t0 = rows.front().t_ns;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const th::ReplayRow& r = rows[i];
    th::TimeNs since_first = 0;
    FUZZ_CHECK(!__builtin_sub_overflow(r.t_ns, t0, &since_first),
               "row " + std::to_string(i) + " (line " + std::to_string(r.line) +
                   "): time since the first row overflows TimeNs");
    if (i > 0) {
      FUZZ_CHECK(r.t_ns > rows[i - 1].t_ns, "times increase strictly");
      FUZZ_CHECK(r.line > rows[i - 1].line, "line numbers increase");
    }
    FUZZ_CHECK(r.position_m.allFinite(), "positions are finite");
    FUZZ_CHECK(std::abs(r.orientation.norm() - 1.0) < 1e-9, "orientation is a unit quaternion");
    FUZZ_CHECK(r.buttons <= 255U, "buttons are an 8-bit mask");
  }
}

/// A temporary file of this process for ReplayMaster::open(); removed at exit.
class TempFile {
 public:
  TempFile() : path_("/tmp/teleop-fuzz-replay-" + std::to_string(::getpid()) + ".csv") {}
  ~TempFile() { (void)std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  [[nodiscard]] const std::string& path() const { return path_; }

 private:
  std::string path_;
};

void check_open(const std::string& text, const std::vector<th::ReplayRow>& rows) {
  static const TempFile file;
  {
    std::ofstream out(file.path(), std::ios::binary | std::ios::trunc);
    out << text;
    FUZZ_CHECK(out.good(), "temporary replay file written");
  }
  th::MasterConfig config;
  config.backend = th::MasterBackend::kReplay;
  config.replay.path = file.path();
  config.replay.loop = (text.size() % 2) == 1;
  th::SimClock clock(1'000'000'000);
  th::ReplayMaster master(config, clock);
  try {
    master.open();
  } catch (const th::MasterError& e) {
    FUZZ_CHECK(false, std::string("open() refused what the parser accepted: ") + e.what());
  }
  FUZZ_CHECK(master.rows().size() == rows.size(), "open() keeps every row");
  FUZZ_CHECK(master.pass_ns() >= 0, "the pass length is not negative");
}

/// parse_replay_csv on the text, through whichever entry point the parser has: the text itself
/// (string_view) or a stream over it.
template <typename Text>
std::vector<th::ReplayRow> parse(const Text& text, const std::string& source) {
  if constexpr (requires { th::parse_replay_csv(text, source); }) {
    return th::parse_replay_csv(text, source);
  } else {
    // A stream type that depends on Text, so this branch is only compiled when it is taken.
    std::basic_istringstream<typename Text::value_type> in{std::string(text)};
    return th::parse_replay_csv(in, source);
  }
}

}  // namespace

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<th::ReplayRow> rows;
  try {
    rows = parse(std::string_view(text), "fuzz.csv");
  } catch (const th::MasterError& e) {
    FUZZ_CHECK(std::string(e.what()).find("fuzz.csv") != std::string::npos,
               std::string("the error names the file: ") + e.what());
    return 0;
  }
  check_rows(rows);
  std::ostringstream written;
  th::write_replay_csv(written, rows);
  const std::string rewritten = written.str();
  std::vector<th::ReplayRow> again;
  try {
    again = parse(std::string_view(rewritten), "rewritten.csv");
  } catch (const th::MasterError& e) {
    FUZZ_CHECK(false, std::string("the writer's output does not parse: ") + e.what());
  }
  FUZZ_CHECK(again.size() == rows.size(), "the round trip keeps every row");
  for (std::size_t i = 0; i < rows.size(); ++i) {
    // The writer prints seconds with 17 digits: exact to 1 ns up to ~2^52 ns (52 days), then
    // to a relative 4e-16.
    const double dt = std::abs(static_cast<double>(again[i].t_ns - rows[i].t_ns));
    const double tolerance = std::max(1.0, 4e-16 * std::abs(static_cast<double>(rows[i].t_ns)));
    FUZZ_CHECK(dt <= tolerance, "the round trip keeps the time of row " + std::to_string(i));
    FUZZ_CHECK(again[i].position_m == rows[i].position_m, "the round trip keeps positions");
    FUZZ_CHECK(again[i].orientation.coeffs().isApprox(rows[i].orientation.coeffs(), 1e-12),
               "the round trip keeps orientations");
    FUZZ_CHECK(again[i].buttons == rows[i].buttons, "the round trip keeps buttons");
  }
  check_open(text, rows);
  return 0;
}
