#include "teleop/hal/master/mock_master.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "teleop/core/number_text.hpp"
#include "teleop/hal/master/master_error.hpp"

namespace teleop::hal {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kUm = 1e-6;

/// Collects the issues of one validation pass (fields relative to MasterConfig).
class Rules {
 public:
  void require(bool ok, const std::string& field, double value, const std::string& allowed) {
    if (!ok) {
      issues.push_back({"mock." + field, "'" + teleop::format_number(value) +
                                             "' is not allowed; allowed: " + allowed});
    }
  }
  std::vector<teleop::FieldIssue> issues;
};

bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

/// The noise-free scenario (see MockMaster::reference).
void scenario_reference(const MockMasterConfig& m, double t_s, teleop::Vector3& position_m,
                        teleop::Vector3& velocity_mps) noexcept {
  const double w = kTwoPi * m.frequency_hz;
  const double s = std::sin(w * t_s);
  const double c = std::cos(w * t_s);
  teleop::Vector3 d = teleop::Vector3::Zero();
  teleop::Vector3 v = teleop::Vector3::Zero();
  switch (m.scenario) {
    case MockScenario::kHold:
      break;
    case MockScenario::kLineX:
      d.x() = m.amplitude_m * s;
      v.x() = m.amplitude_m * w * c;
      break;
    case MockScenario::kCircle:
    case MockScenario::kConicalPendulum:
      d.x() = m.radius_m * c;
      d.z() = m.radius_m * s;
      v.x() = -m.radius_m * w * s;
      v.z() = m.radius_m * w * c;
      if (m.scenario == MockScenario::kConicalPendulum) {
        const double wh = kTwoPi * m.height_frequency_hz;
        d.y() = m.height_amplitude_m * std::sin(wh * t_s);
        v.y() = m.height_amplitude_m * wh * std::cos(wh * t_s);
      }
      break;
    case MockScenario::kFigureEight:
      d.x() = m.amplitude_m * s;
      v.x() = m.amplitude_m * w * c;
      d.y() = 0.5 * m.amplitude_m * std::sin(2.0 * w * t_s);
      v.y() = m.amplitude_m * w * std::cos(2.0 * w * t_s);
      break;
  }
  position_m = m.centre_m + d;
  velocity_mps = v;
}

/// The key that sizes the motion of the scenario (where a reach problem is reported).
const char* motion_field(MockScenario scenario) {
  switch (scenario) {
    case MockScenario::kLineX:
    case MockScenario::kFigureEight:
      return "mock.amplitude_m";
    case MockScenario::kCircle:
    case MockScenario::kConicalPendulum:
      return "mock.radius_m";
    case MockScenario::kHold:
      break;
  }
  return "mock.centre_m";
}

/// The whole motion must stay inside the Omni's reach, or joint angles would be meaningless.
void check_reach(const MockMasterConfig& m, std::vector<teleop::FieldIssue>& out) {
  const teleop::hal::OmniKinematics model(m.geometry);
  double span_s = 1.0;
  if (m.frequency_hz > 0.0) {
    span_s = std::max(span_s, 1.0 / m.frequency_hz);
  }
  if (m.scenario == MockScenario::kConicalPendulum && m.height_frequency_hz > 0.0) {
    span_s = std::max(span_s, 1.0 / m.height_frequency_hz);
  }
  constexpr int kChecks = 720;
  for (int i = 0; i <= kChecks; ++i) {
    const double t = span_s * i / kChecks;
    teleop::Vector3 p;
    teleop::Vector3 v;
    scenario_reference(m, t, p, v);
    if (!model.inverse_position(p).reachable) {
      const Eigen::IOFormat fmt(6, Eigen::DontAlignCols, ", ", ", ", "", "", "(", ")");
      std::ostringstream msg;
      msg << "scenario '" << to_string(m.scenario) << "' reaches " << p.transpose().format(fmt)
          << " m at t = " << t << " s, outside the Omni's reach (links " << m.geometry.link1_m
          << " / " << m.geometry.link2_m << " m, shoulder at "
          << m.geometry.shoulder_in_device_m.transpose().format(fmt)
          << " m): reduce amplitude_m / radius_m or move centre_m";
      out.push_back({motion_field(m.scenario), msg.str()});
      return;
    }
  }
}

}  // namespace

