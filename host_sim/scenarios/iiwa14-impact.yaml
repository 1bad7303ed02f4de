# The detection-delay goal on the KUKA LBR iiwa 14: iiwa14-move's 3 s C4 move on the firmware
# path (the loop over the simulated CAN bus, ideal wire) at 1 kHz with 2^17-count link encoders,
# and a 10 N m joint-space impact: a link-side torque step on joint 1 (0-based) from 1.5 s, in the
# middle of the move, for 0.3 s. The monitor only logs (reaction none). Its thresholds sit above
# this rig's free-motion residual (docs/interaction.md has both, measured on this file).
name: iiwa14-impact
description: the iiwa on the firmware path with 2^17-count link encoders; a 10 N m joint-torque step on joint 1 mid-move; observer in the loop
duration_s: 3
control:
  period_s: 0.001
  plant_substeps: 10
model:
  type: serial_chain
  urdf: lbr_iiwa14.urdf
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.6, 0.6, 0.3, 0.3, 0.1, 0.05, 0.05]
  stiffness_Nm_per_rad: [5000, 5000, 3000, 3000, 1500, 1000, 1000]
plant:
  torque_limit_Nm: null
trajectory:
  type: rest_to_rest
  start_rad: [0, 0.3, 0, -1.2, 0, 0.6, 0]
  goal_rad: [0.8, -0.2, 0.5, -0.6, 0.7, -0.3, 0.9]
  start_s: 0
  move_duration_s: 3
path: firmware
hardware:
  # 2^17 counts per revolution at the link; the link velocity is the encoder's reported one
  # (1 mrad/s steps). link_velocity: estimated (the loop's tracking estimator) lets more error
  # into r: docs/interaction.md.
  link_encoder_counts_per_rev: [131072, 131072, 131072, 131072, 131072, 131072, 131072]
  link_velocity: reported
  # The iiwa 14's maximum joint torques (KUKA's data sheet, joint side), not the 50 N m default.
  loop_torque_limit_Nm: [320, 320, 176, 176, 110, 40, 40]
initial_state:
  ql_rad: [0, 0.3, 0, -1.2, 0, 0.6, 0]
  dql_rad_s: [0, 0, 0, 0, 0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0, 0, 0, 0, 0]
controller:
  type: passivity_based
  Lambda_per_s: [20, 20, 20, 20, 20, 20, 20]
  Kv_link_Nms_per_rad: [34.599, 74.9822, 15.7142, 16.91, 0.314, 0.3368, 0.02]
  Kv_motor_Nms_per_rad: [12, 12, 6, 6, 2, 1, 1]
external_torques:
  - {joint: 1, torque_Nm: 10, start_s: 1.5, duration_s: 0.3}
# K_O = 200 1/s: the step crosses 5 N m after ln 2 / K_O = 3.5 ms (the ideal lag).
interaction:
  observer_gain_per_s: [200, 200, 200, 200, 200, 200, 200]
  contact_threshold_Nm: [2.5, 2.5, 2.5, 2.5, 2.5, 2.5, 2.5]
  collision_threshold_Nm: [5, 5, 5, 5, 5, 5, 5]
  reaction: none
