# The paper's arm (paper-case1: nonadaptive law, exact parameters) on the direct path, with a
# joint wall in its way: the sinusoid takes the shoulder (joint 0) down from 1.1 rad towards
# 0.5 rad, and a wall at 0.7 rad stops it. The momentum observer in the loop detects the contact
# and the gravity-compensated torque mode takes over (docs/interaction.md: the detection delay
# measured on this file). fj-collision replays its trace.csv offline.
name: paper-case1-collision
description: the paper's arm, nonadaptive, runs its shoulder into a joint wall at 0.7 rad; observer and gravity reaction in the loop
duration_s: 3
control:
  period_s: 0.001
  plant_substeps: 10
model:
  type: two_link_planar_arm
  links:
    - {mass_kg: 1.0, length_m: 0.5}
    - {mass_kg: 0.8, length_m: 0.4}
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.1, 0.05]
  stiffness_Nm_per_rad: [100, 80]
plant:
  torque_limit_Nm: null
trajectory:
  type: sinusoid
  offset_rad: [1.0, 1.2]
  amplitude_rad: [-0.5, -0.4]
  frequency_rad_s: [1, 1]
controller:
  type: nonadaptive
  Lambda_l: [2, 2]
  Lambda_m: [3, 3]
  K_l: [10, 10]
  K_m: [10, 10]
  epsilon: 0.5
  delta: 1.0
  k0: 1.0
  k_integration: energy
# Joint walls act on the direct path only (the plant's penalty spring-damper).
path: direct
initial_state:
  ql_rad: [1.1, 1.1]
  dql_rad_s: [0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0]
# A stiff obstacle for this light arm: 1000 N m/rad against the springs' 100 N m/rad.
joint_walls:
  - {joint: 0, position_rad: 0.7, side: lower, stiffness_Nm_per_rad: 1000, damping_Nms_per_rad: 5}
# Thresholds: the arm's gravity torques are up to 8 N m; with exact states the free-motion
# residual is 1.2e-3 N m (docs/interaction.md), so 0.5 / 1 N m leaves room for sensor error.
interaction:
  observer_gain_per_s: [50, 50]
  contact_threshold_Nm: [0.5, 0.5]
  collision_threshold_Nm: [1, 1]
  reaction: gravity