std::vector<teleop::FieldIssue> MockMaster::validate(const MasterConfig& config) {
  Rules r;
  r.issues = GeneratedMaster::validate(config.rate_hz, config.stale_age_ms);
  const MockMasterConfig& m = config.mock;
  r.require(m.centre_m.allFinite(), "centre_m", m.centre_m.norm(), "finite [m]");
  r.require(finite_nonneg(m.amplitude_m), "amplitude_m", m.amplitude_m, ">= 0 [m]");
  r.require(finite_nonneg(m.radius_m), "radius_m", m.radius_m, ">= 0 [m]");
  r.require(finite_nonneg(m.frequency_hz), "frequency_hz", m.frequency_hz, ">= 0 [Hz]");
  r.require(finite_nonneg(m.height_amplitude_m), "height_amplitude_m", m.height_amplitude_m,
            ">= 0 [m]");
  r.require(finite_nonneg(m.height_frequency_hz), "height_frequency_hz", m.height_frequency_hz,
            ">= 0 [Hz]");
  const teleop::Quaternion q(m.orientation_wxyz[0], m.orientation_wxyz[1], m.orientation_wxyz[2],
                             m.orientation_wxyz[3]);
  r.require(q.coeffs().allFinite() && q.norm() > 1e-6, "orientation_wxyz", q.norm(),
            "a non-zero finite quaternion (w, x, y, z)");
  const double nyquist = config.rate_hz / 2.0;
  for (std::size_t i = 0; i < m.tremor.components.size(); ++i) {
    const TremorComponent& c = m.tremor.components[i];
    const std::string key = "tremor.components[" + std::to_string(i) + "].";
    r.require(std::isfinite(c.frequency_hz) && c.frequency_hz > 0.0 && c.frequency_hz < nyquist,
              key + "frequency_hz", c.frequency_hz,
              "> 0 and < master.rate_hz / 2 = " + teleop::format_number(nyquist) + " [Hz]");
    r.require(finite_nonneg(c.amplitude_um), key + "amplitude_um", c.amplitude_um, ">= 0 [um]");
    r.require(std::isfinite(c.phase_rad), key + "phase_rad", c.phase_rad, "finite [rad]");
    r.require(c.direction.allFinite() && c.direction.norm() > 1e-9, key + "direction",
              c.direction.norm(), "a non-zero finite vector");
  }
  r.require(finite_nonneg(m.tremor.noise_rms_um), "tremor.noise_rms_um", m.tremor.noise_rms_um,
            ">= 0 [um]");
  for (std::size_t i = 0; i < m.buttons.size(); ++i) {
    r.require(finite_nonneg(m.buttons[i].t_s), "buttons[" + std::to_string(i) + "].t_s",
              m.buttons[i].t_s, ">= 0 [s]");
  }
  for (std::size_t i = 0; i < m.faults.size(); ++i) {
    const MockFault& f = m.faults[i];
    const std::string key = "faults[" + std::to_string(i) + "].";
    r.require(finite_nonneg(f.t_s), key + "t_s", f.t_s, ">= 0 [s]");
    r.require(finite_nonneg(f.duration_s), key + "duration_s", f.duration_s, ">= 0 [s]");
    r.require(f.jump_m.allFinite(), key + "jump_m", f.jump_m.norm(), "finite [m]");
  }
  if (r.issues.empty()) {
    check_reach(m, r.issues);  // only meaningful with finite, valid sizes
  }
  return r.issues;
}

namespace {

/// `config` when MockMaster::validate() finds nothing; throws MasterError naming every issue.
const MasterConfig& validated(const MasterConfig& config) {
  const std::vector<teleop::FieldIssue> issues = MockMaster::validate(config);
  if (!issues.empty()) {
    std::vector<teleop::FieldIssue> named;
    teleop::append_prefixed(named, "master.", issues);
    throw MasterError(teleop::describe(named));
  }
  return config;
}

}  // namespace

MockMaster::MockMaster(const MasterConfig& config, Clock& clock)
    : GeneratedMaster(clock, validated(config).rate_hz, config.stale_age_ms, config.mock.drive),
      config_(config.mock),
      model_(config.mock.geometry),
      orientation_(teleop::Matrix3::Identity()),
      rng_(config.mock.tremor.seed) {
  orientation_ = teleop::Quaternion(config_.orientation_wxyz[0], config_.orientation_wxyz[1],
                                    config_.orientation_wxyz[2], config_.orientation_wxyz[3])
                     .normalized()
                     .toRotationMatrix();
  std::stable_sort(config_.buttons.begin(), config_.buttons.end(),
                   [](const ButtonEvent& a, const ButtonEvent& b) { return a.t_s < b.t_s; });
  for (TremorComponent& c : config_.tremor.components) {
    c.direction.normalize();
  }
  info_.model = "mock (Phantom Omni model)";
  info_.serial = "mock-0";
}

