# teleopd — the embedded default configuration (docs/configuration.md documents every key).
#
# Runs anywhere: a mock master (conical pendulum with one clutch stroke) and six emulated CiA 402
# drives in-process on two in-memory CAN buses. For real hardware see config/examples/hardware.yaml,
# for the vcan bench config/examples/hil.yaml. Check a file with: teleopd --check-config -c FILE

loop:
  rate_hz: 1000              # cycle rate [Hz]
  cpu: -1                    # CPU to pin the loop to (-1: no affinity)
  priority: 80               # SCHED_FIFO priority 1..99
  require_realtime: false    # true: refuse to run without SCHED_FIFO and mlockall
  lock_memory: true          # mlockall(MCL_CURRENT | MCL_FUTURE)
  stack_prefault_kib: 256    # stack pre-faulted by the loop thread [KiB]
  overrun_fault_after: 50    # consecutive overruns -> fault (0: count only)

master:
  backend: mock              # mock | replay | openhaptics
  rate_hz: 1000              # sample rate of the mock [Hz]
  stale_age_ms: 5            # a sample older than this is stale [ms]
  stale_fault_ms: 20         # stale for longer than this while following -> fault [ms]
  jump_threshold_m: 0.01     # sample-to-sample jump beyond this while following -> fault [m]
  orientation_jump_rad: 0.2  # stylus turn between two samples beyond this -> fault [rad] (after a gap: max(this, angular speed limit x gap))
  mock:
    scenario: conical_pendulum   # hold | line_x | circle | conical_pendulum | figure_eight
    centre_m: [0.0, 0.0, 0.0]
    radius_m: 0.03               # 30 mm circle (the paper's nearly conical pendulum)
    frequency_hz: 0.5
    height_amplitude_m: 0.005    # slow height oscillation
    height_frequency_hz: 0.1
    buttons:                     # one clutch stroke: engage, release and reposition, engage again
      - {t_s: 0.5, buttons: 1}
      - {t_s: 5.0, buttons: 0}
      - {t_s: 6.0, buttons: 1}

filters:
  master: {type: tremor_canceller}   # adaptive tremor canceller, no voluntary lag (docs/control.md)
  slave: {type: none}

mapping:
  k: 1.0                      # scale: slave moves 1/k of the master (scalar or [kx, ky, kz])
  registration_rpy_deg: [0, 0, 0]   # master frame -> slave base frame
  kp: 0.3                     # eq. (8) Kp (paper)
  kd: 0.001                   # eq. (8) Kd [s] (paper); error pole Kp/Kd = 300 1/s
  orientation_gain_per_s: 300
  lock_translation: false
  lock_orientation: true      # the mock holds the stylus still: keep the slave's orientation
  clutch: {button: 1, mode: hold}
  # The slave tip follows the command a servo latency late (transport, drive interpolation,
  # servo); the command leads by it. `identified`: measured online from commanded vs measured
  # joints (latency_ms until then); see docs/control.md.
  latency_compensation: {mode: identified, latency_ms: 3.5}

slave:
  robot_file: robots/puma560_like.yaml   # relative to this file (or /usr/share/teleopd/)
  home: [0.0, -0.7, -0.2, 0.0, 1.2, 0.0]  # start posture of the emulated drives [rad] (well-conditioned)
  feedback: commanded         # commanded (the paper) | measured
  workspace: {min_m: [-1.0, -1.0, 0.0], max_m: [1.0, 1.0, 1.6]}
  ik: {damping_max_m: 0.02, manipulability_threshold: 0.001, max_increment: 0.005}

