// parse_control_request against every JSON number and type edge, hostile bytes, nesting and
// length: each line is either accepted with the expected fields or refused with its own message,
// and nothing but ControlProtocolError ever leaves the parser (an escaping nlohmann exception
// aborted the daemon).
#include "teleop/daemon/services/control_protocol.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace teleop::daemon {
namespace {

using nlohmann::json;
using namespace std::string_literals;

struct Refused {
  std::string line;
  const char* message;  // expected substring of the error
};

std::string record(const std::string& name_json) {
  return R"({"cmd":"record-start","file":)" + name_json + "}";
}

const std::vector<Refused>& refused_cases() {
  static const std::vector<Refused> kCases = {
      // Numbers a double cannot hold (nlohmann throws out_of_range, which used to escape).
      {R"({"cmd":"status","id":1e999})", "number out of range (numbers must fit a double)"},
      {R"({"cmd":"status","id":-1e999})", "number out of range"},
      {R"({"cmd":"set-scale","k":1e400})", "number out of range"},
      {R"({"cmd":"set-scale","k":-1e400})", "number out of range"},
      {R"({"cmd":"set-scale","k":1E+309})", "number out of range"},
      // Numbers that parse but are not an allowed k.
      {R"({"cmd":"set-scale","k":1e-400})", "out of range; allowed: 0.01 .. 100"},
      {R"({"cmd":"set-scale","k":-0})", "k = 0 out of range; allowed: 0.01 .. 100"},
      {R"({"cmd":"set-scale","k":-0.0})", "k = -0.0 out of range"},
      {R"({"cmd":"set-scale","k":0})", "k = 0 out of range"},
      {R"({"cmd":"set-scale","k":0.009999})", "k = 0.009999 out of range"},
      {R"({"cmd":"set-scale","k":100.00000001})", "out of range; allowed: 0.01 .. 100"},
      {R"({"cmd":"set-scale","k":1e308})", "k = 1e+308 out of range"},
      {R"({"cmd":"set-scale","k":18446744073709551615})", "k = 18446744073709551615 out of range"},
      {R"({"cmd":"set-scale","k":18446744073709551616})", "out of range; allowed: 0.01 .. 100"},
      {R"({"cmd":"set-scale","k":-9223372036854775809})", "out of range; allowed: 0.01 .. 100"},
      {R"({"cmd":"set-scale","k":123456789012345678901234567890123456789})", "out of range"},
      // Not JSON numbers at all.
      {R"({"cmd":"set-scale","k":NaN})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":nan})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":Infinity})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":-Infinity})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":inf})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":0x10})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":01})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":+1})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":.5})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":1.})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":1e})", "malformed JSON"},
      {R"({"cmd":"set-scale","k":--1})", "malformed JSON"},
      // Wrong types.
      {R"({"cmd":"set-scale","k":"2"})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale","k":"NaN"})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale","k":true})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale","k":null})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale","k":[2]})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale","k":{"v":2}})", "\"k\" must be a number"},
      {R"({"cmd":"set-scale"})", "missing \"k\""},
      {R"({"cmd":42})", "\"cmd\" must be a string"},
      {R"({"cmd":null})", "\"cmd\" must be a string"},
      {R"({"cmd":["status"]})", "\"cmd\" must be a string"},
      {R"({"cmd":{"status":1}})", "\"cmd\" must be a string"},
      {R"({"command":"status"})", "missing \"cmd\""},
      {R"({})", "missing \"cmd\""},
      {R"({"cmd":"STATUS"})", "unknown command \"STATUS\""},
      {R"({"cmd":"st\u0000atus"})", "unknown command \"st\\x00atus\""},
      {R"({"cmd":"\u001b[2J"})", "unknown command \"\\x1b[2J\""},
      {R"("status")", "request must be a JSON object"},
      {R"([{"cmd":"status"}])", "request must be a JSON object"},
      {"null", "request must be a JSON object"},
      {"42", "request must be a JSON object"},
      {"1e999", "number out of range"},
      // Ids: a string, a number or null only; bounded.
      {R"({"cmd":"status","id":true})", "\"id\" must be a string, a number or null, not boolean"},
      {R"({"cmd":"status","id":[1]})", "\"id\" must be a string, a number or null, not array"},
      {R"({"cmd":"status","id":{"a":1}})", "\"id\" must be a string, a number or null, not object"},
      {R"({"cmd":"status","id":")" + std::string(257, 'i') + "\"}", "\"id\" longer than 256 bytes"},
      // Keys.
      {R"({"cmd":"status","cmd":"engage"})", "key \"cmd\" given twice"},
      {R"({"cmd":"set-scale","k":2,"k":0.001})", "key \"k\" given twice"},
      {R"({"cmd":"status","x":1})", "unknown key \"x\" for status; allowed: cmd, id"},
      {R"({"cmd":"set-scale","kk":2})", "unknown key \"kk\" for set-scale; allowed: cmd, id, k"},
      {R"({"cmd":"engage","k":2})", "unknown key \"k\" for engage"},
      // Nesting (counted before the parser sees the line; brackets in strings do not count).
      {R"({"cmd":"status","id":[[[[[1]]]]]})", "request nested deeper than 4 levels"},
      {std::string(10000, '['), "request nested deeper than 4 levels"},
      {R"({"cmd":"status","id":{"a":{"b":{"c":{"d":1}}}}})", "nested deeper than 4 levels"},
      // Length, bytes, framing.
      {R"({"cmd":"status","id":")" + std::string(70000, 'x') + "\"}", "request longer than 65536"},
      {"", "malformed JSON"},
      {"   ", "malformed JSON"},
      {"not json", "malformed JSON"},
      {R"({"cmd":"status"} {"cmd":"engage"})", "malformed JSON"},
      {R"({"cmd":"status")", "malformed JSON"},
      {R"({"cmd":"status",})", "malformed JSON"},
      {R"({'cmd':'status'})", "malformed JSON"},
      {"{\"cmd\":\"st\xff\"}", "malformed JSON"},
      {"{\"cmd\":\"status\",\"id\":\"\xc3\x28\"}", "malformed JSON"},
      {"{\"cmd\":\"status\",\"id\":\"\xed\xa0\x80\"}", "malformed JSON"},
      {R"({"cmd":"status","id":"\ud800"})", "malformed JSON"},
      {"{\"cmd\":\"sta\0tus\"}"s, "request contains a NUL byte"},
      {"{\"cmd\":\"status\"}\0"s, "request contains a NUL byte"},
      {"\0"s, "request contains a NUL byte"},
      {"{\"cmd\":\"status\"}\r}", "malformed JSON"},
      {"{\"cmd\":\"a\nb\"}", "malformed JSON"},
      {"/* c */{\"cmd\":\"status\"}", "malformed JSON"},
      // Recording names: a plain file name in the recording directory.
      {R"({"cmd":"record-start"})", "missing \"file\""},
      {record(R"("")"), "\"file\" must be a non-empty string"},
      {record("5"), "\"file\" must be a non-empty string"},
      {record(R"(["a.csv"])"), "\"file\" must be a non-empty string"},
      {record(R"("/tmp/x.csv")"), "recording name \"/tmp/x.csv\" refused (it contains '/')"},
      {record(R"("../x.csv")"), "(it contains '/')"},
      {record(R"("a/../../x.csv")"), "(it contains '/')"},
      {record(R"("..")"), "(it starts with '.' or '-')"},
      {record(R"(".hidden.csv")"), "(it starts with '.' or '-')"},
      {record(R"("-rf.csv")"), "(it starts with '.' or '-')"},
      {record(R"("a\nb.csv")"),
       "recording name \"a\\x0ab.csv\" refused (it contains a character "
       "outside A-Z a-z 0-9 . _ -)"},
      {record(R"("a\u0000b.csv")"), "\"a\\x00b.csv\" refused"},
      {record(R"("a b.csv")"), "outside A-Z a-z 0-9 . _ -"},
      {record(R"("a\\b.csv")"), "\"a\\x5cb.csv\" refused"},
      {record(R"("r\u00e9.csv")"), "\"r\\xc3\\xa9.csv\" refused"},
      {record(R"("C:x.csv")"), "outside A-Z a-z 0-9 . _ -"},
      {record("\"" + std::string(129, 'a') + "\""),
       "(it is too long); allowed: a plain file name "
       "in the recording directory, 1..128"},
  };
  return kCases;
}

