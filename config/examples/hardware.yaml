# teleopd on the robot cart: Phantom Omni / Geomagic Touch through OpenHaptics, six CiA 402 drives
# in CSP on two classical CAN buses (can0: joints 1-3, can1: joints 4-6) at 1 Mbit/s.
# Install as /etc/teleopd/teleopd.yaml; check with: teleopd --check-config -c /etc/teleopd/teleopd.yaml
# Every key: docs/configuration.md. Bring the buses up first (docs/deployment.md).

loop:
  rate_hz: 1000
  cpu: 1                     # isolate this CPU (isolcpus=1 or a cpuset) for the loop
  priority: 80
  require_realtime: true     # refuse to drive the arm without SCHED_FIFO and mlockall
  lock_memory: true
  stack_prefault_kib: 256
  overrun_fault_after: 5

master:
  backend: openhaptics
  stale_age_ms: 5            # the Touch dips to ~414 Hz (2.4 ms): 5 ms tolerates that
  stale_fault_ms: 20
  jump_threshold_m: 0.01
  openhaptics:
    device_name: ""   # "" = the default device, or the name given in Geomagic Touch Setup
    force_enabled: false

filters:
  master: {type: moving_average, order: 15}
  slave: {type: none}

mapping:
  k: 1.0
  registration_rpy_deg: [0, 0, 0]   # measure it on the cart: a wrong one mirrors the motion
  kp: 0.3
  kd: 0.001
  orientation_gain_per_s: 300
  lock_translation: false
  lock_orientation: false
  clutch: {button: 1, mode: hold}

slave:
  robot_file: robots/puma560_like.yaml
  feedback: commanded
  workspace: {min_m: [-0.8, -0.8, 0.2], max_m: [0.8, 0.8, 1.4]}
  ik: {damping_max_m: 0.02, manipulability_threshold: 0.001, max_increment: 0.002}

can:
  budget_ceiling_percent: 80
  buses:
    - {name: bus0, interface: can0, backend: socketcan, bitrate_bps: 1000000}
    - {name: bus1, interface: can1, backend: socketcan, bitrate_bps: 1000000}
  drives:                     # 2^17-count motor encoders, gear 100: 131072 * 100 / (2 pi) counts/rad
    - {name: j1, bus: bus0, node_id: 1, counts_per_unit: 2086075.6700940907, following_error_window: 0.02}
    - {name: j2, bus: bus0, node_id: 2, counts_per_unit: 2086075.6700940907, following_error_window: 0.02}
    - {name: j3, bus: bus0, node_id: 3, counts_per_unit: 2086075.6700940907, following_error_window: 0.02}
    - {name: j4, bus: bus1, node_id: 4, counts_per_unit: 2086075.6700940907, following_error_window: 0.02}
    - {name: j5, bus: bus1, node_id: 5, counts_per_unit: 2086075.6700940907, following_error_window: 0.02}
    - {name: j6, bus: bus1, node_id: 6, counts_per_unit: 2086075.6700940907, following_error_window: 0.02}
  master_heartbeat_ms: 20
  drive_master_timeout_ms: 100
  drive_heartbeat_ms: 20
  heartbeat_timeout_ms: 50
  sdo_timeout_ms: 100
  enable_timeout_ms: 500
  boot_timeout_ms: 3000
  emulation:
    enabled: false

safety:
  max_joint_error_rad: 0.05
  max_master_speed_m_s: 1.0   # master speed over the window above this -> fault [m/s]
  master_speed_window_ms: 15  # window the master speed is judged over [ms]
  max_tip_speed_m_s: 0.25     # commanded slave tip speed clamped to this [m/s]
  max_tracking_error_m: 0.02  # |reference - commanded or measured tip| beyond this -> fault [m]

logging:
  level: info
  target: auto

recording:
  enabled: false
  path: /var/lib/teleopd/recording.csv

control_socket:
  enabled: true
  path: /run/teleopd/teleopd.sock
  mode: 0660
