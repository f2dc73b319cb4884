// Parsers for `fixtures:` (the insertion axis, the forbidden regions) and `haptics:`, and the rules
// of the fixture set and the haptic renderer start-up builds (control::validate of fixtures.hpp
// and haptic_renderer.hpp, against the limits of haptic_device_limits() as TeleopApp), each issue
// at the YAML key its field comes from.
#include <array>
#include <string>
#include <vector>

#include "config_sections.hpp"
#include "teleop/control/fixtures.hpp"
#include "teleop/control/haptic_renderer.hpp"
#include "teleop/daemon/config/controller_setup.hpp"
#include "teleop/daemon/config/fixture_shape_keys.hpp"

namespace teleop::daemon::detail {
namespace {

std::string index_path(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

bool read_vector3(MapReader& r, const char* key, teleop::Vector3& out, bool required) {
  std::array<double, 3> v{out.x(), out.y(), out.z()};
  if (!r.read(key, v, {}, required)) {
    return false;
  }
  out = teleop::Vector3(v[0], v[1], v[2]);
  return true;
}

/// Reads the keys of `keys` (fixture_shape_keys.hpp) into `out` (required when `required`).
void read_shape_keys(MapReader& r, const FixtureShapeKeys& keys, control::FixtureRegion& out,
                     bool required) {
  read_vector3(r, keys.first, out.a, required);
  if (keys.second_is_radius) {
    r.read(keys.second, out.radius_m, {}, required);
  } else {
    read_vector3(r, keys.second, out.b, required);
  }
}

/// One entry of `fixtures.regions`: its shape, then that shape's keys; a key of another shape is
/// refused naming the keys the shape takes. Without a valid shape every shape's keys are read (so
/// their own problems are reported too).
void parse_region(MapReader& r, control::FixtureRegion& out) {
  const bool has_shape = r.has("shape");
  control::RegionShape shape = control::RegionShape::kSphere;
  if (!r.read_enum("shape", shape, control::kRegionShapeNames, true) || !has_shape) {
    for (const FixtureShapeKeys& keys : kFixtureShapeKeys) {
      read_shape_keys(r, keys, out, false);
    }
    r.finish();
    return;
  }
  out.shape = shape;
  out.keep_in = false;
  const std::string name(teleop::to_name(control::kRegionShapeNames, shape));
  const FixtureShapeKeys* own = find_fixture_shape(name);
  const std::string allowed =
      "allowed for a " + name + ": shape, " + own->first + ", " + own->second;
  const YAML::Node& node = r.node();
  for (const FixtureShapeKeys& keys : kFixtureShapeKeys) {
    if (&keys == own) {
      continue;
    }
    for (const char* key : {keys.first, keys.second}) {
      if (node.IsMap() && node[key].IsDefined()) {
        std::string message = "'" + std::string(key) + "' is not a key of a " + name;
        message += " region (it is one of a ";
        message += keys.shape;
        message += "); ";
        message += allowed;
        r.ctx().error(r.child(key), r.path_of(key), message);
      }
    }
  }
  read_shape_keys(r, *own, out, true);
  r.finish();
}

void parse_axis(MapReader& r, control::InsertionAxis& out) {
  r.read_enum("mode", out.mode, control::kAxisModeNames);
  const bool needs_points = out.mode != control::AxisMode::kOff;
  for (const char* key : {"entry_m", "target_m"}) {
    if (needs_points && !r.has(key)) {
      r.ctx().error(r.node(), r.path_of(key),
                    "required key is missing: mode '" +
                        std::string(teleop::to_name(control::kAxisModeNames, out.mode)) +
                        "' needs entry_m and target_m (or mode: off)");
    }
  }
  read_vector3(r, "entry_m", out.entry_m, false);
  read_vector3(r, "target_m", out.target_m, false);
  r.read("guide_factor", out.guide_factor);
  r.read("depth_stop", out.depth_stop);
  r.read("depth_margin_m", out.depth_margin_m);
  r.read("align_tool", out.align_tool);
  r.read("capture_speed_m_s", out.capture_speed_m_s);
  r.read("align_rate_rad_s", out.align_rate_rad_s);
  r.finish();
}

}  // namespace

void parse_fixtures(MapReader& r, control::FixtureConfig& out) {
  if (r.has("axis")) {
    MapReader a(r.ctx(), r.child("axis"), r.path_of("axis"));
    if (a.valid()) {
      parse_axis(a, out.axis);
    }
  }
  out.region_count = 0;
  const std::vector<YAML::Node> regions = read_sequence(r, "regions");
  if (regions.size() > static_cast<std::size_t>(control::kMaxFixtureRegions)) {
    r.ctx().error(r.child("regions"), r.path_of("regions"),
                  "a list of " + std::to_string(regions.size()) + " regions; allowed: at most " +
                      std::to_string(control::kMaxFixtureRegions));
  }
  for (std::size_t i = 0; i < regions.size(); ++i) {
    MapReader g(r.ctx(), regions[i], index_path(r.path_of("regions"), i));
    control::FixtureRegion region;
    if (g.valid()) {
      parse_region(g, region);
    }
    if (out.region_count < control::kMaxFixtureRegions) {
      out.regions.at(static_cast<std::size_t>(out.region_count++)) = region;
    }
  }
  r.read("tolerance_m", out.tolerance_m);
  r.finish();
}

void parse_haptics(MapReader& r, control::HapticConfig& out) {
  r.read("enabled", out.enabled);
  r.read("stiffness_n_per_m", out.stiffness_n_per_m);
  r.read("damping_n_s_per_m", out.damping_n_s_per_m);
  r.read("deadband_m", out.deadband_m);
  r.read("max_force_n", out.max_force_n);
  r.read("rate_n_per_s", out.rate_n_per_s);
  r.read("ramp_in_s", out.ramp_in_s);
  r.read("passivity", out.passivity);
  r.read("passivity_max_damping_n_s_per_m", out.passivity_max_damping_n_s_per_m);
  r.read("passivity_tolerance_j", out.passivity_tolerance_j);
  r.finish();
}

void validate_fixture_components(ConfigContext& ctx, const YAML::Node& root,
                                 const DaemonConfig& cfg) {
  const auto& lo = cfg.slave.workspace.min_m;
  const auto& hi = cfg.slave.workspace.max_m;
  report_component(ctx, root, "fixtures",
                   control::validate(cfg.fixtures, teleop::Vector3(lo[0], lo[1], lo[2]),
                                     teleop::Vector3(hi[0], hi[1], hi[2])),
                   {}, true);
  report_component(ctx, root, "haptics", control::validate(cfg.haptics, haptic_device_limits(cfg)),
                   haptic_device_sources(), true);
}

}  // namespace teleop::daemon::detail
