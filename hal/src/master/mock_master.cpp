#include "teleop/hal/mock_master.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>

#include "teleop/hal/master_error.hpp"

namespace teleop::hal {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
constexpr double kUm = 1e-6;

void require(bool ok, const std::string& field, double value, const std::string& allowed) {
  if (!ok) {
    std::ostringstream msg;
    msg << "master.mock." << field << " = " << value << " is invalid: allowed " << allowed;
    throw MasterError(msg.str());
  }
}

bool finite_nonneg(double v) {
  return std::isfinite(v) && v >= 0.0;
}

void validate(const MasterConfig& config) {
  const MockMasterConfig& m = config.mock;
  require(m.centre_m.allFinite(), "centre_m", m.centre_m.norm(), "finite [m]");
  require(finite_nonneg(m.amplitude_m), "amplitude_m", m.amplitude_m, ">= 0 [m]");
  require(finite_nonneg(m.radius_m), "radius_m", m.radius_m, ">= 0 [m]");
  require(finite_nonneg(m.frequency_hz), "frequency_hz", m.frequency_hz, ">= 0 [Hz]");
  require(finite_nonneg(m.height_amplitude_m), "height_amplitude_m", m.height_amplitude_m,
          ">= 0 [m]");
  require(finite_nonneg(m.height_frequency_hz), "height_frequency_hz", m.height_frequency_hz,
          ">= 0 [Hz]");
  const control::Quaternion q(m.orientation_wxyz[0], m.orientation_wxyz[1], m.orientation_wxyz[2],
                              m.orientation_wxyz[3]);
  require(q.coeffs().allFinite() && q.norm() > 1e-6, "orientation_wxyz", q.norm(),
          "a non-zero finite quaternion (w, x, y, z)");
  const double nyquist = config.rate_hz / 2.0;
  for (std::size_t i = 0; i < m.tremor.components.size(); ++i) {
    const TremorComponent& c = m.tremor.components[i];
    const std::string key = "tremor.components[" + std::to_string(i) + "].";
    require(std::isfinite(c.frequency_hz) && c.frequency_hz > 0.0 && c.frequency_hz < nyquist,
            key + "frequency_hz", c.frequency_hz,
            "(0, rate_hz/2 = " + std::to_string(nyquist) + ") [Hz]");
    require(finite_nonneg(c.amplitude_um), key + "amplitude_um", c.amplitude_um, ">= 0 [um]");
    require(std::isfinite(c.phase_rad), key + "phase_rad", c.phase_rad, "finite [rad]");
    require(c.direction.allFinite() && c.direction.norm() > 1e-9, key + "direction",
            c.direction.norm(), "a non-zero finite vector");
  }
  require(finite_nonneg(m.tremor.noise_rms_um), "tremor.noise_rms_um", m.tremor.noise_rms_um,
          ">= 0 [um]");
  for (std::size_t i = 0; i < m.buttons.size(); ++i) {
    require(finite_nonneg(m.buttons[i].t_s), "buttons[" + std::to_string(i) + "].t_s",
            m.buttons[i].t_s, ">= 0 [s]");
  }
  for (std::size_t i = 0; i < m.faults.size(); ++i) {
    const MockFault& f = m.faults[i];
    const std::string key = "faults[" + std::to_string(i) + "].";
    require(finite_nonneg(f.t_s), key + "t_s", f.t_s, ">= 0 [s]");
    require(finite_nonneg(f.duration_s), key + "duration_s", f.duration_s, ">= 0 [s]");
    require(f.jump_m.allFinite(), key + "jump_m", f.jump_m.norm(), "finite [m]");
  }
}

}  // namespace

