# teleopd configuration for the slow-stop part of the systemd-in-UML HIL test
# (tests/systemd/systemd_hil_test.sh, step 4): tests/systemd/teleopd-uml.yaml (see its comment on
# why UML needs 100 Hz and wide timeouts) with the drives on vcan0/vcan1, emulated by one drivesim
# process started with --slow-stop-ms 2000: each drive takes 2 s to leave operation enabled on the
# quick stop and 2 s to leave quick stop active on the disable, so a stop takes ~4 s, twice
# WatchdogSec. The test installs it as /etc/teleopd/teleopd-vcan.yaml and points the unit at it
# with a drop-in. Check with: teleopd --check-config -c tests/systemd/teleopd-uml-vcan.yaml
#
# Worst-case stop with this file (teleopd --check-config prints it): quick stop and disable each
# bounded by enable_timeout_ms (3 s) plus 0.5 s, master stop and exit 1.5 s: 8.5 s, within
# the unit's TimeoutStopSec=10s.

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
    - {name: bus0, interface: vcan0, backend: socketcan, bitrate_bps: 1000000}
    - {name: bus1, interface: vcan1, backend: socketcan, bitrate_bps: 1000000}
  # drivesim starts every drive at count 0: the start posture is given as joint offsets.
  drives:                     # in joint order; 2^17 counts per revolution at the joint
    - {name: j1, bus: bus0, node_id: 1, counts_per_unit: 20860.756700940907}
    - {name: j2, bus: bus0, node_id: 2, counts_per_unit: 20860.756700940907, offset: -0.7}
    - {name: j3, bus: bus0, node_id: 3, counts_per_unit: 20860.756700940907, offset: -0.2}
    - {name: j4, bus: bus1, node_id: 4, counts_per_unit: 20860.756700940907}
    - {name: j5, bus: bus1, node_id: 5, counts_per_unit: 20860.756700940907, offset: 1.2}
    - {name: j6, bus: bus1, node_id: 6, counts_per_unit: 20860.756700940907}
  # Timeouts tolerate the slow guest (UML stalls of several 100 ms are possible on a loaded host).
  master_heartbeat_ms: 100    # our heartbeat [ms]
  drive_master_timeout_ms: 10000  # drives quick-stop when our heartbeat is missing this long [ms]
                                 # (longer than the ~4 s slow stop: the stop, not a lost master, is under test)
  drive_heartbeat_ms: 100     # drives' heartbeat [ms]
  heartbeat_timeout_ms: 3000  # a drive silent this long -> fault [ms]
  tpdo_miss_limit: 50         # consecutive missing position TPDOs -> fault (0.5 s at 100 Hz)
  sdo_timeout_ms: 3000        # SDO reply timeout during configuration [ms]
  enable_timeout_ms: 3000     # each CiA 402 transition, also quick stop and disable [ms] (drivesim: 2 s)
  boot_timeout_ms: 20000      # drives' boot-up [ms]
  emulation:
    enabled: false            # drivesim on vcan0/vcan1 (started by the test)
    delay_cycles: 1
    lag_time_constant_s: 0.005
    max_velocity_rad_s: 10.0

safety:
  max_joint_error_rad: 0.2    # |command - measured| beyond this -> fault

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
