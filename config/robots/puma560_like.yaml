# PUMA-560-like 6R arm with a spherical wrist (Corke's standard-DH PUMA 560 dimensions).
# Schema and convention: docs/control.md ("Robot model files"). Standard DH (KDL Frame::DH):
# T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i); revolute: theta_i = q_i + theta_offset_rad;
# prismatic: d_i = d_m + q_i. Lengths [m], angles [rad], limits [rad] or [m], max_velocity [rad/s]
# or [m/s]. Must stay identical to teleop::control::robots::puma560_like() (a test compares them).
# Joint limits: q1 +-160 deg, q2 -225..45, q3 -45..225, q4 -110..170, q5 +-100, q6 +-266 deg.
name: puma560_like
convention: standard_dh
joints:
  - {type: revolute, a_m: 0, alpha_rad: 1.5707963267948966, d_m: 0, theta_offset_rad: 0, min: -2.792526803190927, max: 2.792526803190927, max_velocity: 2}
  - {type: revolute, a_m: 0.4318, alpha_rad: 0, d_m: 0, theta_offset_rad: 0, min: -3.9269908169872414, max: 0.7853981633974483, max_velocity: 2}
  - {type: revolute, a_m: 0.0203, alpha_rad: -1.5707963267948966, d_m: 0.15005, theta_offset_rad: 0, min: -0.7853981633974483, max: 3.9269908169872414, max_velocity: 2.5}
  - {type: revolute, a_m: 0, alpha_rad: 1.5707963267948966, d_m: 0.4318, theta_offset_rad: 0, min: -1.9198621771937625, max: 2.9670597283903604, max_velocity: 4}
  - {type: revolute, a_m: 0, alpha_rad: -1.5707963267948966, d_m: 0, theta_offset_rad: 0, min: -1.7453292519943295, max: 1.7453292519943295, max_velocity: 4}
  - {type: revolute, a_m: 0, alpha_rad: 0, d_m: 0, theta_offset_rad: 0, min: -4.642575810304916, max: 4.642575810304916, max_velocity: 5}
base: {xyz_m: [0, 0, 0.6718], rpy_rad: [0, 0, 0]}
tool: {xyz_m: [0, 0, 0.1], rpy_rad: [0, 0, 0]}