MockMaster::MockMaster(const MasterConfig& config, Clock& clock)
    : GeneratedMaster(clock, config.rate_hz, config.stale_age_ms, config.mock.drive),
      config_(config.mock),
      model_(config.mock.geometry),
      orientation_(control::Matrix3::Identity()),
      rng_(config.mock.tremor.seed) {
  validate(config);
  orientation_ = control::Quaternion(config_.orientation_wxyz[0], config_.orientation_wxyz[1],
                                     config_.orientation_wxyz[2], config_.orientation_wxyz[3])
                     .normalized()
                     .toRotationMatrix();
  std::stable_sort(config_.buttons.begin(), config_.buttons.end(),
                   [](const ButtonEvent& a, const ButtonEvent& b) { return a.t_s < b.t_s; });
  for (TremorComponent& c : config_.tremor.components) {
    c.direction.normalize();
  }
  // The whole motion must stay inside the Omni's reach, or joint angles would be meaningless.
  double span_s = 1.0;
  if (config_.frequency_hz > 0.0) {
    span_s = std::max(span_s, 1.0 / config_.frequency_hz);
  }
  if (config_.scenario == MockScenario::kConicalPendulum && config_.height_frequency_hz > 0.0) {
    span_s = std::max(span_s, 1.0 / config_.height_frequency_hz);
  }
  constexpr int kChecks = 720;
  for (int i = 0; i <= kChecks; ++i) {
    const double t = span_s * i / kChecks;
    control::Vector3 p;
    control::Vector3 v;
    reference(t, p, v);
    if (!model_.inverse_position(p).reachable) {
      const Eigen::IOFormat fmt(6, Eigen::DontAlignCols, ", ", ", ", "", "", "(", ")");
      std::ostringstream msg;
      msg << "master.mock: scenario '" << to_string(config_.scenario) << "' reaches "
          << p.transpose().format(fmt) << " m at t = " << t
          << " s, outside the Omni's reach (links " << config_.geometry.link1_m << " / "
          << config_.geometry.link2_m << " m, shoulder at "
          << config_.geometry.shoulder_in_device_m.transpose().format(fmt)
          << " m): reduce amplitude_m / radius_m or move centre_m";
      throw MasterError(msg.str());
    }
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

void MockMaster::reference(double t_s, control::Vector3& position_m,
                           control::Vector3& velocity_mps) const noexcept {
  const double w = kTwoPi * config_.frequency_hz;
  const double s = std::sin(w * t_s);
  const double c = std::cos(w * t_s);
  control::Vector3 d = control::Vector3::Zero();
  control::Vector3 v = control::Vector3::Zero();
  switch (config_.scenario) {
    case MockScenario::kHold:
      break;
    case MockScenario::kLineX:
      d.x() = config_.amplitude_m * s;
      v.x() = config_.amplitude_m * w * c;
      break;
    case MockScenario::kCircle:
    case MockScenario::kConicalPendulum:
      d.x() = config_.radius_m * c;
      d.z() = config_.radius_m * s;
      v.x() = -config_.radius_m * w * s;
      v.z() = config_.radius_m * w * c;
      if (config_.scenario == MockScenario::kConicalPendulum) {
        const double wh = kTwoPi * config_.height_frequency_hz;
        d.y() = config_.height_amplitude_m * std::sin(wh * t_s);
        v.y() = config_.height_amplitude_m * wh * std::cos(wh * t_s);
      }
      break;
    case MockScenario::kFigureEight:
      d.x() = config_.amplitude_m * s;
      v.x() = config_.amplitude_m * w * c;
      d.y() = 0.5 * config_.amplitude_m * std::sin(2.0 * w * t_s);
      v.y() = config_.amplitude_m * w * std::cos(2.0 * w * t_s);
      break;
  }
  position_m = config_.centre_m + d;
  velocity_mps = v;
}

bool MockMaster::produce(TimeNs t_ns, TimeNs stamp_ns, MasterSample& out) noexcept {
  const double t = static_cast<double>(t_ns) * 1e-9;
  bool nan = false;
  const MockFault* device_error = nullptr;
  control::Vector3 jump = control::Vector3::Zero();
  for (const MockFault& f : config_.faults) {
    if (t < f.t_s) {
      continue;
    }
    switch (f.kind) {
      case MockFaultKind::kStopProducing:
        return false;
      case MockFaultKind::kNan:
        nan = nan || f.duration_s <= 0.0 || t < f.t_s + f.duration_s;
        break;
      case MockFaultKind::kJump:
        jump += f.jump_m;
        break;
      case MockFaultKind::kDeviceError:
        device_error = &f;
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
  control::Vector3 p;
  control::Vector3 v;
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
    p += sigma * control::Vector3(nx, ny, nz);
  }
  p += jump;
  const control::Vector3 q = model_.inverse_position(p).joints_rad;
  const control::Vector3 g = model_.gimbal_for_orientation(q, orientation_);
  out.timestamp_ns = stamp_ns;
  out.set_position(p);
  out.set_velocity(v);
  out.set_orientation(control::Quaternion(orientation_));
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
  if (device_error != nullptr) {
    out.status = MasterStatus::kError;
    set_error_text(out.error, device_error->message);
  }
  return true;
}

}  // namespace teleop::hal
