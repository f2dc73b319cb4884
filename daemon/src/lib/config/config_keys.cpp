// The table of every teleopd.yaml key (config_keys.hpp). docs/configuration.md's key tables carry
// the same default, allowed and meaning texts (tests/daemon/config_keys_test.cpp compares them).
#include "teleop/daemon/config_keys.hpp"

#include <array>
#include <cmath>

#include "teleop/control/number_text.hpp"
#include "teleop/daemon/control_protocol.hpp"

namespace teleop::daemon {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// `mapping.k` at start-up and set-scale at run time accept the same range.
constexpr KeyRange kScaleRange{kMinScale, kMaxScale, false};

// clang-format off
constexpr auto kKeys = std::to_array<ConfigKey>({
    {"loop.rate_hz", KeyType::kNumber, KeyRange{100.0, 4000.0, false}, "Hz", "1000", "100..4000",
     "cycle rate [Hz]; also the SYNC period and the drives' interpolation period; above 1 kHz where the bus budget allows it (4000: CAN FD and `feedback_every_n_sync: 4`, as `scripts/bench` runs it)"},
    {"loop.cpu", KeyType::kInteger, KeyRange{-1.0, 1023.0, false}, "", "-1", "-1..1023",
     "CPU the loop thread is pinned to; -1 = no affinity"},
    {"loop.priority", KeyType::kInteger, KeyRange{1.0, 99.0, false}, "", "80", "1..99",
     "SCHED_FIFO priority of the loop thread"},
    {"loop.require_realtime", KeyType::kBool, std::nullopt, "", "false", "bool",
     "refuse to start when SCHED_FIFO, affinity or mlockall is not permitted (otherwise: warn and run)"},
    {"loop.lock_memory", KeyType::kBool, std::nullopt, "", "true", "bool",
     R"(`mlockall(MCL_CURRENT \| MCL_FUTURE)`)"},
    {"loop.stack_prefault_kib", KeyType::kInteger, KeyRange{0.0, 65536.0, false}, "KiB", "256", "0..65536",
     "stack the loop thread touches before the first cycle [KiB]"},
    {"loop.overrun_fault_after", KeyType::kInteger, KeyRange{0.0, 100000.0, false}, "", "10", "0..100000",
     "this many consecutive overruns -> fault (0 = count only)"},
    {"master.backend", KeyType::kEnum, std::nullopt, "", "— (required)", "mock, replay, openhaptics",
     "which device"},
    {"master.rate_hz", KeyType::kNumber, KeyRange{10.0, 10000.0, false}, "Hz", "1000", "10..10000",
     "mock/replay production rate [Hz]"},
    {"master.stale_age_ms", KeyType::kNumber, KeyRange{0.5, 1000.0, false}, "ms", "5", "0.5..1000",
     "a sample older than this is *stale* [ms] (the Touch dips to ~414 Hz)"},
    {"master.stale_fault_ms", KeyType::kNumber, KeyRange{0.5, 10000.0, false}, "ms", "20", "0.5..10000, >= stale_age_ms",
     "stale for longer than this while following -> fault [ms]"},
    {"master.jump_threshold_m", KeyType::kNumber, KeyRange{0.0, 1.0, true}, "m", "0.01", "> 0, <= 1",
     "sample-to-sample jump beyond this while following -> fault [m]"},
    {"master.gimbal_offset_deg", KeyType::kVector, KeyRange{-360.0, 360.0, false}, "deg", "[0,0,0]", "each -360..360",
     "the Omni model's gimbal zero offsets [deg] (device-dependent; the mock's and the replay's gimbal angles use them)"},
    {"master.mock.scenario", KeyType::kEnum, std::nullopt, "", "hold", "hold, line_x, circle, conical_pendulum, figure_eight",
     "mock motion"},
    {"master.mock.drive", KeyType::kEnum, std::nullopt, "", "auto", "auto, thread, stepped, sim_clock",
     "how the mock is stepped (auto: SimClock hook under `--sim-time`, else a thread; stepped: the loop produces the samples due at the start of each cycle, no thread — for single-CPU HIL guests)"},
    {"master.mock.centre_m", KeyType::kVector, KeyRange{-0.5, 0.5, false}, "m", "[0,0,0]", "each -0.5..0.5",
     "motion centre, device frame [m]"},
    {"master.mock.amplitude_m", KeyType::kNumber, KeyRange{0.0, 0.2, false}, "m", "0.03", "0..0.2",
     "line_x amplitude / figure_eight half width [m]"},
    {"master.mock.radius_m", KeyType::kNumber, KeyRange{0.0, 0.2, false}, "m", "0.03", "0..0.2",
     "circle / conical_pendulum radius [m]; the whole motion (with `centre_m`, `amplitude_m`, `height_amplitude_m`) must stay inside the Omni's reach, else refused at the key that sizes the motion (`radius_m`; `amplitude_m` for line_x / figure_eight; `centre_m` for hold)"},
    {"master.mock.frequency_hz", KeyType::kNumber, KeyRange{0.0, 20.0, false}, "Hz", "0.1", "0..20",
     "motion frequency [Hz]"},
    {"master.mock.height_amplitude_m", KeyType::kNumber, KeyRange{0.0, 0.2, false}, "m", "0.005", "0..0.2",
     "conical pendulum height oscillation [m]"},
    {"master.mock.height_frequency_hz", KeyType::kNumber, KeyRange{0.0, 20.0, false}, "Hz", "0.05", "0..20",
     "its frequency [Hz]"},
    {"master.mock.tremor.components", KeyType::kList, std::nullopt, "", "[]", "list of `{frequency_hz, amplitude_um, phase_rad, direction}`",
     "added tremor sinusoids"},
    {"master.mock.tremor.components[i].frequency_hz", KeyType::kNumber, KeyRange{0.0, 200.0, true}, "Hz", "— (required)", "> 0, <= 200; < `master.rate_hz` / 2",
     "sinusoid frequency [Hz]"},
    {"master.mock.tremor.components[i].amplitude_um", KeyType::kNumber, KeyRange{0.0, 5000.0, false}, "µm", "— (required)", "0..5000",
     "peak amplitude [µm]"},
    {"master.mock.tremor.components[i].phase_rad", KeyType::kNumber, KeyRange{-7.0, 7.0, false}, "rad", "0", "-7..7",
     "phase at t = 0 [rad]"},
    {"master.mock.tremor.components[i].direction", KeyType::kVector, KeyRange{-1.0, 1.0, false}, "", "[1,0,0]", "each -1..1, not [0,0,0]",
     "axis in the device frame (normalised)"},
    {"master.mock.tremor.noise_rms_um", KeyType::kNumber, KeyRange{0.0, 5000.0, false}, "µm", "0", "0..5000",
     "white noise RMS per axis [µm]"},
    {"master.mock.tremor.seed", KeyType::kInteger, KeyRange{0.0, kInf, false}, "", "1", ">= 0",
     "noise seed"},
    {"master.mock.buttons", KeyType::kList, std::nullopt, "", "[]", "list of `{t_s, buttons}` in time order",
     "button schedule (bit 0 = button 1)"},
    {"master.mock.buttons[i].t_s", KeyType::kNumber, KeyRange{0.0, kInf, false}, "s", "— (required)", ">= 0, not before the previous event",
     "time of the change [s]"},
    {"master.mock.buttons[i].buttons", KeyType::kInteger, KeyRange{0.0, 3.0, false}, "", "— (required)", "0..3",
     "button bitmask from `t_s` on"},
    {"master.mock.faults", KeyType::kList, std::nullopt, "", "[]", "list of `{kind, t_s, duration_s, jump_m, message}`",
     "fault injection"},
    {"master.mock.faults[i].kind", KeyType::kEnum, std::nullopt, "", "— (required)", "stop, nan, jump, device_error, ramp, not_calibrated",
     "what happens (`ramp`: the position moves by jump_m at constant speed over duration_s; `not_calibrated`: status not-calibrated, \"put the stylus in the inkwell\", for duration_s)"},
    {"master.mock.faults[i].t_s", KeyType::kNumber, KeyRange{0.0, kInf, false}, "s", "— (required)", ">= 0",
     "when [s]"},
    {"master.mock.faults[i].duration_s", KeyType::kNumber, KeyRange{0.0, kInf, false}, "s", "0", ">= 0",
     "nan, not_calibrated: how long (0 = until the end); ramp: ramp time [s]"},
    {"master.mock.faults[i].jump_m", KeyType::kVector, KeyRange{-1.0, 1.0, false}, "m", "[0,0,0]", "each -1..1",
     "jump / ramp offset, device frame [m]"},
    {"master.mock.faults[i].message", KeyType::kText, std::nullopt, "", R"("injected device error")", "text",
     "device_error: the error text"},
    {"master.replay.path", KeyType::kText, std::nullopt, "", "—", "file",
     "CSV recording (required for backend replay)"},
    {"master.replay.loop", KeyType::kBool, std::nullopt, "", "false", "bool",
     "start again at the end"},
    {"master.replay.drive", KeyType::kEnum, std::nullopt, "", "auto", "as mock.drive",
     ""},
    {"master.replay.start", KeyType::kEnum, std::nullopt, "", "first_poll", "first_poll, start",
     "playback time 0: the loop's first sample request (first_poll) or the master's start (start)"},
    {"master.openhaptics.device_name", KeyType::kText, std::nullopt, "", R"("")", "text",
     "name in Geomagic Touch Setup; \"\" = the default device (a Touch is usually \"Default Device\", a FireWire Omni \"Default PHANToM\")"},
    {"master.openhaptics.force_enabled", KeyType::kBool, std::nullopt, "", "false", "bool",
     "enable force output"},
    {"master.openhaptics.max_force_n", KeyType::kNumber, KeyRange{0.0, 10.0, false}, "N", "0", "0..10; <= the device's peak",
     "force clamp [N]; 0 = the device's continuous rating (Omni: 0.88 N); above its peak force (Omni: 3.3 N) the device refuses to open"},
    {"master.openhaptics.force_rate_n_per_s", KeyType::kNumber, KeyRange{0.0, 1000.0, true}, "N/s", "20", "> 0, <= 1000",
     "largest rise of the force output [N/s] (a drop to zero is never delayed)"},
    {"master.openhaptics.force_stale_ms", KeyType::kNumber, KeyRange{0.0, 1000.0, true}, "ms", "10", "> 0, <= 1000",
     "a force command older than this gives zero force [ms]"},
    {"master.openhaptics.disable_on_close", KeyType::kBool, std::nullopt, "", "true", "bool",
     "call hdDisableDevice at shutdown (false for FireWire models on which it is reported to crash)"},
    {"filters.*.type", KeyType::kEnum, std::nullopt, "", "— (required)", "none, moving_average, butterworth, one_euro, tremor_canceller",
     "filter"},
    {"filters.*.order", KeyType::kInteger, KeyRange{1.0, 1000.0, false}, "", "15", "1..1000",
     "moving-average order n (eq. 10; the paper: 15)"},
    {"filters.*.cutoff_hz", KeyType::kNumber, KeyRange{0.0, 400.0, true}, "Hz", "4", "> 0, <= 400; with butterworth < `loop.rate_hz` / 2",
     "Butterworth -3 dB cutoff [Hz]"},
    {"filters.*.min_cutoff_hz", KeyType::kNumber, KeyRange{0.0, 400.0, true}, "Hz", "1", "> 0, <= 400",
     "One Euro cutoff at rest [Hz]"},
    {"filters.*.beta", KeyType::kNumber, KeyRange{0.0, kInf, false}, "Hz per m/s", "20", ">= 0",
     "One Euro speed coefficient [Hz per m/s]: the cutoff rises by beta times the filtered speed (20: +2 Hz at 0.1 m/s; docs/control.md has the measured trade-off)"},
    {"filters.*.derivative_cutoff_hz", KeyType::kNumber, KeyRange{0.0, 400.0, true}, "Hz", "1", "> 0, <= 400",
     "One Euro derivative cutoff [Hz]"},
    {"filters.*.band_min_hz", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "Hz", "6", "> 0, <= 100; < `band_max_hz`",
     "tremor canceller: lowest frequency its tremor estimate may take [Hz]"},
    {"filters.*.band_max_hz", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "Hz", "14", "> 0, <= 100; < `loop.rate_hz` / 4",
     "tremor canceller: highest frequency of its tremor estimate [Hz]"},
    {"filters.*.tremor_amplitude_m", KeyType::kNumber, KeyRange{0.0, 0.01, true}, "m", "0.0003", "> 0, <= 0.01",
     "tremor canceller: expected tremor amplitude [m]; its estimate is bounded to 3 times this (and to 3 times the envelope, `envelope_attack_s`)"},
    {"filters.*.adapt_s", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "s", "3", "> 0, <= 100; >= 2 samples",
     "tremor canceller: correlation time of the tremor's amplitude [s]; longer: deeper cancellation, slower onset"},
    {"filters.*.frequency_drift_hz_s", KeyType::kNumber, KeyRange{0.0, 100.0, false}, "Hz/sqrt(s)", "1", "0..100",
     "tremor canceller: rms drift of the tremor frequency [Hz/sqrt(s)]"},
    {"filters.*.voluntary_bandwidth_hz", KeyType::kNumber, KeyRange{0.0, 250.0, true}, "Hz", "8", "> 0, <= 250; < `loop.rate_hz` / 4",
     "tremor canceller: bandwidth of its voluntary-motion model alone (four integrators) [Hz]; higher: closer to fast voluntary motion, more tremor passed"},
    {"filters.*.jerk_time_s", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "s", "0.3", "> 0, <= 100; >= 2 samples",
     "tremor canceller: correlation time of the voluntary jerk [s]; shorter: less overshoot when a reach stops, more error on smooth motion"},
    {"filters.*.noise_m", KeyType::kNumber, KeyRange{0.0, 0.01, true}, "m", "0.00002", "> 0, <= 0.01",
     "tremor canceller: sensor noise, quantization included, rms [m]"},
    {"filters.*.envelope_attack_s", KeyType::kNumber, KeyRange{0.0, 100.0, false}, "s", "0.5", "0..100; 0 or >= 2 samples",
     "tremor canceller: rise time of the tremor envelope that caps its estimate (3x envelope, 0.1..3x `tremor_amplitude_m`) [s]; shorter: faster onset, more ringing after a fast reach; 0: fixed cap"},
    {"filters.*.envelope_jerk_m_s3", KeyType::kNumber, KeyRange{0.0, 1000.0, true}, "m/s^3", "5", "> 0, <= 1000",
     "tremor canceller: voluntary jerk at which the tremor envelope rises half as fast [m/s^3]; lower: less ringing after a fast reach"},
    {"mapping.k", KeyType::kVector, kScaleRange, "", "1", "0.01..100, scalar or [kx, ky, kz]",
     "scale: slave displacement = master displacement / k"},
    {"mapping.registration_rpy_deg", KeyType::kVector, KeyRange{-360.0, 360.0, false}, "deg", "[0,0,0]", "each -360..360",
     "rotation master frame -> slave base frame, R = Rz(yaw) Ry(pitch) Rx(roll) [deg]"},
    {"mapping.kp", KeyType::kNumber, KeyRange{0.0, 100.0, false}, "", "0.3", "0..100, and kp / kd / `loop.rate_hz` < 2",
     "Kp of eq. (8) (paper 0.3)"},
    {"mapping.kd", KeyType::kNumber, KeyRange{0.0, 10.0, true}, "s", "0.001", "> 0, <= 10",
     "Kd of eq. (8) [s] (paper 0.001); Kp/Kd is the error pole [1/s], (Kp/Kd)·period must be < 2"},
    {"mapping.orientation_gain_per_s", KeyType::kNumber, KeyRange{0.0, 1900.0, false}, "1/s", "300", "0..1900, < 2 · `loop.rate_hz`",
     "pole of the orientation error [1/s]"},
    {"mapping.lock_translation", KeyType::kBool, std::nullopt, "", "false", "bool",
     "slave position held"},
    {"mapping.lock_orientation", KeyType::kBool, std::nullopt, "", "true", "bool",
     "slave orientation held"},
    {"mapping.clutch.button", KeyType::kInteger, KeyRange{1.0, 2.0, false}, "", "1", "1..2",
     "stylus button used as the clutch"},
    {"mapping.clutch.mode", KeyType::kEnum, std::nullopt, "", "hold", "hold, toggle",
     "engaged while held / each press toggles"},
    {"mapping.latency_compensation.mode", KeyType::kEnum, std::nullopt, "", "off", "off, configured, identified",
     "servo latency compensation: none / `latency_ms` / identified online from commanded vs measured joints (`latency_ms` until identified)"},
    {"mapping.latency_compensation.latency_ms", KeyType::kNumber, KeyRange{0.0, 100.0, false}, "ms", "0", "0..100, <= `max_horizon_ms`",
     "latency of the servo path to compensate [ms]: the command leads the hand by it"},
    {"mapping.latency_compensation.max_horizon_ms", KeyType::kNumber, KeyRange{0.0, 100.0, false}, "ms", "20", "0..100",
     "the prediction horizon never exceeds this, whatever is identified [ms]"},
    {"mapping.latency_compensation.min_speed_m_s", KeyType::kNumber, KeyRange{0.0, 1.0, false}, "m/s", "0.002", "0..1",
     "master speed below which the prediction fades out (half at this speed) [m/s]"},
    {"mapping.latency_compensation.ramp_in_ms", KeyType::kNumber, KeyRange{0.0, 5000.0, false}, "ms", "50", "0..5000",
     "after each engagement the prediction ramps in over this [ms] (no jump on the clutch)"},
    {"mapping.latency_compensation.max_offset_m", KeyType::kNumber, KeyRange{0.0, 0.05, true}, "m", "0.001", "> 0, <= 0.05",
     "largest prediction offset, master frame [m]: what the command may lead the hand by, so also the most it overshoots a stop the hand makes faster than the horizon (1 mm covers the 0.25 m/s tip clamp at 4 ms)"},
    {"slave.robot_file", KeyType::kText, std::nullopt, "", "—", "file (config/robots/*.yaml format, docs/control.md)",
     "robot model; exactly one of `robot_file` / `robot`"},
    {"slave.robot", KeyType::kMap, std::nullopt, "", "—", R"(inline map: `name`, `convention: standard_dh`, `base`/`tool: {xyz_m, rpy_rad}`, `joints: [{type: revolute\|prismatic, a_m, alpha_rad, d_m, theta_offset_rad, min, max, max_velocity}] x 6`)",
     "inline model"},
    {"slave.home", KeyType::kVector, std::nullopt, "rad or m", "[0,...]", "6 numbers within the joint limits",
     "start posture of the emulated drives [rad or m]"},
    {"slave.feedback", KeyType::kEnum, std::nullopt, "", "commanded", "commanded, measured",
     "which Xs the PD law uses (commanded = the paper)"},
    {"slave.workspace.min_m", KeyType::kVector, KeyRange{-5.0, 5.0, false}, "m", "[-1,-1,-1]", "each -5..5, < `workspace.max_m`",
     "lower corner of the tip box in the base frame [m]"},
    {"slave.workspace.max_m", KeyType::kVector, KeyRange{-5.0, 5.0, false}, "m", "[1,1,1]", "each -5..5",
     "upper corner of the tip box in the base frame [m]"},
    {"slave.ik.damping_max_m", KeyType::kNumber, KeyRange{0.0, 10.0, false}, "m", "0.02", "0..10",
     "DLS damping lambda_max [m]"},
    {"slave.ik.manipulability_threshold", KeyType::kNumber, KeyRange{0.0, 10.0, false}, "m^3", "0.001", "0..10",
     R"(damping rises below this \|det J\| [m^3])"},
    {"slave.ik.max_increment", KeyType::kNumber, KeyRange{0.0, 1.0, true}, "rad or m", "0.005", "> 0, <= 1",
     "largest joint step per cycle [rad or m]"},
    {"slave.ik.priority", KeyType::kEnum, std::nullopt, "", "tip_first", "tip_first, weighted",
     "tip_first: the tool tip's translation first, orientation in its null space, the joint limits inside the solver (a limit never moves the tip to serve orientation); weighted: one damped least-squares solve of both, limits applied after it"},
    {"slave.ik.singular_value_threshold", KeyType::kNumber, KeyRange{0.0, 10.0, false}, "m/rad or rad/rad", "0.02", "0..10",
     "tip_first: a task's singular value below this is damped (towards `damping_max_m`) [m/rad or rad/rad]; 0: no damping"},
    {"slave.ik.orientation_weight", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "m/rad", "1", "> 0, <= 100",
     "weighted: weight of the orientation error against the translation error [m/rad]"},
    {"can.buses[i].name", KeyType::kText, std::nullopt, "", "— (required)", "unique text",
     "name drives refer to"},
    {"can.buses[i].interface", KeyType::kText, std::nullopt, "", "— (required)", "unique text",
     "SocketCAN interface (can0, vcan0) or in-memory label"},
    {"can.buses[i].backend", KeyType::kEnum, std::nullopt, "", "— (required)", "memory, socketcan",
     "in-process bus (needs `emulation.enabled`) or kernel interface"},
    {"can.buses[i].bitrate_bps", KeyType::kInteger, KeyRange{10000.0, 1000000.0, false}, "bit/s", "1000000", "10000..1000000",
     "nominal bitrate [bit/s] (budget, in-memory bus timing)"},
    {"can.buses[i].sync", KeyType::kBool, std::nullopt, "", "true", "bool",
     "this master produces SYNC on the bus"},
    {"can.buses[i].feedback_every_n_sync", KeyType::kInteger, KeyRange{1.0, 240.0, false}, "", "1", "1..240",
     "position TPDO every n-th SYNC"},
    {"can.buses[i].fd", KeyType::kBool, std::nullopt, "", "false", "bool",
     "CAN FD: every target of the bus in one shared RPDO frame (each drive maps its 4-byte slot, dummies elsewhere; needs `control_status_cyclic: false` and an FD interface)"},
    {"can.buses[i].fd_data_bitrate_bps", KeyType::kInteger, KeyRange{1000000.0, 8000000.0, false}, "bit/s", "5000000", "1000000..8000000",
     "CAN FD data-phase bitrate [bit/s]"},
    {"can.buses[i].budget_ceiling_percent", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "%", "`can.budget_ceiling_percent`", "> 0, <= 100",
     "per-bus ceiling [%]"},
    {"can.budget_ceiling_percent", KeyType::kNumber, KeyRange{0.0, 100.0, true}, "%", "80", "> 0, <= 100",
     "a bus whose worst-case load exceeds this is refused [%]"},
    {"can.drives[i].name", KeyType::kText, std::nullopt, "", "j1..j6", "text",
     "for messages"},
    {"can.drives[i].joint", KeyType::kInteger, KeyRange{0.0, 5.0, false}, "", "i", "0..5, unique",
     "joint driven"},
    {"can.drives[i].bus", KeyType::kText, std::nullopt, "", "— (required)", "a bus name",
     "bus the drive is wired to"},
    {"can.drives[i].node_id", KeyType::kInteger, KeyRange{1.0, 127.0, false}, "", "— (required)", "1..127, unique per bus, not `master_node_id`",
     "CANopen node id"},
    {"can.drives[i].counts_per_unit", KeyType::kNumber, KeyRange{0.0, 1000000000.0, true}, "", "— (required)", R"(> 0, <= 1000000000; \|joint limit - offset\| · counts_per_unit <= 2e9 (32-bit counts))",
     "encoder counts per rad (or per m) at the joint"},
    {"can.drives[i].sign", KeyType::kInteger, KeyRange{-1.0, 1.0, false}, "", "1", "-1..1, not 0",
     "joint = sign·counts/counts_per_unit + offset"},
    {"can.drives[i].offset", KeyType::kNumber, KeyRange{-100.0, 100.0, false}, "rad or m", "0", "-100..100",
     "joint = sign·counts/counts_per_unit + offset [rad or m]"},
    {"can.drives[i].following_error_window", KeyType::kNumber, KeyRange{0.0, 10.0, false}, "rad or m", "0", "0..10",
     "0x6065 [rad or m] (0 = keep the drive's)"},
    {"can.drives[i].following_error_timeout_ms", KeyType::kInteger, KeyRange{0.0, 65535.0, false}, "ms", "10", "0..65535",
     "0x6066 [ms]"},
    {"can.master_node_id", KeyType::kInteger, KeyRange{1.0, 127.0, false}, "", "127", "1..127",
     "our heartbeat id (0x700 + id)"},
    {"can.master_heartbeat_ms", KeyType::kInteger, KeyRange{0.0, 65535.0, false}, "ms", "50", "0..65535",
     "our heartbeat period [ms]"},
    {"can.drive_master_timeout_ms", KeyType::kInteger, KeyRange{0.0, 65535.0, false}, "ms", "150", "0..65535; 0 or > `master_heartbeat_ms`; 0 when `master_heartbeat_ms` is 0",
     "drives' consumer time of our heartbeat (0x1016) [ms]"},
    {"can.drive_heartbeat_ms", KeyType::kInteger, KeyRange{1.0, 65535.0, false}, "ms", "100", "1..65535",
     "drives' heartbeat period (0x1017) [ms]"},
    {"can.heartbeat_timeout_ms", KeyType::kInteger, KeyRange{1.0, 65535.0, false}, "ms", "250", "1..65535, > `drive_heartbeat_ms`",
     "a drive silent this long -> fault [ms]"},
    {"can.sdo_timeout_ms", KeyType::kInteger, KeyRange{1.0, 65535.0, false}, "ms", "100", "1..65535",
     "SDO answer timeout at start-up [ms]"},
    {"can.enable_timeout_ms", KeyType::kInteger, KeyRange{1.0, 65535.0, false}, "ms", "500", "1..65535",
     "CiA 402 enable timeout at start-up [ms]"},
    {"can.boot_timeout_ms", KeyType::kInteger, KeyRange{1.0, 65535.0, false}, "ms", "3000", "1..65535",
     "boot-up timeout at start-up [ms]"},
    {"can.reset_nodes", KeyType::kBool, std::nullopt, "", "true", "bool",
     "NMT reset communication before configuring"},
    {"can.control_status_cyclic", KeyType::kBool, std::nullopt, "", "false", "bool",
     "controlword/statusword in the cyclic PDOs (default: event-driven)"},
    {"can.status_event_timer_ms", KeyType::kInteger, KeyRange{0.0, 65535.0, false}, "ms", "100", "0..65535",
     "statusword TPDO event timer [ms]"},
    {"can.tpdo_miss_limit", KeyType::kInteger, KeyRange{1.0, 1000.0, false}, "", "2", "1..1000",
     "consecutive missing position TPDOs -> fault"},
    {"can.emulation.enabled", KeyType::kBool, std::nullopt, "", "false", "bool",
     "emulate the drives in-process on the memory buses"},
    {"can.emulation.delay_cycles", KeyType::kInteger, KeyRange{0.0, 64.0, false}, "cycles", "1", "0..64",
     "emulated servo transport delay [cycles]"},
    {"can.emulation.lag_time_constant_s", KeyType::kNumber, KeyRange{0.0, 1.0, false}, "s", "0.001", "0..1",
     "emulated first-order lag [s]"},
    {"can.emulation.max_velocity_rad_s", KeyType::kNumber, KeyRange{0.0, 1000.0, true}, "rad/s", "10", "> 0, <= 1000",
     "emulated velocity limit [rad/s]"},
    {"safety.max_joint_error_rad", KeyType::kNumber, KeyRange{0.0, 10.0, true}, "rad or m", "0.2", "> 0, <= 10",
     R"(\|command - measured\| of any joint beyond this -> fault [rad or m])"},
    {"safety.max_master_speed_m_s", KeyType::kNumber, KeyRange{0.0, 10.0, true}, "m/s", "1.0", "> 0, <= 10",
     "master tip speed, judged over `master_speed_window_ms`, above this -> fault while following (engagement refused while ready) [m/s]. A surgeon's hand in puncture stays far below 1 m/s; the demo's 30 mm circle at 0.5 Hz is 0.094 m/s"},
    {"safety.master_speed_window_ms", KeyType::kNumber, KeyRange{1.0, 200.0, false}, "ms", "15", "1..200",
     "window of the master speed: displacement from the newest sample back to the newest sample at least this old, over the time between them [ms]. A sustained ramp under `master.jump_threshold_m` per sample is caught within about `window × limit / speed`"},
    {"safety.max_tip_speed_m_s", KeyType::kNumber, KeyRange{0.0, 5.0, true}, "m/s", "0.25", "> 0, <= 5",
     "commanded slave tip speed limit: a cycle's command that would move the tip more than this × dt is scaled down uniformly in joint space (clamped and counted, not a fault) [m/s]"},
    {"safety.max_tracking_error_m", KeyType::kNumber, KeyRange{0.0, 1.0, true}, "m", "0.02", "> 0, <= 1",
     R"(\|reference - commanded tip\| or \|reference - measured tip\| beyond this -> fault in that cycle [m, slave space])"},
    {"logging.level", KeyType::kEnum, std::nullopt, "", "info", "trace, debug, info, warn, error, off",
     "minimum severity (`--log-level` overrides)"},
    {"logging.target", KeyType::kEnum, std::nullopt, "", "auto", "auto, journal, console",
     "auto = journald when stderr is the journal"},
    {"logging.rate_limit_per_s", KeyType::kInteger, KeyRange{0.0, 10000.0, false}, "", "5", "0..10000",
     "identical events per second before suppression (0 = no limiting)"},
    {"recording.enabled", KeyType::kBool, std::nullopt, "", "false", "bool",
     "record from start (`--record FILE` does the same)"},
    {"recording.path", KeyType::kText, std::nullopt, "", "—", "file, required when enabled",
     "CSV (docs/recording.md)"},
    {"recording.decimation", KeyType::kInteger, KeyRange{1.0, 10000.0, false}, "", "1", "1..10000",
     "write every n-th cycle (counted from the file's first row), plus every cycle whose state or clutch changed (docs/recording.md)"},
    {"control_socket.enabled", KeyType::kBool, std::nullopt, "", "true", "bool",
     "serve the control socket (docs/control-interface.md)"},
    {"control_socket.path", KeyType::kText, std::nullopt, "", "/run/teleopd/teleopd.sock", "path",
     "Unix socket"},
    {"control_socket.mode", KeyType::kInteger, KeyRange{0.0, 4095.0, false} /* 07777 */, "", "0660", "0..4095 (octal 0..07777), within 0660 (0660, 0640, 0600, ...)",
     "socket file mode; whoever can connect can engage the arm and set k, so a bit for others (0666, 0664, ...), an execute bit or setuid/setgid/sticky is refused (also by `--check-config`)"},
});
// clang-format on

}  // namespace

