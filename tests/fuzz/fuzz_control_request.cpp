// Fuzz target: the control socket's request parser (parse_control_request) and the replies built
// from what it returns, line by line as the server splits its input.
// Invariants: the parser throws nothing but ControlProtocolError; a parsed request names a known
// command, set-scale carries a finite k within [kMinScale, kMaxScale], record-start a non-empty
// file name, other commands neither; parsing is deterministic; every reply the server would
// build from the result (error or ok, with the echoed id) is one line of valid JSON.
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "fuzz_check.hpp"
#include "teleop/daemon/services/control_protocol.hpp"

namespace {

using nlohmann::json;
namespace td = teleop::daemon;

/// Longest request line the server accepts (ControlServerConfig::max_request_bytes).
constexpr std::size_t kMaxLine = 4096;

/// `line` is one newline-terminated reply holding a JSON object; returns it.
json check_reply_line(const std::string& line) {
  FUZZ_CHECK(!line.empty() && line.back() == '\n', "a reply ends with one newline: " + line);
  FUZZ_CHECK(line.find('\n') == line.size() - 1, "a reply is one line: " + line);
  json parsed;
  try {
    parsed = json::parse(line);
  } catch (const json::exception& e) {
    FUZZ_CHECK(false, "reply is not valid JSON (" + std::string(e.what()) + "): " + line);
  }
  FUZZ_CHECK(parsed.is_object(), "a reply is a JSON object: " + line);
  return parsed;
}

void check_line(std::string_view line) {
  td::ControlRequest req;
  try {
    req = td::parse_control_request(line);
  } catch (const td::ControlProtocolError& e) {
    const std::string message = e.what();
    FUZZ_CHECK(!message.empty(), "an error names what is wrong");
    const json reply = check_reply_line(td::error_reply(message));
    FUZZ_CHECK(reply.at("ok") == false, "an error reply says ok: false");
    return;
  }
  const std::string_view cmd = td::to_string(req.kind);
  FUZZ_CHECK(cmd != "unknown", "a parsed request has a known kind");
  if (req.kind == td::RequestKind::kSetScale) {
    FUZZ_CHECK(std::isfinite(req.k) && req.k >= td::kMinScale && req.k <= td::kMaxScale,
               "set-scale k within [0.01, 100], got " + std::to_string(req.k));
  } else {
    FUZZ_CHECK(req.k == 0.0, "only set-scale carries k");
  }
  if (req.kind == td::RequestKind::kRecordStart) {
    FUZZ_CHECK(!req.file.empty(), "record-start carries a file name");
  } else {
    FUZZ_CHECK(req.file.empty(), "only record-start carries a file name");
  }
  const td::ControlRequest again = td::parse_control_request(line);
  FUZZ_CHECK(again.kind == req.kind && again.file == req.file &&
                 (again.k == req.k || (std::isnan(again.k) && std::isnan(req.k))),
             "parsing is deterministic");
  // The replies the server builds around the request, as ControlServer::handle_line does.
  json ok = {{"ok", true}, {"cmd", std::string(cmd)}};
  if (!req.id.is_null()) {
    ok["id"] = req.id;
  }
  const json reply =
      check_reply_line(ok.dump(-1, ' ', false, json::error_handler_t::replace) + "\n");
  FUZZ_CHECK(reply.at("cmd") == std::string(cmd), "the reply names the command");
  FUZZ_CHECK(req.id.is_null() || reply.contains("id"), "the reply echoes the id");
  (void)check_reply_line(td::error_reply("refused", req.id));
}

}  // namespace

// NOLINTNEXTLINE(readability-identifier-naming): the libFuzzer entry point's fixed name.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::size_t start = 0;
  while (start <= input.size()) {
    std::size_t end = input.find('\n', start);
    if (end == std::string_view::npos) {
      end = input.size();
    }
    const std::string_view line = input.substr(start, end - start);
    if (!line.empty() && line.size() <= kMaxLine) {
      check_line(line);
    }
    start = end + 1;
  }
  return 0;
}
