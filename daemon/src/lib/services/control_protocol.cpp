// Control protocol parsing and JSON rendering (see control_protocol.hpp).
#include "teleop/daemon/services/control_protocol.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "control_fixture_requests.hpp"
#include "teleop/core/enum_names.hpp"
#include "teleop/daemon/exchange/task_limit_text.hpp"
#include "teleop/daemon/services/recorder.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;

json timing_json(const TimingStats& t) {
  return {{"p50_us", t.p50_us}, {"p99_us", t.p99_us}, {"max_us", t.max_us}};
}

json task_limit_json(const TaskLimitStatus& t) {
  return {{"limited", t.limited}, {"cause", limit_cause_text(t)}, {"cycles", t.cycles}};
}

const json& require(const json& request, const char* key, const char* what) {
  const auto it = request.find(key);
  if (it == request.end()) {
    throw ControlProtocolError(std::string("missing \"") + key + "\": " + what);
  }
  return *it;
}

/// Throws when arrays and objects nest deeper than kMaxRequestDepth (brackets inside strings do
/// not count). Runs before the JSON parser, so no depth of input reaches it.
void check_nesting(std::string_view line) {
  int depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (const char ch : line) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (ch == '\\') {
        escaped = true;
      } else if (ch == '"') {
        in_string = false;
      }
      continue;
    }
    if (ch == '"') {
      in_string = true;
    } else if (ch == '[' || ch == '{') {
      if (++depth > kMaxRequestDepth) {
        throw ControlProtocolError("request nested deeper than " +
                                   std::to_string(kMaxRequestDepth) +
                                   " levels; a request is one flat JSON object");
      }
    } else if (ch == ']' || ch == '}') {
      --depth;
    }
  }
}

/// Parses the line; every nlohmann exception becomes a ControlProtocolError. Duplicate keys of
/// the request object are refused (JSON leaves their meaning open).
json parse_json(std::string_view line) {
  std::string duplicate;
  std::vector<std::string> keys;
  const json::parser_callback_t on_event = [&](int depth, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::key && depth == 1 && parsed.is_string()) {
      const auto& key = parsed.get_ref<const std::string&>();
      if (std::find(keys.begin(), keys.end(), key) != keys.end()) {
        if (duplicate.empty()) {
          duplicate = key;
        }
      } else if (keys.size() < 16) {
        keys.push_back(key);
      }
    }
    return true;
  };
  json request;
  try {
    request = json::parse(line, on_event);
  } catch (const json::parse_error& e) {
    throw ControlProtocolError(std::string("malformed JSON: ") + e.what());
  } catch (const json::out_of_range& e) {
    throw ControlProtocolError(std::string("number out of range (numbers must fit a double): ") +
                               e.what());
  } catch (const json::exception& e) {
    throw ControlProtocolError(std::string("unreadable request: ") + e.what());
  }
  if (!duplicate.empty()) {
    throw ControlProtocolError("key \"" + duplicate + "\" given twice; give each key once");
  }
  return request;
}

/// Refuses keys the command does not take (a typo such as "kk" must not pass silently); the
/// fixture changes check their own (parse_fixture_request).
void check_keys(const json& request, RequestKind kind) {
  if (kind == RequestKind::kFixtureAxis || kind == RequestKind::kFixtureRegion ||
      kind == RequestKind::kFixtureClear) {
    return;
  }
  const char* extra = kind == RequestKind::kSetScale      ? "k"
                      : kind == RequestKind::kRecordStart ? "file"
                                                          : nullptr;
  for (const auto& item : request.items()) {
    const std::string& key = item.key();
    if (key == "cmd" || key == "id" || (extra != nullptr && key == extra)) {
      continue;
    }
    throw ControlProtocolError("unknown key \"" + printable_text(key, 64) + "\" for " +
                               std::string(to_string(kind)) + "; allowed: cmd, id" +
                               (extra != nullptr ? std::string(", ") + extra : std::string()));
  }
}

