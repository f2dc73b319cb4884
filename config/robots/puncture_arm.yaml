# Puncture-style arm: joints 1-4 position the wrist and point the needle, joint 5 rolls the needle
# about its axis (z4 = z5), joint 6 (prismatic) inserts it along that axis.
# Schema and convention: docs/control.md ("Robot model files"). Standard DH (KDL Frame::DH):
# T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); revolute: theta_i = q_i + theta_offset_rad;
# prismatic: d_i = d_m + q_i. Lengths [m], angles [rad], limits [rad] or [m], max_velocity [rad/s]
# or [m/s]. Must stay identical to teleop::control::robots::puncture_arm() (a test compares them).
name: puncture_arm
convention: standard_dh
joints:
  - {type: revolute, a_m: 0, alpha_rad: 1.5707963267948966, d_m: 0.35, theta_offset_rad: 0, min: -2.9670597283903604, max: 2.9670597283903604, max_velocity: 1.5}
  - {type: revolute, a_m: 0.3, alpha_rad: 0, d_m: 0, theta_offset_rad: 1.5707963267948966, min: -2.0943951023931953, max: 2.0943951023931953, max_velocity: 1.5}
  - {type: revolute, a_m: 0, alpha_rad: 1.5707963267948966, d_m: 0, theta_offset_rad: 0, min: -2.356194490192345, max: 2.356194490192345, max_velocity: 2}
  - {type: revolute, a_m: 0, alpha_rad: -1.5707963267948966, d_m: 0.25, theta_offset_rad: 0, min: -2.9670597283903604, max: 2.9670597283903604, max_velocity: 2.5}
  - {type: revolute, a_m: 0, alpha_rad: 0, d_m: 0.05, theta_offset_rad: 0, min: -3.141592653589793, max: 3.141592653589793, max_velocity: 3}
  - {type: prismatic, a_m: 0, alpha_rad: 0, d_m: 0.1, theta_offset_rad: 0, min: 0, max: 0.12, max_velocity: 0.05}
base: {xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
tool: {xyz_m: [0, 0, 0], rpy_rad: [0, 0, 0]}
