// Parsers for loop, master, filters and mapping.
#include "config_sections.hpp"

#include <array>
#include <cmath>

namespace teleop::daemon::detail {

void parse_loop(MapReader& r, LoopConfig& out) {
  r.read("rate_hz", out.rate_hz, between(100.0, 4000.0));
  r.read("cpu", out.cpu, between(-1.0, 1023.0));
  r.read("priority", out.priority, between(1.0, 99.0));
  r.read("require_realtime", out.require_realtime);
  r.read("lock_memory", out.lock_memory);
  r.read("stack_prefault_kib", out.stack_prefault_kib, between(0.0, 65536.0));
  r.read("overrun_fault_after", out.overrun_fault_after, between(0.0, 100000.0));
  r.finish();
}

namespace {

constexpr std::array<EnumChoice<hal::MasterBackend>, 3> kBackends{{
    {"mock", hal::MasterBackend::kMock},
    {"replay", hal::MasterBackend::kReplay},
    {"openhaptics", hal::MasterBackend::kOpenHaptics},
}};

constexpr std::array<EnumChoice<hal::MockScenario>, 5> kScenarios{{
    {"hold", hal::MockScenario::kHold},
    {"line_x", hal::MockScenario::kLineX},
    {"circle", hal::MockScenario::kCircle},
    {"conical_pendulum", hal::MockScenario::kConicalPendulum},
    {"figure_eight", hal::MockScenario::kFigureEight},
}};

constexpr std::array<EnumChoice<hal::MockFaultKind>, 5> kFaultKinds{{
    {"stop", hal::MockFaultKind::kStopProducing},
    {"nan", hal::MockFaultKind::kNan},
    {"jump", hal::MockFaultKind::kJump},
    {"device_error", hal::MockFaultKind::kDeviceError},
    {"ramp", hal::MockFaultKind::kRamp},
}};

constexpr std::array<EnumChoice<hal::ProducerDrive>, 4> kDrives{{
    {"auto", hal::ProducerDrive::kAuto},
    {"thread", hal::ProducerDrive::kThread},
    {"stepped", hal::ProducerDrive::kStepped},
    {"sim_clock", hal::ProducerDrive::kSimClock},
}};

std::string index_path(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

bool read_vector3(MapReader& r, const char* key, control::Vector3& out, const Range& range) {
  std::array<double, 3> v{out.x(), out.y(), out.z()};
  if (!r.read(key, v, range)) {
    return false;
  }
  out = control::Vector3(v[0], v[1], v[2]);
  return true;
}

void parse_tremor(MapReader& r, hal::TremorConfig& out) {
  out.components.clear();
  const std::vector<YAML::Node> comps = read_sequence(r, "components");
  for (std::size_t i = 0; i < comps.size(); ++i) {
    MapReader c(r.ctx(), comps[i], index_path(r.path_of("components"), i));
    hal::TremorComponent tc;
    c.read("frequency_hz", tc.frequency_hz, Range{0.0, 200.0, true}, true);
    c.read("amplitude_um", tc.amplitude_um, between(0.0, 5000.0), true);
    c.read("phase_rad", tc.phase_rad, between(-7.0, 7.0));
    read_vector3(c, "direction", tc.direction, between(-1.0, 1.0));
    c.finish();
    if (tc.direction.norm() < 1e-9) {
      r.ctx().error(comps[i], index_path(r.path_of("components"), i) + ".direction",
                    "direction [0, 0, 0] is not allowed; allowed: a non-zero vector");
    }
    out.components.push_back(tc);
  }
  r.read("noise_rms_um", out.noise_rms_um, between(0.0, 5000.0));
  int seed = static_cast<int>(out.seed);
  if (r.read("seed", seed, non_negative())) {
    out.seed = static_cast<std::uint64_t>(seed);
  }
  r.finish();
}

void parse_mock(MapReader& r, hal::MockMasterConfig& out) {
  r.read_enum("scenario", out.scenario, kScenarios);
  r.read_enum("drive", out.drive, kDrives);
  read_vector3(r, "centre_m", out.centre_m, between(-0.5, 0.5));
  r.read("amplitude_m", out.amplitude_m, between(0.0, 0.2));
  r.read("radius_m", out.radius_m, between(0.0, 0.2));
  r.read("frequency_hz", out.frequency_hz, between(0.0, 20.0));
  r.read("height_amplitude_m", out.height_amplitude_m, between(0.0, 0.2));
  r.read("height_frequency_hz", out.height_frequency_hz, between(0.0, 20.0));
  if (r.has("tremor")) {
    MapReader t(r.ctx(), r.child("tremor"), r.path_of("tremor"));
    parse_tremor(t, out.tremor);
  }
  out.buttons.clear();
  const std::vector<YAML::Node> buttons = read_sequence(r, "buttons");
  for (std::size_t i = 0; i < buttons.size(); ++i) {
    MapReader b(r.ctx(), buttons[i], index_path(r.path_of("buttons"), i));
    hal::ButtonEvent ev;
    b.read("t_s", ev.t_s, non_negative(), true);
    b.read("buttons", ev.buttons, between(0.0, 3.0), true);
    b.finish();
    if (!out.buttons.empty() && ev.t_s < out.buttons.back().t_s) {
      r.ctx().error(buttons[i], index_path(r.path_of("buttons"), i) + ".t_s",
                    "button events must be in time order (this one is earlier than the previous)");
    }
    out.buttons.push_back(ev);
  }
  out.faults.clear();
  const std::vector<YAML::Node> faults = read_sequence(r, "faults");
  for (std::size_t i = 0; i < faults.size(); ++i) {
    MapReader f(r.ctx(), faults[i], index_path(r.path_of("faults"), i));
    hal::MockFault fault;
    f.read_enum("kind", fault.kind, kFaultKinds, true);
    f.read("t_s", fault.t_s, non_negative(), true);
    f.read("duration_s", fault.duration_s, non_negative());
    read_vector3(f, "jump_m", fault.jump_m, between(-1.0, 1.0));
    f.read("message", fault.message);
    f.finish();
    out.faults.push_back(fault);
  }
  r.finish();
}

}  // namespace

void parse_master(MapReader& r, MasterSection& out) {
  hal::MasterConfig& m = out.hal;
  r.read_enum("backend", m.backend, kBackends, true);
  r.read("rate_hz", m.rate_hz, between(10.0, 10000.0));
  r.read("stale_age_ms", m.stale_age_ms, between(0.5, 1000.0));
  r.read("stale_fault_ms", out.stale_fault_ms, between(0.5, 10000.0));
  r.read("jump_threshold_m", out.jump_threshold_m, Range{0.0, 1.0, true});
  if (r.has("mock")) {
    MapReader mock(r.ctx(), r.child("mock"), r.path_of("mock"));
    if (mock.valid()) {
      parse_mock(mock, m.mock);
    }
  }
  if (r.has("replay")) {
    MapReader rp(r.ctx(), r.child("replay"), r.path_of("replay"));
    rp.read("path", m.replay.path, true);
    rp.read("loop", m.replay.loop);
    rp.read_enum("drive", m.replay.drive, kDrives);
    rp.finish();
  } else if (m.backend == hal::MasterBackend::kReplay) {
    r.ctx().error(r.node(), r.path_of("replay"),
                  "backend 'replay' needs a 'replay:' section with 'path'");
  }
  if (r.has("openhaptics")) {
    MapReader oh(r.ctx(), r.child("openhaptics"), r.path_of("openhaptics"));
    oh.read("device_name", m.openhaptics.device_name);
    oh.read("force_enabled", m.openhaptics.force_enabled);
    oh.read("max_force_n", m.openhaptics.max_force_n, between(0.0, 10.0));
    oh.finish();
  }
  r.finish();
}

void parse_filter(MapReader& r, FilterSection& out) {
  static constexpr std::array<EnumChoice<FilterType>, 4> kTypes{{
      {"none", FilterType::kNone},
      {"moving_average", FilterType::kMovingAverage},
      {"butterworth", FilterType::kButterworth},
      {"one_euro", FilterType::kOneEuro},
  }};
  r.read_enum("type", out.type, kTypes, true);
  // Parameters of other filter types are accepted (and ignored) so switching type is one line.
  r.read("order", out.order, between(1.0, 1000.0));
  r.read("cutoff_hz", out.cutoff_hz, Range{0.0, 400.0, true});
  r.read("min_cutoff_hz", out.min_cutoff_hz, Range{0.0, 400.0, true});
  r.read("beta", out.beta, non_negative());
  r.read("derivative_cutoff_hz", out.derivative_cutoff_hz, Range{0.0, 400.0, true});
  r.finish();
}

void parse_mapping(MapReader& r, MappingConfig& out) {
  const YAML::Node k = r.child("k");
  const Range k_range{0.01, 100.0, false};
  if (k.IsDefined() && k.IsScalar()) {
    double v = 1.0;
    if (r.read("k", v, k_range)) {
      out.k = {v, v, v};
    }
  } else if (k.IsDefined()) {
    r.read("k", out.k, k_range);
  }
  r.read("registration_rpy_deg", out.registration_rpy_deg, between(-360.0, 360.0));
  r.read("kp", out.kp, between(0.0, 100.0));
  r.read("kd", out.kd, Range{0.0, 10.0, true});
  r.read("orientation_gain_per_s", out.orientation_gain_per_s, between(0.0, 1900.0));
  r.read("lock_translation", out.lock_translation);
  r.read("lock_orientation", out.lock_orientation);
  if (r.has("clutch")) {
    static constexpr std::array<EnumChoice<ClutchMode>, 2> kModes{{
        {"hold", ClutchMode::kHold},
        {"toggle", ClutchMode::kToggle},
    }};
    MapReader c(r.ctx(), r.child("clutch"), r.path_of("clutch"));
    c.read("button", out.clutch_button, between(1.0, 2.0));
    c.read_enum("mode", out.clutch_mode, kModes);
    c.finish();
  }
  r.finish();
}

}  // namespace teleop::daemon::detail