std::span<const ConfigKey> config_keys() noexcept {
  return kKeys;
}

std::string config_key_pattern(std::string_view path) {
  std::string out;
  out.reserve(path.size());
  for (std::size_t i = 0; i < path.size(); ++i) {
    out += path[i];
    if (path[i] == '[') {
      std::size_t j = i + 1;
      while (j < path.size() && path[j] >= '0' && path[j] <= '9') {
        ++j;
      }
      if (j > i + 1 && j < path.size() && path[j] == ']') {
        out += 'i';
        i = j - 1;
      }
    }
  }
  for (const std::string_view side : {"filters.master", "filters.slave"}) {
    if (out.compare(0, side.size(), side) == 0 &&
        (out.size() == side.size() || out[side.size()] == '.')) {
      out.replace(0, side.size(), "filters.*");
    }
  }
  return out;
}

const ConfigKey* find_config_key(std::string_view path) noexcept {
  std::string pattern;
  try {
    pattern = config_key_pattern(path);
  } catch (...) {
    return nullptr;
  }
  for (const ConfigKey& key : kKeys) {
    if (key.path == pattern) {
      return &key;
    }
  }
  return nullptr;
}

bool KeyRange::contains(double v) const noexcept {
  if (std::isnan(v)) {
    return false;
  }
  if (min_exclusive ? !(v > min) : v < min) {
    return false;
  }
  return v <= max;
}

std::string KeyRange::describe(std::string_view upper_join) const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return min_exclusive ? "> " + format_number(min) + std::string(upper_join) + format_number(max)
                         : format_number(min) + ".." + format_number(max);
  }
  if (has_min) {
    return (min_exclusive ? "> " : ">= ") + format_number(min);
  }
  if (has_max) {
    return "<= " + format_number(max);
  }
  return "any number";
}

std::string describe_for_docs(const KeyRange& range) {
  return range.describe(", <= ");
}

}  // namespace teleop::daemon
