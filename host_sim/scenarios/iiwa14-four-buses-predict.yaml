# iiwa14-four-buses at iiwa14-move's full gains, with the loop's transport-delay compensation
# (docs/delay.md): each tick the law gets the state predicted, from the model and the torques
# already sent, to the instant its command acts (the feedback is one period old on these buses;
# the torque acts 0.3 ms or 0.5 ms after the tick, as the joint's frame waits on its bus).
# Without the prediction these gains stop the loop after 2.3 s (fault 200);
# iiwa14-four-buses runs without it at a quarter of them.
name: iiwa14-four-buses-predict
description: iiwa14-move at its full gains on the firmware path over four 1 Mbit/s CAN buses, with delay compensation
duration_s: 5
control:
  period_s: 0.001
  plant_substeps: 10
model:
  type: serial_chain
  urdf: lbr_iiwa14.urdf          # host_sim/robots/ (docs/robots.md)
  gravity_m_s2: 9.81          # along -z of the URDF's base frame
  motor_inertia_kgm2: [0.6, 0.6, 0.3, 0.3, 0.1, 0.05, 0.05]   # rotor inertia reflected through a 1:100 gear; stiffness of the order of the iiwa's harmonic drives (test values, not KUKA data)
  stiffness_Nm_per_rad: [5000, 5000, 3000, 3000, 1500, 1000, 1000]
plant:
  torque_limit_Nm: null
trajectory:
  type: rest_to_rest          # C4 (degree-9) rest-to-rest move through the workspace in 3 s
  start_rad: [0, 0.3, 0, -1.2, 0, 0.6, 0]
  goal_rad: [0.8, -0.2, 0.5, -0.6, 0.7, -0.3, 0.9]
  start_s: 0
  move_duration_s: 3
path: firmware
hardware:
  bus_bitrate_bps: 1000000          # each bus: 1 Mbit/s, frames serialised with arbitration
  bus_of_joint: [0, 0, 1, 1, 2, 2, 3]
  # The iiwa 14's maximum joint torques (KUKA's data sheet, joint side), not the 50 N m default.
  loop_torque_limit_Nm: [320, 320, 176, 176, 110, 40, 40]
  delay_compensation: predict       # feedback ages and command delays derived from the wire
  prediction_substeps: 10           # RK4 at 0.1 ms over the 1.3-1.5 ms horizon, as the plant
initial_state:                # at rest on the move's start, springs holding gravity
  ql_rad: [0, 0.3, 0, -1.2, 0, 0.6, 0]
  dql_rad_s: [0, 0, 0, 0, 0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0, 0, 0, 0, 0]
controller:                   # iiwa14-move's gains (docs/derivation_passivity.md's rule at 20 rad/s)
  type: passivity_based
  Lambda_per_s: [20, 20, 20, 20, 20, 20, 20]
  Kv_link_Nms_per_rad: [34.599, 74.9822, 15.7142, 16.91, 0.314, 0.3368, 0.02]
  Kv_motor_Nms_per_rad: [12, 12, 6, 6, 2, 1, 1]