/// The id to echo back: null, a string of at most kMaxRequestIdBytes, or a number.
json read_id(const json& request) {
  const auto it = request.find("id");
  if (it == request.end() || it->is_null()) {
    return nullptr;
  }
  if (it->is_number()) {
    return *it;  // finite: the parser refuses what a double cannot hold
  }
  if (it->is_string()) {
    if (it->get_ref<const std::string&>().size() > kMaxRequestIdBytes) {
      throw ControlProtocolError("\"id\" longer than " + std::to_string(kMaxRequestIdBytes) +
                                 " bytes");
    }
    return *it;
  }
  throw ControlProtocolError("\"id\" must be a string, a number or null, not " +
                             std::string(it->type_name()));
}

}  // namespace

std::string printable_text(std::string_view text, std::size_t max_bytes) {
  std::string out;
  for (const char ch : text.substr(0, max_bytes)) {
    const auto byte = static_cast<unsigned char>(ch);
    if (byte >= 0x20 && byte < 0x7f && ch != '\\') {
      out += ch;
    } else {
      static constexpr std::array<char, 16> kHex{'0', '1', '2', '3', '4', '5', '6', '7',
                                                 '8', '9', 'a', 'b', 'c', 'd', 'e', 'f'};
      out += "\\x";
      out += kHex.at(byte >> 4U);
      out += kHex.at(byte & 0xfU);
    }
  }
  if (text.size() > max_bytes) {
    out += "...";
  }
  return out;
}

namespace {
constexpr teleop::EnumNames<RequestKind, 12> kRequestKindNames{{
    {RequestKind::kStatus, command_name::kStatus},
    {RequestKind::kEngage, command_name::kEngage},
    {RequestKind::kDisengage, command_name::kDisengage},
    {RequestKind::kFaultReset, command_name::kFaultReset},
    {RequestKind::kSetScale, command_name::kSetScale},
    {RequestKind::kForceReset, command_name::kForceReset},
    {RequestKind::kRecordStart, command_name::kRecordStart},
    {RequestKind::kRecordStop, command_name::kRecordStop},
    {RequestKind::kFixtureAxis, command_name::kFixtureAxis},
    {RequestKind::kFixtureRegion, command_name::kFixtureRegion},
    {RequestKind::kFixtureClear, command_name::kFixtureClear},
    {RequestKind::kFixtureList, command_name::kFixtureList},
}};
}  // namespace

std::string_view to_string(RequestKind kind) noexcept {
  return teleop::to_name(kRequestKindNames, kind);
}

ControlRequest parse_control_request(std::string_view line) {
  if (line.size() > kMaxRequestLineBytes) {
    throw ControlProtocolError("request longer than " + std::to_string(kMaxRequestLineBytes) +
                               " bytes");
  }
  if (line.find('\0') != std::string_view::npos) {
    // nlohmann stops at a NUL after the value; a request is text, so refuse it outright.
    throw ControlProtocolError("request contains a NUL byte; send one line of UTF-8 JSON text");
  }
  check_nesting(line);
  const json request = parse_json(line);
  if (!request.is_object()) {
    throw ControlProtocolError("request must be a JSON object like {\"cmd\": \"status\"}");
  }
  ControlRequest out;
  out.id = read_id(request);
  const json& cmd = require(request, "cmd", "the command name, e.g. {\"cmd\": \"status\"}");
  if (!cmd.is_string()) {
    throw ControlProtocolError("\"cmd\" must be a string");
  }
  const auto& name = cmd.get_ref<const std::string&>();
  const std::optional<RequestKind> kind = teleop::from_name(kRequestKindNames, name);
  if (!kind) {
    throw ControlProtocolError("unknown command \"" + printable_text(name, 64) +
                               "\"; allowed: " + teleop::joined_names(kRequestKindNames));
  }
  out.kind = *kind;
  check_keys(request, out.kind);
  if (out.kind == RequestKind::kSetScale) {
    const json& k = require(request, "k", "the motion scale, a number");
    if (!k.is_number()) {
      throw ControlProtocolError("\"k\" must be a number");
    }
    out.k = k.get<double>();
    if (!std::isfinite(out.k) || out.k < kMinScale || out.k > kMaxScale) {
      throw ControlProtocolError("k = " + k.dump() +
                                 " out of range; allowed: " + scale_range_text(" .. "));
    }
  }
  if (out.kind == RequestKind::kRecordStart) {
    const json& file = require(request, "file", "the recording file name");
    if (!file.is_string() || file.get_ref<const std::string&>().empty()) {
      throw ControlProtocolError("\"file\" must be a non-empty string");
    }
    const auto& name_text = file.get_ref<const std::string&>();
    if (const std::string problem = recording_name_problem(name_text); !problem.empty()) {
      throw ControlProtocolError("\"file\": " + problem);
    }
    out.file = name_text;
  }
  detail::parse_fixture_request(request, out);
  return out;
}

