# Joint impedance (docs/interaction.md) on the paper's two-link arm (paper-case1's model): a hold
# at (1.1, 1.1) rad with K_q 40/30 N m/rad against the springs' 100/80, and a 2 N m push on
# joint 1 (0-based) from 0.5 s; the arm yields to it and comes back when it ends at 1.5 s.
name: paper-impedance
description: joint impedance on the paper's two-link arm - a hold, pushed on joint 1 for 1 s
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
  type: rest_to_rest
  start_rad: [1.1, 1.1]
  goal_rad: [1.1, 1.1]
  start_s: 0
  move_duration_s: 1
path: direct                   # joint_impedance runs on the direct path only
initial_state:
  ql_rad: [1.1, 1.1]
  dql_rad_s: [0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0]
controller:
  type: joint_impedance
  stiffness_Nm_per_rad: [40, 30]   # K_q [N m/rad], link side, 0 <= K_q < K
  damping_Nms_per_rad: [4, 2]      # D [N m s/rad], on the motor velocity
  inertia_ratio: [2, 2]            # rho: torque feedback, the motor inertia felt J / rho
external_torques:
  - {joint: 1, torque_Nm: 2, start_s: 0.5, duration_s: 1}
