# The false-positive goal of the collision monitor on the KUKA LBR iiwa 14: iiwa14-move's 3 s C4
# move and 2 s hold on the firmware path at 1 kHz, with the sweep's hardware (2^14-count link
# encoders, 500 us of CAN latency, transport-delay prediction so that iiwa14-move's gains stay
# stable under it) and nothing touching the arm. The monitor only logs (reaction none), at
# K_O = 200 1/s (iiwa14-impact's) and the per-joint levels docs/interaction.md recommends, derived
# from the free-motion residual of fj-sweep trials on this file under +-10 % model mismatch
# (tools/bench/interaction_false_positives.sh).
name: iiwa14-free-space
description: the iiwa in free space on the firmware path with 2^14-count link encoders and 500 us latency; the collision monitor at the recommended thresholds
duration_s: 5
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
  link_encoder_counts_per_rev: [16384, 16384, 16384, 16384, 16384, 16384, 16384]
  bus_latency_us: 500
  # Without prediction iiwa14-move's gains stop the loop under 500 us (fault 200; docs/delay.md).
  delay_compensation: predict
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
# The recommended levels: contact 1.5 x the largest free-space |r| of 200 trials (seed 1),
# rounded up to 0.5 N m, collision 2 x contact (docs/interaction.md has the budget).
interaction:
  observer_gain_per_s: [200, 200, 200, 200, 200, 200, 200]
  contact_threshold_Nm: [2, 11, 1.5, 7, 1, 1, 0.5]
  collision_threshold_Nm: [4, 22, 3, 14, 2, 2, 1]
  reaction: none
