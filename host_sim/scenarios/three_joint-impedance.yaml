# Joint impedance (docs/interaction.md) on the 3-joint arm (host_sim/robots/three_joint_arm.urdf)
# along three_joint-move's 3 s C4 move, then 2 s of hold: K_q 600/1000/400 N m/rad against the
# springs' 3000/5000/2000, D 60/150/30 N m s/rad, torque feedback rho = 2 (the gains of
# tests/closed_loop/joint_impedance_test.cpp). An impedance follows its reference with the lag
# its stiffness allows; push on it with external_torques (docs/interaction.md).
name: three_joint-impedance
description: joint impedance on the 3-joint arm along three_joint-move's C4 move (K_q 600/1000/400 N m/rad)
duration_s: 5
control:
  period_s: 0.001
  plant_substeps: 10
model:
  type: serial_chain
  urdf: three_joint_arm.urdf          # host_sim/robots/ (docs/robots.md)
  gravity_m_s2: 9.81          # along -z of the URDF's base frame
  motor_inertia_kgm2: [1.14, 4.75, 0.862]   # J = Jm G^2 of the PUMA 560 motors (Armstrong, Khatib & Burdick 1986; see the URDF); stiffness chosen (harmonic-drive order, not PUMA data)
  stiffness_Nm_per_rad: [3000, 5000, 2000]
plant:
  torque_limit_Nm: null
trajectory:
  type: rest_to_rest          # C4 (degree-9) rest-to-rest move through the workspace in 3 s
  start_rad: [0, -0.5, 1]
  goal_rad: [1, -1.2, 1.8]
  start_s: 0
  move_duration_s: 3
path: direct                  # joint_impedance runs on the direct path only
initial_state:                # at rest on the move's start, springs holding gravity
  ql_rad: [0, -0.5, 1]
  dql_rad_s: [0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0]
controller:
  type: joint_impedance
  stiffness_Nm_per_rad: [600, 1000, 400]   # K_q [N m/rad], link side, 0 <= K_q < K
  damping_Nms_per_rad: [60, 150, 30]       # D [N m s/rad], on the motor velocity
  inertia_ratio: [2, 2, 2]                 # rho: torque feedback, the motor inertia felt J / rho
