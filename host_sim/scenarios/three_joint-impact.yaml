# three_joint-adaptive (the paper's adaptive law on the 3-joint arm, firmware path, ideal wire)
# with a 10 N m joint torque on joint 2 from 0.5 s to 0.8 s and the collision monitor in the loop
# (K_O = 200 1/s: the lag crosses 5 N m at the 4th sample). No reaction, so the law tracks on
# through the push. The processor-in-the-loop image fj-pil-three_joint-impact (tests/pil/, the
# M4F in float) runs the same and is compared with this file: its events, tick for tick.
name: three_joint-impact
description: three_joint-adaptive with a 10 N m torque on joint 2 mid-move and the collision monitor in the loop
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
path: firmware                # the loop over the simulated CAN bus (ideal wire), as on the target
initial_state:                # at rest on the move's start, springs holding gravity
  ql_rad: [0, -0.5, 1]
  dql_rad_s: [0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0]
controller:
  type: adaptive
  Lambda_l: 2
  Lambda_m: 3
  K_l: 10
  K_m: 10
  epsilon: 0.5
  delta: 1
  k0: 1
  # r stands in for the unknown stiffness in q_md-hat (the paper's 150 is its arm's); these arms'
  # springs are 1000-5000 N m/rad.
  r: 3000
  Gamma_theta: 0.5
  Gamma_J: 0.1
  Gamma_K: 0.1
  theta_hat0: model
  J_hat0: model
  K_hat0: model
external_torques:              # a push on the shoulder (joint index 1) mid-move
  - {joint: 1, torque_Nm: 10, start_s: 0.5, duration_s: 0.3}
interaction:                   # the momentum observer in the loop; events only, no reaction
  observer_gain_per_s: [200, 200, 200]
  contact_threshold_Nm: [2.5, 2.5, 2.5]
  collision_threshold_Nm: [5, 5, 5]
  reaction: none
