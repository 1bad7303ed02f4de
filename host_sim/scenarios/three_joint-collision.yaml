# The 3-joint arm (host_sim/robots/three_joint_arm.urdf) on three_joint-move's path, faster (2 s),
# runs its shoulder into a wall at -0.8 rad (a joint-space penalty spring-damper); the momentum
# observer in the loop detects it and the reaction takes over. Compare the reactions with
# tools/interaction/reaction_table.py --scenario host_sim/scenarios/three_joint-collision.yaml
# (docs/interaction.md has the table).
name: three_joint-collision
description: the 3-joint arm's shoulder runs into a joint wall during a 2 s move; observer and reaction in the loop
duration_s: 2
control:
  period_s: 0.001
  plant_substeps: 10
model:
  type: serial_chain
  urdf: three_joint_arm.urdf
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [1.14, 4.75, 0.862]
  stiffness_Nm_per_rad: [3000, 5000, 2000]
plant:
  torque_limit_Nm: null
trajectory:
  type: rest_to_rest
  start_rad: [0, -0.5, 1]
  goal_rad: [1, -1.2, 1.8]
  start_s: 0
  move_duration_s: 2
path: direct
initial_state:
  ql_rad: [0, -0.5, 1]
  dql_rad_s: [0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0]
controller:
  type: passivity_based
  Lambda_per_s: [20, 20, 20]
  Kv_link_Nms_per_rad: [54.4578, 36.9748, 1.7904]
  Kv_motor_Nms_per_rad: [22.8, 95, 17.24]
joint_walls:
  - {joint: 1, position_rad: -0.8, side: lower, stiffness_Nm_per_rad: 5000, damping_Nms_per_rad: 50}
interaction:
  observer_gain_per_s: [50, 50, 50]
  contact_threshold_Nm: [2, 2, 2]
  collision_threshold_Nm: [5, 5, 5]
  reaction: reflex