can:
  budget_ceiling_percent: 80  # refuse a worst-case load above this [%]
  buses:
    - {name: bus0, interface: mem0, backend: memory, bitrate_bps: 1000000}
    - {name: bus1, interface: mem1, backend: memory, bitrate_bps: 1000000}
  drives:                     # in joint order; 2^17 counts per revolution at the joint
    - {name: j1, bus: bus0, node_id: 1, counts_per_unit: 20860.756700940907}
    - {name: j2, bus: bus0, node_id: 2, counts_per_unit: 20860.756700940907}
    - {name: j3, bus: bus0, node_id: 3, counts_per_unit: 20860.756700940907}
    - {name: j4, bus: bus1, node_id: 4, counts_per_unit: 20860.756700940907}
    - {name: j5, bus: bus1, node_id: 5, counts_per_unit: 20860.756700940907}
    - {name: j6, bus: bus1, node_id: 6, counts_per_unit: 20860.756700940907}
  # Timeouts of this simulation config tolerate a loaded laptop (stalls of ~100 ms seen on shared
  # 2-core machines); config/examples/hardware.yaml uses tight values for the real arm.
  master_heartbeat_ms: 20     # our heartbeat [ms]
  drive_master_timeout_ms: 500  # drives quick-stop when our heartbeat is missing this long [ms]
  drive_heartbeat_ms: 20      # drives' heartbeat [ms]
  heartbeat_timeout_ms: 250   # a drive silent this long -> fault [ms]
  tpdo_miss_limit: 5          # consecutive missing position TPDOs -> fault
  sdo_timeout_ms: 500         # SDO reply timeout during configuration [ms]
  emulation:
    enabled: true             # emulate the drives in-process on the memory buses
    delay_cycles: 1
    lag_time_constant_s: 0.001
    max_velocity_rad_s: 10.0

safety:
  max_joint_error_rad: 0.2    # |command - measured| beyond this -> fault
  max_master_speed_m_s: 1.0   # master speed over the window above this -> fault [m/s]
  master_speed_window_ms: 15  # window the master speed is judged over [ms]
  max_master_angular_speed_rad_s: 20  # stylus turn rate over the window above this -> fault [rad/s]
  max_tip_speed_m_s: 0.25     # commanded slave tip speed clamped to this [m/s]
  max_tracking_error_m: 0.02  # |reference - commanded or measured tip| beyond this -> fault [m]

fixtures:                     # virtual fixtures on the slave tip, slave base frame (docs/fixtures.md)
  axis:
    mode: off                 # off | guide | constrain (teleopctl fixture axis ... at run time)
    entry_m: [0.5, 0.0, 0.4]  # entry point E [m] (inside slave.workspace)
    target_m: [0.5, 0.0, 0.3] # target T [m]; |T - E| >= 1 mm
    guide_factor: 0.2         # guide: off-axis slave motion = the hand's times this
    depth_stop: true          # the tip never passes T - depth_margin_m along E -> T
    depth_margin_m: 0.0       # the stop this far before T [m]
    align_tool: true          # constrain: the tool's z axis turned onto E -> T
    capture_speed_m_s: 0.005  # a tip off the fixture is brought onto it this fast [m/s]
    align_rate_rad_s: 0.5     # largest turn rate of the tool alignment [rad/s]
  regions: []                 # forbidden regions (at most 8), e.g.
  #  - {shape: sphere, centre_m: [0.4, 0.0, 0.25], radius_m: 0.02}
  #  - {shape: box, min_m: [0.3, -0.1, 0.0], max_m: [0.4, 0.1, 0.1]}
  #  - {shape: half_space, point_m: [0.0, 0.0, 0.05], normal: [0, 0, -1]}
  tolerance_m: 0.000001       # slack of the hard guard inside a forbidden side [m]

haptics:                      # force rendered on the master (docs/fixtures.md)
  enabled: false              # true: a spring-damper pulls the hand toward the slave
  stiffness_n_per_m: 300      # K [N/m] (the Omni's limit: 1020)
  damping_n_s_per_m: 0.5      # B [N s/m]
  deadband_m: 0.00005         # deviations below this render no force [m]
  max_force_n: 0.88           # clamp [N] (Omni: 0.88 continuous, 3.3 peak)
  rate_n_per_s: 20            # largest rise of the force [N/s]
  ramp_in_s: 0.3              # force ramps in over this after each engagement [s]
  passivity: true             # passivity observer / controller
  passivity_max_damping_n_s_per_m: 20    # its largest added damping [N s/m]
  passivity_tolerance_j: 0.0001          # energy deficit it lets pass [J]

logging:
  level: info                 # trace | debug | info | warn | error | off
  target: auto                # auto (journal under systemd) | journal | console

recording:
  enabled: false
  path: teleopd-recording.csv

control_socket:
  enabled: true
  path: /run/teleopd/teleopd.sock
  mode: 0660
