// The fixture requests of the control protocol and the fixtures / haptics members of the status
// reply (see control_protocol.hpp, docs/control-interface.md).
#include "control_fixture_requests.hpp"

#include <array>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/control/fixtures.hpp"
#include "teleop/core/enum_names.hpp"
#include "teleop/core/number_text.hpp"
#include "teleop/daemon/config/config_keys.hpp"

namespace teleop::daemon {
namespace {

using nlohmann::json;

/// Names of the fixture-clear "what" values.
constexpr teleop::EnumNames<FixtureChangeKind, 3> kClearNames{{
    {FixtureChangeKind::kClearAxis, "axis"},
    {FixtureChangeKind::kClearRegions, "regions"},
    {FixtureChangeKind::kClearAll, "all"},
}};

/// Refuses every key but cmd, id and `allowed`; `context` ("for a box") follows the command.
void check_keys(const json& request, std::string_view cmd,
                std::initializer_list<std::string_view> allowed, const std::string& context = "") {
  for (const auto& item : request.items()) {
    const std::string& key = item.key();
    bool known = key == "cmd" || key == "id";
    for (const std::string_view a : allowed) {
      known = known || key == a;
    }
    if (known) {
      continue;
    }
    std::string list = "cmd, id";
    for (const std::string_view a : allowed) {
      list += ", " + std::string(a);
    }
    std::string message = "unknown key \"" + printable_text(key, 64) + "\" for ";
    message += cmd;
    message += context;
    message += "; allowed: ";
    message += list;
    throw ControlProtocolError(message);
  }
}

const json* find(const json& request, const char* key) {
  const auto it = request.find(key);
  return it == request.end() ? nullptr : &*it;
}

/// The range of a YAML key under `fixtures:` (the socket accepts what the file accepts).
KeyRange range_of(const char* yaml_key) {
  const ConfigKey* key = find_config_key(yaml_key);
  return key != nullptr && key->range ? *key->range : KeyRange{};
}

/// A number in `range` at `key` (absent: `fallback`, or an error naming `what` when required).
double read_number(const json& request, const char* key, const KeyRange& range, double fallback,
                   const char* what = nullptr) {
  const json* v = find(request, key);
  if (v == nullptr) {
    if (what != nullptr) {
      throw ControlProtocolError(std::string("missing \"") + key + "\": " + what);
    }
    return fallback;
  }
  if (!v->is_number()) {
    throw ControlProtocolError(std::string("\"") + key + "\" must be a number");
  }
  const double x = v->get<double>();
  if (!range.contains(x)) {
    throw ControlProtocolError(std::string(key) + " = " + v->dump() +
                               " out of range; allowed: " + range.describe());
  }
  return x;
}

bool read_bool(const json& request, const char* key, bool fallback) {
  const json* v = find(request, key);
  if (v == nullptr) {
    return fallback;
  }
  if (!v->is_boolean()) {
    throw ControlProtocolError(std::string("\"") + key + "\" must be true or false");
  }
  return v->get<bool>();
}

/// [x, y, z]: exactly 3 numbers, each in `range`; absent: `fallback` unless `what` (required).
std::array<double, 3> read_point(const json& request, const char* key, const KeyRange& range,
                                 const std::array<double, 3>& fallback, const char* what) {
  const json* v = find(request, key);
  if (v == nullptr) {
    if (what != nullptr) {
      throw ControlProtocolError(std::string("missing \"") + key + "\": " + what);
    }
    return fallback;
  }
  const std::string shape = std::string("\"") + key + "\" must be an array of 3 numbers [x, y, z]";
  if (!v->is_array() || v->size() != 3) {
    throw ControlProtocolError(shape);
  }
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const json& e = (*v)[i];
    if (!e.is_number()) {
      throw ControlProtocolError(shape + " (element " + std::to_string(i) + " is " +
                                 std::string(e.type_name()) + ")");
    }
    out.at(i) = e.get<double>();
    if (!range.contains(out.at(i))) {
      throw ControlProtocolError(std::string(key) + "[" + std::to_string(i) + "] = " + e.dump() +
                                 " out of range; allowed: " + range.describe());
    }
  }
  return out;
}

/// One spelling of `names` at `key`.
template <typename E, std::size_t N>
std::optional<E> read_name(const json& request, const char* key,
                           const teleop::EnumNames<E, N>& names, const char* what) {
  const json* v = find(request, key);
  if (v == nullptr) {
    if (what != nullptr) {
      throw ControlProtocolError(std::string("missing \"") + key + "\": " + what);
    }
    return std::nullopt;
  }
  if (!v->is_string()) {
    throw ControlProtocolError(std::string("\"") + key + "\" must be a string, one of " +
                               teleop::joined_names(names));
  }
  const auto& text = v->get_ref<const std::string&>();
  const std::optional<E> value = teleop::from_name(names, text);
  if (!value) {
    throw ControlProtocolError(std::string("unknown ") + key + " \"" + printable_text(text, 64) +
                               "\"; allowed: " + teleop::joined_names(names));
  }
  return value;
}

/// Wider than any point the key ranges let through: only the rules that do not depend on the
/// workspace can fail against it.
constexpr std::array<double, 3> kWideMin{-1e3, -1e3, -1e3};
constexpr std::array<double, 3> kWideMax{1e3, 1e3, 1e3};

/// The fixture's own rules on a parsed change, an error naming the request's key.
void check_rules(const FixtureChange& change) {
  if (const std::string problem = fixture_change_problem(change, kWideMin, kWideMax);
      !problem.empty()) {
    throw ControlProtocolError(problem);
  }
}

void parse_axis(const json& request, FixtureChange& out) {
  check_keys(request, command_name::kFixtureAxis,
             {"mode", "entry_m", "target_m", "guide_factor", "depth_stop", "depth_margin_m",
              "align_tool"});
  AxisSpec& a = out.axis;
  a.mode = *read_name(request, "mode", control::kAxisModeNames, "off, guide or constrain");
  const bool off = a.mode == control::AxisMode::kOff;
  const KeyRange point = range_of("fixtures.axis.entry_m");
  a.entry_m = read_point(request, "entry_m", point, a.entry_m,
                         off ? nullptr : "the entry point E [x, y, z] in m, slave base frame");
  a.target_m = read_point(request, "target_m", point, a.target_m,
                          off ? nullptr : "the target T [x, y, z] in m, slave base frame");
  a.guide_factor =
      read_number(request, "guide_factor", range_of("fixtures.axis.guide_factor"), a.guide_factor);
  a.depth_stop = read_bool(request, "depth_stop", a.depth_stop);
  a.depth_margin_m = read_number(request, "depth_margin_m",
                                 range_of("fixtures.axis.depth_margin_m"), a.depth_margin_m);
  a.align_tool = read_bool(request, "align_tool", a.align_tool);
  out.kind = FixtureChangeKind::kSetAxis;
  check_rules(out);
}

void parse_region(const json& request, FixtureChange& out) {
  RegionSpec& r = out.region;
  const json* shape_value = find(request, "shape");
  if (shape_value == nullptr) {
    const auto& k = kFixtureShapeKeys;
    check_keys(
        request, command_name::kFixtureRegion,
        {"shape", k[0].first, k[0].second, k[1].first, k[1].second, k[2].first, k[2].second});
  }
  r.shape = *read_name(request, "shape", control::kRegionShapeNames, "sphere, box or half_space");
  const FixtureShapeKeys& keys = fixture_shape_keys(r.shape);
  const std::string name(teleop::to_name(control::kRegionShapeNames, r.shape));
  check_keys(request, command_name::kFixtureRegion, {"shape", keys.first, keys.second},
             " with shape " + name);
  const std::string yaml = "fixtures.regions[i].";
  r.a = read_point(request, keys.first, range_of((yaml + keys.first).c_str()), r.a,
                   keys.first_meaning);
  if (keys.second_is_radius) {
    r.radius_m = read_number(request, keys.second, range_of((yaml + keys.second).c_str()), 0.0,
                             keys.second_meaning);
  } else {
    r.b = read_point(request, keys.second, range_of((yaml + keys.second).c_str()), r.b,
                     keys.second_meaning);
  }
  out.kind = FixtureChangeKind::kAddRegion;
  check_rules(out);
}

void parse_clear(const json& request, FixtureChange& out) {
  check_keys(request, command_name::kFixtureClear, {"what"});
  out.kind =
      read_name(request, "what", kClearNames, nullptr).value_or(FixtureChangeKind::kClearAll);
}

json point_json(const std::array<double, 3>& p) {
  return json::array({p[0], p[1], p[2]});
}

json region_json(const RegionSpec& r) {
  const FixtureShapeKeys& keys = fixture_shape_keys(r.shape);
  json out = {{"shape", keys.shape}, {keys.first, point_json(r.a)}};
  if (keys.second_is_radius) {
    out[keys.second] = r.radius_m;
  } else {
    out[keys.second] = point_json(r.b);
  }
  return out;
}

}  // namespace

