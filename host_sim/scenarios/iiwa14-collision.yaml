# The KUKA LBR iiwa 14 on iiwa14-move's 3 s C4 move meets a joint wall: joint 1 (0-based, the
# shoulder's A2) travels from 0.3 rad down to -0.2 rad and a wall at 0.1 rad stops it (a
# joint-space penalty spring-damper; the direct path). The momentum observer in the loop detects
# the contact and the gravity-compensated torque mode takes over (docs/interaction.md: the
# detection delay measured on this file; tools/interaction/reaction_table.py compares the
# reactions). fj-collision replays its trace.csv offline.
name: iiwa14-collision
description: the iiwa on iiwa14-move's path runs joint 1 into a joint wall at 0.1 rad; observer and gravity reaction in the loop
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
path: direct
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
joint_walls:
  - {joint: 1, position_rad: 0.1, side: lower, stiffness_Nm_per_rad: 5000, damping_Nms_per_rad: 50}
# K_O = 200 1/s: a 10 N m step crosses 5 N m after ln 2 / K_O = 3.5 ms.
interaction:
  observer_gain_per_s: [200, 200, 200, 200, 200, 200, 200]
  contact_threshold_Nm: [2.5, 2.5, 2.5, 2.5, 2.5, 2.5, 2.5]
  collision_threshold_Nm: [5, 5, 5, 5, 5, 5, 5]
  reaction: gravity
