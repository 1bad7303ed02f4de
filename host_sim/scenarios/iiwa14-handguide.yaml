# Hand-guiding the KUKA LBR iiwa 14 R820 (7 joints, host_sim/robots/lbr_iiwa14.urdf): the
# joint_impedance law with zero stiffness (gravity compensation and motor damping only), the
# URDF's joint limits as virtual walls and a velocity limit (docs/interaction.md, Hand-guiding).
# A person pushes the base joint towards its upper limit and the elbow for a moment; the arm
# yields, the base joint stops in its wall before the limit, and its speed stays near the limit.
name: iiwa14-handguide
description: hand-guiding the iiwa 14 (joint_impedance, zero stiffness, walls at the joint limits, velocity limit) - a person pushes
duration_s: 2
control:
  period_s: 0.001
  plant_substeps: 10
model:
  type: serial_chain
  urdf: lbr_iiwa14.urdf
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.6, 0.6, 0.3, 0.3, 0.1, 0.05, 0.05]   # iiwa14-move's (test values, not KUKA data)
  stiffness_Nm_per_rad: [5000, 5000, 3000, 3000, 1500, 1000, 1000]
plant:
  torque_limit_Nm: null
trajectory:                   # the law's reference: at rest (zero stiffness: only q_d' = 0 enters)
  type: rest_to_rest
  start_rad: [2.4, 0.3, 0, -1.2, 0, 0.6, 0]
  goal_rad: [2.4, 0.3, 0, -1.2, 0, 0.6, 0]
  start_s: 0
  move_duration_s: 1
path: direct
divergence_threshold_rad: 10  # the arm is meant to leave the reference
initial_state:                # at rest, springs holding gravity
  ql_rad: [2.4, 0.3, 0, -1.2, 0, 0.6, 0]
  dql_rad_s: [0, 0, 0, 0, 0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0, 0, 0, 0, 0]
controller:
  type: joint_impedance
  stiffness_Nm_per_rad: [0, 0, 0, 0, 0, 0, 0]         # K_q: none, the arm floats
  damping_Nms_per_rad: [20, 20, 10, 10, 4, 2, 2]      # D on the motor velocity
  inertia_ratio: [1, 1, 1, 1, 1, 1, 1]                # no torque feedback: with rho = 1.5 or 2 and this little
                                                      # damping the wrist's spring mode grows at 1 kHz (docs/interaction.md)
  lower_limit_rad: [-2.9671, -2.0944, -2.9671, -2.0944, -2.9671, -2.0944, -3.0543]   # the URDF's
  upper_limit_rad: [2.9671, 2.0944, 2.9671, 2.0944, 2.9671, 2.0944, 3.0543]
  wall_width_rad: [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1]                  # walls begin 0.1 rad inside
  wall_stiffness_Nm_per_rad: [1000, 1000, 600, 600, 300, 200, 200]     # k_w
  wall_damping_Nms_per_rad: [100, 100, 50, 50, 20, 10, 10]             # d_w
  velocity_limit_rad_s: [0.5, 0.5, 0.5, 0.5, 0.8, 0.8, 0.8]            # on the motor velocity
  velocity_damping_Nms_per_rad: [200, 200, 100, 100, 40, 20, 20]       # d_v above the limit
external_torques:             # the person's push on the links, ramped up over 80 ms in 5 steps (events add up)
  - {joint: 0, torque_Nm: 3, start_s: 0.10, duration_s: 1.9}   # base joint, 15 N m towards its upper limit
  - {joint: 0, torque_Nm: 3, start_s: 0.12, duration_s: 1.88}
  - {joint: 0, torque_Nm: 3, start_s: 0.14, duration_s: 1.86}
  - {joint: 0, torque_Nm: 3, start_s: 0.16, duration_s: 1.84}
  - {joint: 0, torque_Nm: 3, start_s: 0.18, duration_s: 1.82}
  - {joint: 3, torque_Nm: -4, start_s: 0.20, duration_s: 0.4}  # elbow, a short 8 N m push
  - {joint: 3, torque_Nm: -4, start_s: 0.24, duration_s: 0.32}
