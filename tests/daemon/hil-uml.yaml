# teleopd configuration for the HIL test inside user-mode Linux (tests/daemon/hil_teleopd.sh),
# derived from config/examples/hil.yaml (same master motion, robot, buses, node ids, scaling).
#
# Why it differs: inside UML every system call costs ~42-60 us (clock_gettime included: there is
# no vDSO; on the host it is ~0.03 us) and a wake-up from a sleep ~200 us of the guest's one CPU
# (measured with a spinning process beside cyclictest: -21 % of its throughput at 1 kHz), which
# the loop, the two drivesim processes (one per bus, three drives each) and the test's helpers
# share. Measured with this file: teleopd's cycle computes in p50 ~0.43 ms there (18 us on the
# host) with drivesim below the loop (FIFO 70). At 1 kHz (tried: rate 1000, master 2000 Hz,
# moving average 15, tpdo_miss_limit 400) it tracked with rms 0.30 mm but overran 1.4-2 % of the
# cycles, and 53-56 ms guest stalls gave maxima of 3-8 mm; so the loop runs at 250 Hz, with lenient
# start-up timeouts. UML timing is functional evidence only
# (docs/reference.md#linux-and-uml-for-hil-tests): none of these figures is a performance figure.

loop:
  rate_hz: 250                 # 4 ms cycle: fits the guest; also the SYNC/interpolation period
  cpu: -1
  priority: 80                 # drivesim runs below this (chrt/--rt-priority in the test)
  require_realtime: false
  overrun_fault_after: 250     # lenient: 1 s of consecutive overruns (a stuck loop still faults)

master:
  backend: mock
  rate_hz: 500                 # above the loop rate, so every cycle has a fresh sample
  stale_age_ms: 30             # 3 cycles; the mock thread shares the guest's one CPU
  stale_fault_ms: 300
  # The mock thread runs at normal priority under three SCHED_FIFO threads; measured: starved
  # long enough that two samples 0.5 s into following were > 0.01 m apart ("master jump").
  jump_threshold_m: 0.05
  mock:
    # Stepped: the loop produces the mock's samples each cycle (MasterDevice::poll), no producer
    # thread. On the guest's one CPU a normal-priority producer thread under three SCHED_FIFO
    # processes was starved: "master stale" / "master jump" faults while following.
    drive: stepped
    scenario: conical_pendulum
    radius_m: 0.03
    frequency_hz: 0.5          # tip speed 2*pi*0.5*0.03 = 0.094 m/s
    height_amplitude_m: 0.005
    height_frequency_hz: 0.1
    # Clutch (button 1, hold): pressed -> following, released -> ready (the clutch stroke),
    # pressed again -> following until SIGTERM. Times from daemon start; start-up (boot-up, SDO
    # configuration, enable) must be done before the first press: the test checks that it is.
    buttons:
      - {t_s: 10.0, buttons: 1}
      - {t_s: 13.0, buttons: 0}
      - {t_s: 14.0, buttons: 1}

filters:
  master: {type: moving_average, order: 4}   # 16 ms window (order 15 at 1 kHz: 15 ms)
  slave: {type: none}

mapping:
  k: 1.0
  kp: 0.3
  # Error pole kp/kd: 300/s as in hil.yaml, (kp/kd) * period = 300/s * 4 ms = 1.2 < 2 as
  # docs/configuration.md requires; the orientation gain keeps its default (300/s) for the same
  # reason.
  kd: 0.001
  lock_orientation: true
  clutch: {button: 1, mode: hold}
  # The servo latency identified online over the bus (command sent vs the position the
  # drivesim processes report) and compensated: the test checks the identified value.
  latency_compensation: {mode: identified, latency_ms: 0}

slave:
  robot_file: ../../config/robots/puma560_like.yaml
  feedback: commanded
  workspace: {min_m: [-1.0, -1.0, 0.0], max_m: [1.0, 1.0, 1.6]}

can:
  buses:
    - {name: bus0, interface: vcan0, backend: socketcan, bitrate_bps: 1000000}
    - {name: bus1, interface: vcan1, backend: socketcan, bitrate_bps: 1000000}
  # One drivesim process per bus starts all its drives at the same encoder count (0), so the
  # start posture [0, -0.7, -0.2, 0, 1.2, 0] rad (as in hil.yaml) is given as joint offsets.
  drives:
    - {name: j1, bus: bus0, node_id: 1, counts_per_unit: 20860.756700940907}
    - {name: j2, bus: bus0, node_id: 2, counts_per_unit: 20860.756700940907, offset: -0.7}
    - {name: j3, bus: bus0, node_id: 3, counts_per_unit: 20860.756700940907, offset: -0.2}
    - {name: j4, bus: bus1, node_id: 4, counts_per_unit: 20860.756700940907}
    - {name: j5, bus: bus1, node_id: 5, counts_per_unit: 20860.756700940907, offset: 1.2}
    - {name: j6, bus: bus1, node_id: 6, counts_per_unit: 20860.756700940907}
  # Heartbeats every 50 ms (hil.yaml: 20 ms): fewer wake-ups in the guest. The consumer timeout
  # is not 3 periods as in hil.yaml but what the guest needs (docs/testing.md, "hil_teleopd: the
  # guest's timing and the heartbeat margins"). drivesim's producer keeps absolute deadlines, but
  # in the one-CPU guest it sends nothing while it does not run: measured inside the guest
  # (2026-12-25, 12 runs) the whole guest stalled up to 101 ms, and drivesim (FIFO 70) was kept
  # off the CPU by work above its priority (teleopd's FIFO 80 loop: compute up to 105 ms in one
  # cycle) for up to 200 ms, so its heartbeat gaps reached 212 ms; after a stall teleopd runs
  # before drivesim and judges the heartbeat that is due before it can be sent. Period 50 ms +
  # timeout 150 ms tolerated 95-100 ms of silence: 3 of 12 runs faulted a live drive (issue 25:
  # "drive 2: heartbeat timeout (154.1 ms ...)"). 500 ms tolerates 450 ms: over 2x the worst
  # measured. drivesim above the loop (FIFO 85) is no way out: the loop then overran 250 cycles in
  # a row ("loop overruns"). A drive that really goes silent still faults: the test kills the
  # drivesim of vcan1 and requires "heartbeat lost" of a node 4-6 within 500 ms + 1 cycle of it.
  master_heartbeat_ms: 50
  drive_master_timeout_ms: 500  # drivesim's consumer of teleopd's heartbeat (10 periods)
  drive_heartbeat_ms: 50
  heartbeat_timeout_ms: 500
  # Position TPDOs stop together with the heartbeats when drivesim dies; 200 cycles = 800 ms >
  # heartbeat_timeout_ms (500 ms), so the fault reported is "heartbeat lost", the check under test.
  tpdo_miss_limit: 200
  sdo_timeout_ms: 2000         # lenient (UML); real drives answer within a few ms
  enable_timeout_ms: 5000
  boot_timeout_ms: 10000
  emulation:
    enabled: false

safety:
  max_joint_error_rad: 0.3
  max_master_speed_m_s: 1.0   # master speed over the window above this -> fault [m/s]
  master_speed_window_ms: 15  # window the master speed is judged over [ms]
  max_tip_speed_m_s: 0.25     # commanded slave tip speed clamped to this [m/s]
  max_tracking_error_m: 0.02  # |reference - commanded or measured tip| beyond this -> fault [m]

logging:
  level: info
  target: console

control_socket:
  enabled: true
  path: /tmp/teleopd-hil.sock
  mode: 0660
