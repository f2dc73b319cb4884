# teleopd configuration for the systemd-in-UML HIL test (tests/systemd/systemd_hil_test.sh),
# derived from config/teleopd.yaml (docs/configuration.md documents every key). uml-systemd-run
# installs it into the guest's overlay root as /etc/teleopd/teleopd.yaml (root:teleopd 0640) and
# the test unit's --config points there.
#
# Why not the default: inside user-mode Linux every system call traps to the host, ~42 us each,
# clock_gettime included (no vDSO). A 1 kHz cycle there takes p50 ~1.6 ms, so the default config
# overruns every cycle, faults ("loop overruns") and the test never sees a healthy daemon. UML
# timing is functional evidence only (docs/reference.md#linux-and-uml-for-hil-tests): this file
# slows the loop to 100 Hz (10 ms period; ~6x the measured UML cycle, but a UML cycle measured
# 10-15 ms on a loaded host), lowers the PD gains to match, counts overruns without faulting on
# them, and widens the timeouts that count in wall-clock time so a stalled guest does not look
# like a dead drive or master. What the test checks (READY, STATUS, watchdog, drives disabled
# on stop) does not depend on the rate. Check with: teleopd --check-config -c tests/systemd/teleopd-uml.yaml

loop:
  rate_hz: 100               # cycle rate [Hz] (UML: 10 ms period; the default 1000 overruns)
  cpu: -1                    # CPU to pin the loop to (-1: no affinity)
  priority: 80               # SCHED_FIFO priority 1..99
  require_realtime: false    # true: refuse to run without SCHED_FIFO and mlockall
  lock_memory: true          # mlockall(MCL_CURRENT | MCL_FUTURE)
  stack_prefault_kib: 256    # stack pre-faulted by the loop thread [KiB]
  overrun_fault_after: 0     # count only: UML cycle times are not evidence (see above)

master:
  backend: mock              # mock | replay | openhaptics
  rate_hz: 100               # sample rate of the mock [Hz] (matches the loop: fewer syscalls)
  stale_age_ms: 200          # a sample older than this is stale [ms] (UML scheduling stalls)
  stale_fault_ms: 5000       # stale for longer than this while following -> fault [ms] (UML stalls of seconds seen)
  # The mock thread can be starved for seconds in UML (1 CPU, the loop thread is SCHED_FIFO); its
  # next sample then "jumps" up to the circle's diameter (6 cm): seen as 'fault: master jump'.
  jump_threshold_m: 0.1      # sample-to-sample jump beyond this while following -> fault [m]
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
  master: {type: moving_average, order: 15}   # the paper's eq. (10), n = 15
  slave: {type: none}

mapping:
  k: 1.0                      # scale: slave moves 1/k of the master (scalar or [kx, ky, kz])
  registration_rpy_deg: [0, 0, 0]   # master frame -> slave base frame
  kp: 0.1                     # eq. (8) Kp; the paper's 0.3 needs (Kp/Kd)·period < 2, i.e. >= 150 Hz
  kd: 0.001                   # eq. (8) Kd [s] (paper); error pole Kp/Kd = 100 1/s
  orientation_gain_per_s: 100  # same bound: pole 100 1/s, stable for cycles (or UML stalls) up to 20 ms
  lock_translation: false
  lock_orientation: true      # the mock holds the stylus still: keep the slave's orientation
  clutch: {button: 1, mode: hold}

slave:
  robot_file: robots/puma560_like.yaml   # next to this file, /usr/share/teleopd/, or the source config/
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
  # Timeouts tolerate the slow guest (UML stalls of several 100 ms are possible on a loaded host).
  master_heartbeat_ms: 100    # our heartbeat [ms]
  drive_master_timeout_ms: 3000  # drives quick-stop when our heartbeat is missing this long [ms]
  drive_heartbeat_ms: 100     # drives' heartbeat [ms]
  heartbeat_timeout_ms: 3000  # a drive silent this long -> fault [ms]
  tpdo_miss_limit: 50         # consecutive missing position TPDOs -> fault (0.5 s at 100 Hz)
  sdo_timeout_ms: 3000        # SDO reply timeout during configuration [ms]
  enable_timeout_ms: 5000     # drives reaching operation enabled [ms]
  boot_timeout_ms: 20000      # drives' boot-up [ms]
  emulation:
    enabled: true             # emulate the drives in-process on the memory buses
    delay_cycles: 1
    lag_time_constant_s: 0.005
    max_velocity_rad_s: 10.0

safety:
  max_joint_error_rad: 0.2    # |command - measured| beyond this -> fault
  max_master_speed_m_s: 1.0   # master speed over the window above this -> fault [m/s]
  master_speed_window_ms: 15  # window the master speed is judged over [ms]
  max_tip_speed_m_s: 0.25     # commanded slave tip speed clamped to this [m/s]
  max_tracking_error_m: 0.02  # |reference - commanded or measured tip| beyond this -> fault [m]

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
