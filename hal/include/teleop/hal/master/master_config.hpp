#pragma once
// Plain configuration structs of the master HAL. The daemon maps the `master:` section of
// teleopd.yaml onto them 1:1 (YAML key = field name). Units are in the names or the comments.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "teleop/core/enum_names.hpp"
#include "teleop/core/types.hpp"
#include "teleop/hal/master/omni_kinematics.hpp"

namespace teleop::hal {

/// Which master backend to use (YAML `backend: mock|replay|openhaptics`).
enum class MasterBackend : std::uint8_t { kMock, kReplay, kOpenHaptics };

/// How a generated backend (mock, replay) advances (YAML `drive: auto|thread|stepped|sim_clock`).
enum class ProducerDrive : std::uint8_t {
  kAuto,      ///< sim_clock when the clock given to the factory is a SimClock, else thread
  kThread,    ///< own producer thread sleeping on the clock at `rate_hz`
  kStepped,   ///< the owner calls step_to(now_ns) (deterministic single-threaded tests)
  kSimClock,  ///< stepped from a SimClock advance hook (requires a SimClock)
};

/// Mock motion scenario (YAML `scenario:`). Motions are relative to `centre_m` in the device frame.
enum class MockScenario : std::uint8_t {
  kHold,    ///< `hold`: stays at the centre
  kLineX,   ///< `line_x`: x = A sin(2 pi f t) (paper: A = 0.030 m, f = 0.1 Hz slow, 1 Hz fast)
  kCircle,  ///< `circle`: horizontal (x-z) circle of radius R at f
  kConicalPendulum,  ///< `conical_pendulum`: x-z circle R at f plus y = H sin(2 pi fh t)
  kFigureEight,      ///< `figure_eight`: frontal (x-y) x = A sin(2 pi f t), y = A/2 sin(4 pi f t)
};

/// One tremor sinusoid: amplitude_um * 1e-6 * sin(2 pi frequency_hz t + phase_rad) * direction.
struct TremorComponent {
  double frequency_hz{10.0};                 ///< [Hz], physiological tremor is 8-12 Hz
  double amplitude_um{100.0};                ///< peak amplitude [um]
  double phase_rad{0.0};                     ///< phase at t = 0 [rad]
  teleop::Vector3 direction{1.0, 0.0, 0.0};  ///< axis in the device frame (normalised on use)
};

/// Tremor added on top of any scenario (YAML `tremor:`).
struct TremorConfig {
  std::vector<TremorComponent> components;  ///< sum of sinusoids (empty: none)
  double noise_rms_um{0.0};                 ///< white Gaussian noise, RMS per axis [um]
  std::uint64_t seed{1};                    ///< noise generator seed (deterministic)
};

/// Button state change of the mock (YAML `buttons: [{t_s, buttons}]`).
struct ButtonEvent {
  double t_s{0.0};           ///< time since start [s]
  std::uint32_t buttons{0};  ///< new bitmask from t_s on (bit 0 = button 1, bit 1 = button 2)
};

/// Kind of injected fault (YAML `kind: stop|nan|jump|device_error|ramp|not_calibrated`).
enum class MockFaultKind : std::uint8_t {
  /// `stop`: no new samples during [t_s, t_s+duration_s) (0 = until the end; the reader sees
  /// stale, then fresh samples of the motion as it went on)
  kStopProducing,
  kNan,          ///< `nan`: position, velocity and joint angles NaN during [t_s, t_s+duration_s)
  kJump,         ///< `jump`: the position jumps by jump_m at t_s and stays offset
  kDeviceError,  ///< `device_error`: status error with `message` from t_s on
  kRamp,  ///< `ramp`: the position moves by jump_m at a constant speed over [t_s, t_s+duration_s)
          ///< (0 = at once, like jump) and stays offset
  /// `not_calibrated`: status not-calibrated ("put the stylus in the inkwell") during
  /// [t_s, t_s+duration_s) (0 = until the end), as an Omni that has not been calibrated
  kNotCalibrated,
};

/// One injected fault (YAML `faults: [...]`).
struct MockFault {
  MockFaultKind kind{MockFaultKind::kStopProducing};  ///< what happens
  double t_s{0.0};                                    ///< when, since start [s]
  /// kStopProducing, kNan, kNotCalibrated: how long [s], 0 = until the end; kRamp: ramp time [s]
  double duration_s{0.0};
  teleop::Vector3 jump_m{0.0, 0.0, 0.0};  ///< kJump, kRamp: position offset [m], device frame
  std::string message{"injected device error"};  ///< kDeviceError only: the error text
};

/// Settings of the mock backend (YAML `master.mock`).
struct MockMasterConfig {
  MockScenario scenario{MockScenario::kHold};  ///< the motion
  ProducerDrive drive{ProducerDrive::kAuto};   ///< producer thread or stepped
  teleop::Vector3 centre_m{0.0, 0.0, 0.0};     ///< motion centre [m], device frame
  double amplitude_m{0.030};  ///< line_x peak amplitude, figure_eight x half-width [m]
  double radius_m{0.030};     ///< circle / conical_pendulum radius [m]
  double frequency_hz{0.1};   ///< motion frequency [Hz] (paper: line 0.1 / 1 Hz, pendulum 0.5 Hz)
  double height_amplitude_m{0.005};  ///< conical_pendulum height oscillation amplitude [m]
  double height_frequency_hz{0.05};  ///< conical_pendulum height oscillation frequency [Hz]
  std::array<double, 4> orientation_wxyz{1.0, 0.0, 0.0, 0.0};  ///< constant stylus rotation
  TremorConfig tremor;                                         ///< added tremor (none by default)
  std::vector<ButtonEvent> buttons;  ///< button schedule (all released before the first event)
  std::vector<MockFault> faults;     ///< injected faults
  /// Omni model for the joint / gimbal angles (default: the HD API's geometry,
  /// docs/reference.md#phantom-omni-geometry; not in the file)
  teleop::hal::OmniGeometry geometry;
};

/// Where a replay's playback time 0 lies (YAML `master.replay.start: first_poll|start`).
enum class ReplayStart : std::uint8_t {
  kFirstPoll,  ///< `first_poll`: the first poll() after start() (the loop's first sample request)
  kStart,      ///< `start`: start() itself (the rows due while the daemon starts up are skipped)
};

/// Settings of the replay backend (YAML `master.replay`). File format: docs/master-hal.md.
struct ReplayMasterConfig {
  std::string path;                            ///< CSV file
  bool loop{false};                            ///< start again after the last row
  ProducerDrive drive{ProducerDrive::kAuto};   ///< producer thread or stepped
  ReplayStart start{ReplayStart::kFirstPoll};  ///< where playback time 0 lies
  /// Omni model for the joint / gimbal angles (default: the HD API's geometry,
  /// docs/reference.md#phantom-omni-geometry; not in the file)
  teleop::hal::OmniGeometry geometry;
};

/// Settings of the OpenHaptics backend (YAML `master.openhaptics`).
struct OpenHapticsConfig {
  /// Name in Geomagic Touch Setup; "" = the SDK's default device (HD_DEFAULT_DEVICE). A FireWire
  /// Omni is usually "Default PHANToM", a Touch "Default Device".
  std::string device_name;
  bool force_enabled{false};  ///< hdEnable(HD_FORCE_OUTPUT) and send forces
  /// Force clamp [N]; 0 = the device's continuous rating (HD_NOMINAL_MAX_CONTINUOUS_FORCE, 0.88 N
  /// on an Omni); never above its peak (HD_NOMINAL_MAX_FORCE, 3.3 N): open() refuses more.
  double max_force_n{0.0};
  double force_rate_n_per_s{20.0};  ///< largest rise of the force output [N/s]
  double force_stale_ms{10.0};      ///< a force command older than this gives zero force [ms]
  /// hdDisableDevice() at close (off for FireWire models on which it is reported to crash).
  bool disable_on_close{true};
};

/// The whole `master:` section.
struct MasterConfig {
  MasterBackend backend{MasterBackend::kMock};  ///< which backend
  double rate_hz{1000.0};     ///< mock/replay production rate [Hz] (OpenHaptics: the servo rate)
  double stale_age_ms{5.0};   ///< a sample older than this is reported kStale [ms]
  MockMasterConfig mock;      ///< backend: mock
  ReplayMasterConfig replay;  ///< backend: replay
  OpenHapticsConfig openhaptics;  ///< backend: openhaptics
};

/// YAML spellings of the backends (`master.backend`).
inline constexpr teleop::EnumNames<MasterBackend, 3> kMasterBackendNames{{
    {MasterBackend::kMock, "mock"},
    {MasterBackend::kReplay, "replay"},
    {MasterBackend::kOpenHaptics, "openhaptics"},
}};
/// YAML spellings of the mock scenarios (`master.mock.scenario`).
inline constexpr teleop::EnumNames<MockScenario, 5> kMockScenarioNames{{
    {MockScenario::kHold, "hold"},
    {MockScenario::kLineX, "line_x"},
    {MockScenario::kCircle, "circle"},
    {MockScenario::kConicalPendulum, "conical_pendulum"},
    {MockScenario::kFigureEight, "figure_eight"},
}};
/// YAML spellings of the producer drives (`master.mock.drive`, `master.replay.drive`).
inline constexpr teleop::EnumNames<ProducerDrive, 4> kProducerDriveNames{{
    {ProducerDrive::kAuto, "auto"},
    {ProducerDrive::kThread, "thread"},
    {ProducerDrive::kStepped, "stepped"},
    {ProducerDrive::kSimClock, "sim_clock"},
}};
/// YAML spellings of the replay time origins (`master.replay.start`).
inline constexpr teleop::EnumNames<ReplayStart, 2> kReplayStartNames{{
    {ReplayStart::kFirstPoll, "first_poll"},
    {ReplayStart::kStart, "start"},
}};
/// YAML spellings of the injected fault kinds (`master.mock.faults[i].kind`).
inline constexpr teleop::EnumNames<MockFaultKind, 6> kMockFaultKindNames{{
    {MockFaultKind::kStopProducing, "stop"},
    {MockFaultKind::kNan, "nan"},
    {MockFaultKind::kJump, "jump"},
    {MockFaultKind::kDeviceError, "device_error"},
    {MockFaultKind::kRamp, "ramp"},
    {MockFaultKind::kNotCalibrated, "not_calibrated"},
}};

/// Parses "mock" / "replay" / "openhaptics".
[[nodiscard]] std::optional<MasterBackend> parse_master_backend(std::string_view text) noexcept;
/// Parses "hold" / "line_x" / "circle" / "conical_pendulum" / "figure_eight".
[[nodiscard]] std::optional<MockScenario> parse_mock_scenario(std::string_view text) noexcept;
/// Parses "auto" / "thread" / "stepped" / "sim_clock".
[[nodiscard]] std::optional<ProducerDrive> parse_producer_drive(std::string_view text) noexcept;
/// Parses "stop" / "nan" / "jump" / "device_error" / "ramp" / "not_calibrated".
[[nodiscard]] std::optional<MockFaultKind> parse_mock_fault_kind(std::string_view text) noexcept;
/// YAML spelling of a backend.
[[nodiscard]] std::string_view to_string(MasterBackend backend) noexcept;
/// YAML spelling of a scenario.
[[nodiscard]] std::string_view to_string(MockScenario scenario) noexcept;
/// YAML spelling of a producer drive.
[[nodiscard]] std::string_view to_string(ProducerDrive drive) noexcept;
/// YAML spelling of a fault kind.
[[nodiscard]] std::string_view to_string(MockFaultKind kind) noexcept;

}  // namespace teleop::hal
