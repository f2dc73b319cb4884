# Hardware-in-the-loop bench: mock master in-process, six drives emulated by a separate `drivesim`
# process on vcan0 (nodes 1-3) and vcan1 (nodes 4-6). Used by tests/daemon/hil_teleopd.sh inside
# user-mode Linux; by hand (docs/hil.md):
#   drivesim --interface vcan0 --nodes 1,2,3 & drivesim --interface vcan1 --nodes 4,5,6 &
#   teleopd -c config/examples/hil.yaml --duration 10

loop:
  rate_hz: 1000
  cpu: -1
  priority: 80
  require_realtime: false
  overrun_fault_after: 20    # the UML guest has one CPU shared with drivesim

master:
  backend: mock
  rate_hz: 1000
  stale_age_ms: 5
  stale_fault_ms: 50
  jump_threshold_m: 0.01
  mock:
    scenario: conical_pendulum
    radius_m: 0.03
    frequency_hz: 0.5
    height_amplitude_m: 0.005
    height_frequency_hz: 0.1
    # No button schedule: the HIL test engages and disengages through teleopctl (start-up time
    # inside the single-CPU guest is not predictable).

filters:
  master: {type: moving_average, order: 15}
  slave: {type: none}

mapping:
  k: 1.0
  kp: 0.3
  kd: 0.001
  lock_orientation: true
  clutch: {button: 1, mode: hold}

slave:
  robot_file: robots/puma560_like.yaml
  feedback: commanded
  workspace: {min_m: [-1.0, -1.0, 0.0], max_m: [1.0, 1.0, 1.6]}

can:
  buses:
    - {name: bus0, interface: vcan0, backend: socketcan, bitrate_bps: 1000000}
    - {name: bus1, interface: vcan1, backend: socketcan, bitrate_bps: 1000000}
  drives:
    - {name: j1, bus: bus0, node_id: 1, counts_per_unit: 20860.756700940907}
    - {name: j2, bus: bus0, node_id: 2, counts_per_unit: 20860.756700940907}
    - {name: j3, bus: bus0, node_id: 3, counts_per_unit: 20860.756700940907}
    - {name: j4, bus: bus1, node_id: 4, counts_per_unit: 20860.756700940907}
    - {name: j5, bus: bus1, node_id: 5, counts_per_unit: 20860.756700940907}
    - {name: j6, bus: bus1, node_id: 6, counts_per_unit: 20860.756700940907}
  master_heartbeat_ms: 20
  drive_master_timeout_ms: 200
  drive_heartbeat_ms: 20
  heartbeat_timeout_ms: 60
  sdo_timeout_ms: 1000        # the UML guest is slow; real drives answer within a few ms
  enable_timeout_ms: 2000
  boot_timeout_ms: 5000
  emulation:
    enabled: false

safety:
  max_joint_error_rad: 0.3

logging:
  level: info
  target: console

control_socket:
  enabled: true
  path: /tmp/teleopd-hil.sock
  mode: 0660