namespace detail {

void parse_fixture_request(const json& request, ControlRequest& out) {
  switch (out.kind) {
    case RequestKind::kFixtureAxis:
      parse_axis(request, out.fixture);
      break;
    case RequestKind::kFixtureRegion:
      parse_region(request, out.fixture);
      break;
    case RequestKind::kFixtureClear:
      parse_clear(request, out.fixture);
      break;
    default:
      break;
  }
}

}  // namespace detail

json fixtures_to_json(const FixtureStatus& f) {
  const AxisSpec& a = f.axis;
  json regions = json::array();
  for (std::size_t i = 0; i < f.region_count && i < f.regions.size(); ++i) {
    regions.push_back(region_json(f.regions.at(i)));
  }
  json contact = nullptr;
  if (f.region_contact == control::FixtureSet::kWorkspaceRegion) {
    contact = "workspace";
  } else if (f.region_contact >= 0) {
    contact = f.region_contact;
  }
  return {{"axis",
           {{"mode", std::string(teleop::to_name(control::kAxisModeNames, a.mode))},
            {"entry_m", point_json(a.entry_m)},
            {"target_m", point_json(a.target_m)},
            {"guide_factor", a.guide_factor},
            {"depth_stop", a.depth_stop},
            {"depth_margin_m", a.depth_margin_m},
            {"align_tool", a.align_tool}}},
          {"regions", regions},
          {"axis_distance_m", f.axis_distance_m},
          {"depth_m", f.depth_m},
          {"to_stop_m", f.to_stop_m},
          {"region_contact", contact},
          {"limited", f.limited},
          {"guarded", f.guarded},
          {"guarded_cycles", f.guarded_cycles},
          {"contact_cycles", f.contact_cycles}};
}

