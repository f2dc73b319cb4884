// Parsers for loop, master, filters and mapping.
#include "config_sections.hpp"

#include <array>
#include <cmath>
#include <numbers>

#include "teleop/control/config_names.hpp"

namespace teleop::daemon::detail {

void parse_loop(MapReader& r, LoopConfig& out) {
  r.read("rate_hz", out.rate_hz);
  r.read("cpu", out.cpu);
  r.read("priority", out.priority);
  r.read("require_realtime", out.require_realtime);
  r.read("lock_memory", out.lock_memory);
  r.read("stack_prefault_kib", out.stack_prefault_kib);
  r.read("overrun_fault_after", out.overrun_fault_after);
  r.finish();
}

namespace {

std::string index_path(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

bool read_vector3(MapReader& r, const char* key, teleop::Vector3& out, const Range& range = {}) {
  std::array<double, 3> v{out.x(), out.y(), out.z()};
  if (!r.read(key, v, range)) {
    return false;
  }
  out = teleop::Vector3(v[0], v[1], v[2]);
  return true;
}

void parse_tremor(MapReader& r, hal::TremorConfig& out) {
  out.components.clear();
  const std::vector<YAML::Node> comps = read_sequence(r, "components");
  for (std::size_t i = 0; i < comps.size(); ++i) {
    MapReader c(r.ctx(), comps[i], index_path(r.path_of("components"), i));
    hal::TremorComponent tc;
    c.read("frequency_hz", tc.frequency_hz, {}, true);
    c.read("amplitude_um", tc.amplitude_um, {}, true);
    c.read("phase_rad", tc.phase_rad);
    read_vector3(c, "direction", tc.direction);
    c.finish();
    if (tc.direction.norm() < 1e-9) {
      r.ctx().error(comps[i], index_path(r.path_of("components"), i) + ".direction",
                    "direction [0, 0, 0] is not allowed; allowed: a non-zero vector");
    }
    out.components.push_back(tc);
  }
  r.read("noise_rms_um", out.noise_rms_um);
  int seed = static_cast<int>(out.seed);
  if (r.read("seed", seed)) {
    out.seed = static_cast<std::uint64_t>(seed);
  }
  r.finish();
}

void parse_mock(MapReader& r, hal::MockMasterConfig& out) {
  r.read_enum("scenario", out.scenario, hal::kMockScenarioNames);
  r.read_enum("drive", out.drive, hal::kProducerDriveNames);
  read_vector3(r, "centre_m", out.centre_m);
  r.read("amplitude_m", out.amplitude_m);
  r.read("radius_m", out.radius_m);
  r.read("frequency_hz", out.frequency_hz);
  r.read("height_amplitude_m", out.height_amplitude_m);
  r.read("height_frequency_hz", out.height_frequency_hz);
  if (r.has("tremor")) {
    MapReader t(r.ctx(), r.child("tremor"), r.path_of("tremor"));
    parse_tremor(t, out.tremor);
  }
  out.buttons.clear();
  const std::vector<YAML::Node> buttons = read_sequence(r, "buttons");
  for (std::size_t i = 0; i < buttons.size(); ++i) {
    MapReader b(r.ctx(), buttons[i], index_path(r.path_of("buttons"), i));
    hal::ButtonEvent ev;
    b.read("t_s", ev.t_s, {}, true);
    b.read("buttons", ev.buttons, {}, true);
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
    f.read_enum("kind", fault.kind, hal::kMockFaultKindNames, true);
    f.read("t_s", fault.t_s, {}, true);
    f.read("duration_s", fault.duration_s);
    read_vector3(f, "jump_m", fault.jump_m);
    f.read("message", fault.message);
    f.finish();
    out.faults.push_back(fault);
  }
  r.finish();
}

}  // namespace

void parse_master(MapReader& r, MasterSection& out) {
  hal::MasterConfig& m = out.hal;
  r.read_enum("backend", m.backend, hal::kMasterBackendNames, true);
  r.read("rate_hz", m.rate_hz);
  r.read("stale_age_ms", m.stale_age_ms);
  r.read("stale_fault_ms", out.stale_fault_ms);
  r.read("jump_threshold_m", out.jump_threshold_m);
  r.read("orientation_jump_rad", out.orientation_jump_rad);
  teleop::Vector3 gimbal_offset_deg = teleop::Vector3::Zero();
  if (read_vector3(r, "gimbal_offset_deg", gimbal_offset_deg)) {
    const teleop::Vector3 rad = gimbal_offset_deg * (std::numbers::pi / 180.0);
    m.mock.geometry.gimbal_offset_rad = rad;
    m.replay.geometry.gimbal_offset_rad = rad;
  }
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
    rp.read_enum("drive", m.replay.drive, hal::kProducerDriveNames);
    rp.read_enum("start", m.replay.start, hal::kReplayStartNames);
    rp.finish();
  } else if (m.backend == hal::MasterBackend::kReplay) {
    r.ctx().error(r.node(), r.path_of("replay"),
                  "backend 'replay' needs a 'replay:' section with 'path'");
  }
  if (r.has("openhaptics")) {
    MapReader oh(r.ctx(), r.child("openhaptics"), r.path_of("openhaptics"));
    oh.read_text_or_empty("device_name", m.openhaptics.device_name);
    oh.read("force_enabled", m.openhaptics.force_enabled);
    oh.read("max_force_n", m.openhaptics.max_force_n);
    oh.read("force_rate_n_per_s", m.openhaptics.force_rate_n_per_s);
    oh.read("force_stale_ms", m.openhaptics.force_stale_ms);
    oh.read("disable_on_close", m.openhaptics.disable_on_close);
    oh.finish();
  }
  r.finish();
}

void parse_filter(MapReader& r, control::FilterConfig& out) {
  r.read_enum("type", out.type, control::kFilterKindNames, true);
  // Parameters of other filter types are accepted (and ignored) so switching type is one line.
  r.read("order", out.order);
  r.read("cutoff_hz", out.cutoff_hz);
  r.read("min_cutoff_hz", out.min_cutoff_hz);
  r.read("beta", out.beta);
  r.read("derivative_cutoff_hz", out.derivative_cutoff_hz);
  r.read("band_min_hz", out.band_min_hz);
  r.read("band_max_hz", out.band_max_hz);
  r.read("tremor_amplitude_m", out.tremor_amplitude_m);
  r.read("adapt_s", out.adapt_s);
  r.read("frequency_drift_hz_s", out.frequency_drift_hz_s);
  r.read("voluntary_bandwidth_hz", out.voluntary_bandwidth_hz);
  r.read("jerk_time_s", out.jerk_time_s);
  r.read("noise_m", out.noise_m);
  r.read("envelope_attack_s", out.envelope_attack_s);
  r.read("envelope_jerk_m_s3", out.envelope_jerk_m_s3);
  r.finish();
}

void parse_mapping(MapReader& r, MappingConfig& out) {
  const YAML::Node k = r.child("k");
  if (k.IsDefined() && k.IsScalar()) {
    double v = 1.0;
    if (r.read("k", v)) {
      out.k = {v, v, v};
    }
  } else if (k.IsDefined()) {
    r.read("k", out.k);
  }
  r.read("registration_rpy_deg", out.registration_rpy_deg);
  r.read("kp", out.kp);
  r.read("kd", out.kd);
  r.read("orientation_gain_per_s", out.orientation_gain_per_s);
  r.read("lock_translation", out.lock_translation);
  r.read("lock_orientation", out.lock_orientation);
  if (r.has("clutch")) {
    MapReader c(r.ctx(), r.child("clutch"), r.path_of("clutch"));
    c.read("button", out.clutch.button);
    c.read_enum("mode", out.clutch.mode, kClutchModeNames);
    c.finish();
  }
  if (r.has("latency_compensation")) {
    MapReader c(r.ctx(), r.child("latency_compensation"), r.path_of("latency_compensation"));
    LatencyCompensationSection& l = out.latency_compensation;
    c.read_enum("mode", l.mode, kLatencyModeNames);
    c.read("latency_ms", l.latency_ms);
    c.read("max_horizon_ms", l.max_horizon_ms);
    c.read("min_speed_m_s", l.min_speed_m_s);
    c.read("ramp_in_ms", l.ramp_in_ms);
    c.read("max_offset_m", l.max_offset_m);
    c.finish();
  }
  r.finish();
}

}  // namespace teleop::daemon::detail