class RefusedRequest : public ::testing::TestWithParam<std::size_t> {};

TEST_P(RefusedRequest, GetsItsOwnMessageAndOnlyAControlProtocolError) {
  const Refused& c = refused_cases().at(GetParam());
  SCOPED_TRACE(printable_text(c.line, 120));
  try {
    (void)parse_control_request(c.line);
    FAIL() << "accepted";
  } catch (const ControlProtocolError& e) {
    EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos)
        << "expected '" << c.message << "', got: " << e.what();
    // The message makes a valid error reply line.
    const std::string line = error_reply(e.what());
    ASSERT_EQ(line.back(), '\n');
    const json reply = json::parse(line);
    EXPECT_EQ(reply["ok"], false);
  } catch (const std::exception& e) {
    FAIL() << "escaped as another exception: " << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(Table, RefusedRequest,
                         ::testing::Range<std::size_t>(0, refused_cases().size()));

TEST(AcceptedRequest, NumbersAtTheEdgesOfTheAllowedRanges) {
  struct Case {
    std::string line;
    double k;
  };
  const std::vector<Case> cases{
      {R"({"cmd":"set-scale","k":0.01})", 0.01},
      {R"({"cmd":"set-scale","k":100})", 100.0},
      {R"({"cmd":"set-scale","k":100.0})", 100.0},
      {R"({"cmd":"set-scale","k":1e-2})", 0.01},
      {R"({"cmd":"set-scale","k":2.5E+0})", 2.5},
      {R"({"cmd":"set-scale","k":25e-1})", 2.5},
      {R"({"cmd":"set-scale","k":3})", 3.0},
      {R"(  {"k":0.5,"cmd":"set-scale"}  )", 0.5},
      {"{\"cmd\":\"set-scale\",\"k\":4}\r", 4.0},
      {"\t{\"cmd\" : \"set-scale\" ,\n \"k\" : 4.5 }", 4.5},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.line);
    const ControlRequest r = parse_control_request(c.line);
    EXPECT_EQ(r.kind, RequestKind::kSetScale);
    EXPECT_DOUBLE_EQ(r.k, c.k);
  }
}

