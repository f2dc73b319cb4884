// Control protocol parsing and JSON rendering (see control_protocol.hpp).
#include "teleop/daemon/control_protocol.hpp"

#include <cmath>

namespace teleop::daemon {
namespace {

using nlohmann::json;

json timing_json(const TimingStats& t) {
  return {{"p50_us", t.p50_us}, {"p99_us", t.p99_us}, {"max_us", t.max_us}};
}

const json& require(const json& request, const char* key, const char* what) {
  const auto it = request.find(key);
  if (it == request.end()) {
    throw ControlProtocolError(std::string("missing \"") + key + "\": " + what);
  }
  return *it;
}

}  // namespace

std::string_view to_string(RequestKind kind) noexcept {
  switch (kind) {
    case RequestKind::kStatus:
      return "status";
    case RequestKind::kEngage:
      return "engage";
    case RequestKind::kDisengage:
      return "disengage";
    case RequestKind::kFaultReset:
      return "fault-reset";
    case RequestKind::kSetScale:
      return "set-scale";
    case RequestKind::kRecordStart:
      return "record-start";
    case RequestKind::kRecordStop:
      return "record-stop";
  }
  return "unknown";
}

ControlRequest parse_control_request(std::string_view line) {
  json request;
  try {
    request = json::parse(line);
  } catch (const json::parse_error& e) {
    throw ControlProtocolError(std::string("malformed JSON: ") + e.what());
  }
  if (!request.is_object()) {
    throw ControlProtocolError("request must be a JSON object like {\"cmd\": \"status\"}");
  }
  ControlRequest out;
  if (const auto it = request.find("id"); it != request.end()) {
    out.id = *it;
  }
  const json& cmd = require(request, "cmd", "the command name, e.g. {\"cmd\": \"status\"}");
  if (!cmd.is_string()) {
    throw ControlProtocolError("\"cmd\" must be a string");
  }
  const auto& name = cmd.get_ref<const std::string&>();
  static constexpr std::array<RequestKind, 7> kAll{
      RequestKind::kStatus,     RequestKind::kEngage,   RequestKind::kDisengage,
      RequestKind::kFaultReset, RequestKind::kSetScale, RequestKind::kRecordStart,
      RequestKind::kRecordStop};
  bool found = false;
  for (const auto kind : kAll) {
    if (name == to_string(kind)) {
      out.kind = kind;
      found = true;
    }
  }
  if (!found) {
    throw ControlProtocolError("unknown command \"" + name +
                               "\"; allowed: status, engage, disengage, fault-reset, set-scale, "
                               "record-start, record-stop");
  }
  if (out.kind == RequestKind::kSetScale) {
    const json& k = require(request, "k", "the motion scale, a number");
    if (!k.is_number()) {
      throw ControlProtocolError("\"k\" must be a number");
    }
    out.k = k.get<double>();
    if (!std::isfinite(out.k) || out.k < kMinScale || out.k > kMaxScale) {
      throw ControlProtocolError("k = " + k.dump() + " out of range; allowed: 0.01 .. 100");
    }
  }
  if (out.kind == RequestKind::kRecordStart) {
    const json& file = require(request, "file", "the recording file name");
    if (!file.is_string() || file.get_ref<const std::string&>().empty()) {
      throw ControlProtocolError("\"file\" must be a non-empty string");
    }
    out.file = file.get<std::string>();
  }
  return out;
}

json status_to_json(const StatusSnapshot& s) {
  json drives = json::array();
  for (std::size_t i = 0; i < s.drive_count && i < kMaxStatusDrives; ++i) {
    const DriveStatus& d = s.drives[i];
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
          {"clutch_engaged", s.clutch_engaged},
          {"scale_k", s.scale_k},
          {"loop",
           {{"cycles", s.loop.cycles},
            {"overruns", s.loop.overruns},
            {"period_us", s.loop.period_us},
            {"wake_latency", timing_json(s.loop.wake_latency)},
            {"compute", timing_json(s.loop.compute)}}},
          {"tracking_error",
           {{"current_m", s.tracking_error_m},
            {"rms_m", s.tracking_error_rms_m},
            {"max_m", s.tracking_error_max_m}}},
          {"guard",
           {{"master_speed_m_s", s.master_speed_m_s},
            {"tip_speed_limited_cycles", s.tip_speed_limited_cycles}}},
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