MockMaster::~MockMaster() {
  stop();
}

void MockMaster::open() {
  force_channel().set_max_force_n(info_.max_force_n);
  set_opened(true);
}

void MockMaster::close() noexcept {
  stop();
  set_opened(false);
}

void MockMaster::on_start() {
  rng_.seed(config_.tremor.seed);
  normal_.reset();
  next_button_ = 0;
  buttons_ = 0;
}

void MockMaster::reference(double t_s, teleop::Vector3& position_m,
                           teleop::Vector3& velocity_mps) const noexcept {
  scenario_reference(config_, t_s, position_m, velocity_mps);
}

bool MockMaster::produce(TimeNs t_ns, TimeNs stamp_ns, MasterSample& out) noexcept {
  const double t = static_cast<double>(t_ns) * 1e-9;
  bool nan = false;
  const MockFault* device_error = nullptr;
  bool uncalibrated = false;
  teleop::Vector3 jump = teleop::Vector3::Zero();
  for (const MockFault& f : config_.faults) {
    if (t < f.t_s) {
      continue;
    }
    switch (f.kind) {
      case MockFaultKind::kStopProducing:
        if (f.duration_s <= 0.0 || t < f.t_s + f.duration_s) {
          return false;
        }
        break;
      case MockFaultKind::kNan:
        nan = nan || f.duration_s <= 0.0 || t < f.t_s + f.duration_s;
        break;
      case MockFaultKind::kJump:
        jump += f.jump_m;
        break;
      case MockFaultKind::kDeviceError:
        device_error = &f;
        break;
      case MockFaultKind::kNotCalibrated:
        uncalibrated = uncalibrated || f.duration_s <= 0.0 || t < f.t_s + f.duration_s;
        break;
      case MockFaultKind::kRamp:
        jump +=
            f.duration_s > 0.0 ? std::min(1.0, (t - f.t_s) / f.duration_s) * f.jump_m : f.jump_m;
        break;
    }
  }
  while (next_button_ < config_.buttons.size() && config_.buttons[next_button_].t_s <= t) {
    buttons_ = config_.buttons[next_button_].buttons;
    ++next_button_;
  }
  teleop::Vector3 p;
  teleop::Vector3 v;
  reference(t, p, v);
  for (const TremorComponent& c : config_.tremor.components) {
    const double w = kTwoPi * c.frequency_hz;
    const double a = c.amplitude_um * kUm;
    p += a * std::sin(w * t + c.phase_rad) * c.direction;
    v += a * w * std::cos(w * t + c.phase_rad) * c.direction;
  }
  if (config_.tremor.noise_rms_um > 0.0) {
    const double sigma = config_.tremor.noise_rms_um * kUm;
    const double nx = normal_(rng_);
    const double ny = normal_(rng_);
    const double nz = normal_(rng_);
    p += sigma * teleop::Vector3(nx, ny, nz);
  }
  p += jump;
  const teleop::Vector3 q = model_.inverse_position(p).joints_rad;
  const teleop::Vector3 g = model_.gimbal_for_orientation(q, orientation_);
  out.timestamp_ns = stamp_ns;
  out.set_position(p);
  out.set_velocity(v);
  out.set_orientation(teleop::Quaternion(orientation_));
  out.joint_angles_rad = {q.x(), q.y(), q.z()};
  out.gimbal_angles_rad = {g.x(), g.y(), g.z()};
  out.buttons = buttons_;
  out.status = MasterStatus::kOk;
  if (nan) {
    constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
    out.position_m = {kNan, kNan, kNan};
    out.velocity_mps = {kNan, kNan, kNan};
    out.joint_angles_rad = {kNan, kNan, kNan};
  }
  if (uncalibrated) {
    out.status = MasterStatus::kNotCalibrated;
    set_error_text(out.error, "not calibrated: put the stylus in the inkwell");
  }
  if (device_error != nullptr) {
    out.status = MasterStatus::kError;
    set_error_text(out.error, device_error->message);
  }
  return true;
}

}  // namespace teleop::hal