TEST(AcceptedRequest, IdsAreEchoedAsGiven) {
  EXPECT_TRUE(parse_control_request(R"({"cmd":"status"})").id.is_null());
  EXPECT_TRUE(parse_control_request(R"({"cmd":"status","id":null})").id.is_null());
  EXPECT_EQ(parse_control_request(R"({"cmd":"status","id":7})").id, 7);
  EXPECT_EQ(parse_control_request(R"({"cmd":"status","id":"a-1"})").id, "a-1");
  const std::string max_id(256, 'i');
  EXPECT_EQ(parse_control_request(R"({"cmd":"status","id":")" + max_id + "\"}").id, max_id);
  EXPECT_EQ(
      parse_control_request(R"({"cmd":"status","id":-9223372036854775808})").id.get<long long>(),
      std::numeric_limits<long long>::min());
  EXPECT_EQ(parse_control_request(R"({"cmd":"status","id":18446744073709551615})")
                .id.get<unsigned long long>(),
            std::numeric_limits<unsigned long long>::max());
  const json big =
      parse_control_request(R"({"cmd":"status","id":123456789012345678901234567890})").id;
  ASSERT_TRUE(big.is_number_float());
  EXPECT_DOUBLE_EQ(big.get<double>(), 1.2345678901234568e29);
  const json neg_zero = parse_control_request(R"({"cmd":"status","id":-0.0})").id;
  EXPECT_TRUE(std::signbit(neg_zero.get<double>()));
  EXPECT_DOUBLE_EQ(parse_control_request(R"({"cmd":"status","id":1.5e300})").id.get<double>(),
                   1.5e300);
  // Brackets and escaped quotes inside strings are not nesting.
  EXPECT_EQ(parse_control_request(R"({"cmd":"status","id":"[[[[[[{{{{{"})").id, "[[[[[[{{{{{");
  EXPECT_EQ(parse_control_request(R"({"cmd":"status","id":"\"[[[[[[\\"})").id, "\"[[[[[[\\");
  // The id reply echo is valid JSON whatever the id was.
  const ControlRequest r = parse_control_request(R"({"cmd":"status","id":"\u0000\u001b"})");
  EXPECT_EQ(json::parse(error_reply("x", r.id))["id"], r.id);
}

TEST(AcceptedRequest, RecordingNamesInsideTheRule) {
  const std::vector<std::string> names{
      "run-01.csv", "a", "A_b.c-d", "x..csv", "2026-12-15_run.csv", "a.CSV", std::string(128, 'a')};
  for (const std::string& name : names) {
    SCOPED_TRACE(name);
    const ControlRequest r = parse_control_request(record("\"" + name + "\""));
    EXPECT_EQ(r.kind, RequestKind::kRecordStart);
    EXPECT_EQ(r.file, name);
  }
}

TEST(AcceptedRequest, EveryCommandName) {
  const std::vector<std::pair<std::string, RequestKind>> cases{
      {"status", RequestKind::kStatus},          {"engage", RequestKind::kEngage},
      {"disengage", RequestKind::kDisengage},    {"fault-reset", RequestKind::kFaultReset},
      {"record-stop", RequestKind::kRecordStop},
  };
  for (const auto& [name, kind] : cases) {
    EXPECT_EQ(parse_control_request(R"({"cmd":")" + name + "\"}").kind, kind) << name;
  }
}

TEST(PrintableText, EscapesEveryByteOutsidePrintableAscii) {
  EXPECT_EQ(printable_text("ok.csv", 64), "ok.csv");
  EXPECT_EQ(printable_text("a\nb\x7f\xff\\"s, 64), "a\\x0ab\\x7f\\xff\\x5c");
  EXPECT_EQ(printable_text("\0"s, 64), "\\x00");
  EXPECT_EQ(printable_text("abcdef", 3), "abc...");
}

}  // namespace
}  // namespace teleop::daemon