json haptics_to_json(const HapticStatus& h) {
  return {{"enabled", h.enabled},
          {"force_n", point_json(h.force_n)},
          {"force_norm_n", h.force_norm_n},
          {"max_force_n", h.max_force_n},
          {"energy_j", h.energy_j},
          {"min_energy_j", h.min_energy_j},
          {"passivity_damping", h.passivity_damping},
          {"passivity_cycles", h.passivity_cycles},
          {"clamped_cycles", h.clamped_cycles}};
}

std::string fixture_change_problem(const FixtureChange& change,
                                   const std::array<double, 3>& workspace_min_m,
                                   const std::array<double, 3>& workspace_max_m) {
  control::FixtureConfig config;
  if (change.kind == FixtureChangeKind::kSetAxis) {
    config.axis = to_axis(change.axis, config.axis);
  } else if (change.kind == FixtureChangeKind::kAddRegion) {
    config.regions[0] = to_region(change.region);
    config.region_count = 1;
  } else {
    return {};
  }
  const auto& lo = workspace_min_m;
  const auto& hi = workspace_max_m;
  const std::vector<teleop::FieldIssue> issues = control::validate(
      config, teleop::Vector3(lo[0], lo[1], lo[2]), teleop::Vector3(hi[0], hi[1], hi[2]));
  if (issues.empty()) {
    return {};
  }
  std::string field = issues.front().field;
  for (const std::string_view prefix : {"axis.", "regions[0]."}) {
    if (field.rfind(prefix, 0) == 0) {
      field.erase(0, prefix.size());
    }
  }
  return "\"" + field + "\": " + issues.front().message;
}

std::string_view reply_name(const ControlCommand& command) noexcept {
  if (command.type != CommandType::kFixture) {
    return to_string(command.type);
  }
  switch (command.fixture.kind) {
    case FixtureChangeKind::kSetAxis:
      return command_name::kFixtureAxis;
    case FixtureChangeKind::kAddRegion:
      return command_name::kFixtureRegion;
    default:
      return command_name::kFixtureClear;
  }
}

}  // namespace teleop::daemon
