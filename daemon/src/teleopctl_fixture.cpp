// teleopctl's fixture commands (teleopctl_fixture.hpp).
#include "teleopctl_fixture.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string_view>

#include "teleop/core/number_text.hpp"
#include "teleop/daemon/config/fixture_shape_keys.hpp"
#include "teleop/daemon/exchange/control_wire.hpp"

namespace teleop::tools {
namespace {

using nlohmann::json;
namespace wire = teleop::daemon::command_name;

/// `text` as a finite number; a usage error naming `name` otherwise.
double number(const std::string& text, const char* name) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end != begin + text.size() || errno == ERANGE || !std::isfinite(v)) {
    throw CLI::ValidationError(name, "'" + text + "' is not a number (metres, e.g. 0.25 or -1e-3)");
  }
  return v;
}

/// `numbers` checked against `names` (exactly as many), converted.
std::vector<double> numbers_for(const std::vector<std::string>& numbers,
                                const std::vector<const char*>& names, const std::string& what) {
  std::string list;
  for (const char* n : names) {
    list += (list.empty() ? "" : " ") + std::string(n);
  }
  if (numbers.size() != names.size()) {
    const std::size_t missing = numbers.size() < names.size() ? numbers.size() : names.size();
    throw CLI::ValidationError(
        numbers.size() < names.size() ? names.at(missing) : "arguments",
        (numbers.size() < names.size() ? "missing; " : "too many numbers; ") + what + " takes " +
            list + " (" + std::to_string(names.size()) + " numbers), got " +
            std::to_string(numbers.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    out.push_back(number(numbers[i], names[i]));
  }
  return out;
}

json triple(const std::vector<double>& v, std::size_t at) {
  return json::array({v.at(at), v.at(at + 1), v.at(at + 2)});
}

std::string num(double v) {
  return teleop::format_number(v);
}

std::string mm(double v_m) {
  return teleop::format_fixed(v_m * 1e3, 3) + " mm";
}

std::string point(const json& p) {
  if (!p.is_array() || p.size() != 3) {
    return "?";
  }
  return "[" + num(p[0].get<double>()) + ", " + num(p[1].get<double>()) + ", " +
         num(p[2].get<double>()) + "]";
}

std::string contact_text(const json& contact) {
  if (contact.is_null()) {
    return "none";
  }
  if (contact.is_string()) {
    return contact.get<std::string>();
  }
  return "region " + contact.dump();
}

}  // namespace

void add_fixture_command(CLI::App& cli, FixtureCommand& out) {
  out.command =
      cli.add_subcommand("fixture", "virtual fixtures: insertion axis, forbidden regions");
  out.command->require_subcommand(1);
  out.axis = out.command->add_subcommand(
      "axis", "set the insertion axis from entry E to target T [m, slave base frame]");
  out.axis->add_option("MODE", out.mode, "off, guide or constrain")
      ->required()
      ->check(CLI::IsMember({"off", "guide", "constrain"}));
  out.axis->add_option("EX EY EZ TX TY TZ", out.numbers, "entry E and target T [m] (not for off)");
  out.axis->add_option("--margin", out.margin_m, "the depth stop this far before T [m] (0)");
  out.axis->add_option("--guide", out.guide_factor,
                       "guide: off-axis motion times this, 0..1 (0.2)");
  out.axis->add_flag("--no-depth-stop", out.no_depth_stop, "no depth stop at T");
  out.axis->add_flag("--no-align", out.no_align, "constrain: leave the tool's orientation");
  out.region = out.command->add_subcommand(
      "region",
      "add a forbidden region: sphere CX CY CZ R | box X0 Y0 Z0 X1 Y1 Z1 | "
      "half-space PX PY PZ NX NY NZ [m]");
  out.region->add_option("SHAPE", out.shape, "sphere, box or half-space")
      ->required()
      ->check(CLI::IsMember({"sphere", "box", "half-space", "half_space"}));
  out.region->add_option("NUMBERS", out.numbers, "the shape's numbers [m]");
  out.clear = out.command->add_subcommand("clear", "remove the axis, the regions or all (all)");
  out.clear->add_option("WHAT", out.what, "axis, regions or all")
      ->check(CLI::IsMember({"axis", "regions", "all"}));
  out.list = out.command->add_subcommand("list", "the fixtures in use and where the tip is");
}

json fixture_request(const FixtureCommand& args) {
  if (*args.axis) {
    json request = {{"cmd", wire::kFixtureAxis}, {"mode", args.mode}};
    if (args.mode != "off" || !args.numbers.empty()) {
      const std::vector<double> v = numbers_for(args.numbers, {"EX", "EY", "EZ", "TX", "TY", "TZ"},
                                                "fixture axis " + args.mode);
      request["entry_m"] = triple(v, 0);
      request["target_m"] = triple(v, 3);
    }
    request["depth_margin_m"] = args.margin_m;
    request["guide_factor"] = args.guide_factor;
    request["depth_stop"] = !args.no_depth_stop;
    request["align_tool"] = !args.no_align;
    return request;
  }
  if (*args.region) {
    const std::string shape = args.shape == "half-space" ? "half_space" : args.shape;
    const teleop::daemon::FixtureShapeKeys* keys = teleop::daemon::find_fixture_shape(shape);
    if (keys == nullptr) {
      throw CLI::ValidationError("SHAPE", "'" + args.shape + "'; allowed: sphere, box, half-space");
    }
    const std::vector<const char*> names(keys->arguments.begin(),
                                         keys->arguments.begin() + keys->argument_count());
    const std::vector<double> v = numbers_for(args.numbers, names, "fixture region " + args.shape);
    json request = {{"cmd", wire::kFixtureRegion}, {"shape", shape}, {keys->first, triple(v, 0)}};
    if (keys->second_is_radius) {
      request[keys->second] = v[3];
    } else {
      request[keys->second] = triple(v, 3);
    }
    return request;
  }
  if (*args.clear) {
    return {{"cmd", wire::kFixtureClear}, {"what", args.what}};
  }
  return {{"cmd", wire::kFixtureList}};
}

void print_fixtures(const json& f, std::ostream& out) {
  const json& a = f.value("axis", json::object());
  const std::string mode = a.value("mode", "off");
  out << "axis:         " << mode;
  if (mode != "off") {
    out << ", E " << point(a.value("entry_m", json())) << " m -> T "
        << point(a.value("target_m", json())) << " m";
    if (a.value("depth_stop", false)) {
      out << ", depth stop " << mm(a.value("depth_margin_m", 0.0)) << " before T";
    } else {
      out << ", no depth stop";
    }
    if (mode == "guide") {
      out << ", guide factor " << num(a.value("guide_factor", 0.0));
    } else if (a.value("align_tool", false)) {
      out << ", tool aligned";
    }
  }
  out << "\n";
  const json& regions = f.value("regions", json::array());
  out << "regions:      " << regions.size() << "\n";
  std::size_t i = 0;
  for (const json& r : regions) {
    const std::string shape = r.value("shape", "?");
    out << "  " << i++ << "  " << shape << ": ";
    if (shape == "sphere") {
      out << "centre " << point(r.value("centre_m", json())) << " m, radius "
          << mm(r.value("radius_m", 0.0));
    } else if (shape == "box") {
      out << point(r.value("min_m", json())) << " .. " << point(r.value("max_m", json())) << " m";
    } else {
      out << "point " << point(r.value("point_m", json())) << " m, normal "
          << point(r.value("normal", json()));
    }
    out << "\n";
  }
  out << "tip:          ";
  if (mode != "off") {
    out << mm(f.value("axis_distance_m", 0.0)) << " from the axis, depth "
        << mm(f.value("depth_m", 0.0)) << ", " << mm(f.value("to_stop_m", 0.0)) << " to the stop; ";
  }
  out << "contact " << contact_text(f.value("region_contact", json())) << "; "
      << (f.value("limited", false) ? "shaped" : "free") << ", guard acted in "
      << f.value("guarded_cycles", 0ULL) << " cycles\n";
}

void print_fixture_status(const json& s, std::ostream& out) {
  if (s.contains("fixtures")) {
    const json& f = s.at("fixtures");
    const json& a = f.value("axis", json::object());
    out << "fixtures:     axis " << a.value("mode", "off") << ", "
        << f.value("regions", json::array()).size() << " regions, contact "
        << contact_text(f.value("region_contact", json())) << ", guard acted in "
        << f.value("guarded_cycles", 0ULL) << " cycles\n";
  }
  if (s.contains("haptics")) {
    const json& h = s.at("haptics");
    out << "haptics:      ";
    if (!h.value("enabled", false)) {
      out << "off\n";
      return;
    }
    out << "force " << num(h.value("force_norm_n", 0.0)) << " N (max "
        << num(h.value("max_force_n", 0.0)) << " N, clamped in " << h.value("clamped_cycles", 0ULL)
        << " cycles), passivity damping " << num(h.value("passivity_damping", 0.0)) << " N s/m in "
        << h.value("passivity_cycles", 0ULL) << " cycles\n";
  }
}

}  // namespace teleop::tools