json status_to_json(const StatusSnapshot& s) {
  json drives = json::array();
  for (std::size_t i = 0; i < s.drive_count && i < kMaxStatusDrives; ++i) {
    const DriveReport& d = s.drives[i];
    drives.push_back({{"node_id", d.node_id},
                      {"bus", d.bus},
                      {"state", std::string(fixed_text(d.state))},
                      {"enabled", d.enabled},
                      {"fault", d.fault},
                      {"statusword", d.statusword},
                      {"position", d.position},
                      {"command", d.command}});
  }
  json buses = json::array();
  for (std::size_t i = 0; i < s.bus_count && i < kMaxStatusBuses; ++i) {
    const BusStatus& b = s.buses[i];
    buses.push_back({{"name", std::string(fixed_text(b.name))},
                     {"load_percent", b.load_percent},
                     {"bus_off", b.bus_off}});
  }
  return {{"t_s", static_cast<double>(s.t_ns) * 1e-9},
          {"state", std::string(to_string(s.state))},
          {"reason", std::string(fixed_text(s.reason))},
          {"master_valid", s.master_valid},
          {"master",
           {{"status", std::string(fixed_text(s.master_status))},
            {"message", std::string(fixed_text(s.master_message))},
            {"force_fault", s.master_force_fault}}},
          {"clutch_engaged", s.clutch_engaged},
          {"scale_k", s.scale_k},
          {"loop",
           {{"cycles", s.loop.cycles},
            {"overruns", s.loop.overruns},
            {"stalls", s.loop.stalls},
            {"longest_stall_ms", s.loop.longest_stall_ms},
            {"period_us", s.loop.period_us},
            {"wake_latency", timing_json(s.loop.wake_latency)},
            {"compute", timing_json(s.loop.compute)},
            {"sample_age", timing_json(s.loop.sample_age)}}},
          {"tracking_error",
           {{"current_m", s.tracking_error_m},
            {"rms_m", s.tracking_error_rms_m},
            {"max_m", s.tracking_error_max_m},
            {"command_rms_m", s.command_error_rms_m},
            {"command_max_m", s.command_error_max_m},
            {"hand",
             {{"measured_rms_m", s.hand_error_rms_m},
              {"measured_max_m", s.hand_error_max_m},
              {"measured_settled_max_m", s.hand_error_settled_max_m},
              {"command_rms_m", s.hand_command_error_rms_m},
              {"command_max_m", s.hand_command_error_max_m}}}}},
          {"latency",
           {{"mode", std::string(teleop::to_name(kLatencyModeNames, s.latency.mode))},
            {"configured_s", s.latency.configured_s},
            {"identified_valid", s.latency.identified_valid},
            {"identified_s", s.latency.identified_s},
            {"identified_residual", s.latency.residual_rms},
            {"excitation_s", s.latency.excitation_s},
            {"compensated_s", s.latency.compensated_s}}},
          {"ik",
           {{"tip", task_limit_json(s.tip_limit)},
            {"orientation", task_limit_json(s.orientation_limit)}}},
          {"guard",
           {{"master_speed_m_s", s.master_speed_m_s},
            {"tip_speed_limited_cycles", s.tip_speed_limited_cycles}}},
          {"fixtures", fixtures_to_json(s.fixtures)},
          {"haptics", haptics_to_json(s.haptics)},
          {"drives", drives},
          {"buses", buses}};
}

std::string error_reply(std::string_view message, const json& id) {
  json reply = {{"ok", false}, {"error", std::string(message)}};
  if (!id.is_null()) {
    reply["id"] = id;
  }
  return reply.dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace teleop::daemon
