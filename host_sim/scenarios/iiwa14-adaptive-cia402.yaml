# iiwa14-adaptive with CiA 402 servo drives on its seven joints: the firmware is the NMT master
# and SYNC producer; the drives boot into pre-operational with factory defaults, and the firmware
# configures each by SDO (identity read, PDO mapping, mode, heartbeat, RPDO timeout, rated
# torque) from the boot tables that fj-canopen-config's check makes of the bus file and the
# drives' EDS, before it enables them (docs/drives.md). Then the loop runs as on the CANSimple
# drives, with CiA 402's quantisation (1 per mille of 0.5 N m at the motor, 2^17 counts per motor
# turn) and its motor feedback one SYNC old, which the loop's predictor bridges
# (delay_compensation: predict). The ideal wire, so that the processor-in-the-loop
# image on the M7 (fj-pil-iiwa14-adaptive-cia402, tests/pil/) runs the same experiment; at
# 1 Mbit/s seven CiA 402 joints and their link encoders do not fit one bus (docs/drives.md).
name: iiwa14-adaptive-cia402
description: iiwa14-adaptive through seven CiA 402 drives booted by SDO from their EDS (host_sim/drives/iiwa14-cia402.bus.yaml)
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
path: firmware                # the loop over the simulated CAN bus (ideal wire), as on the target
hardware:
  drive_protocol: cia402
  cia402_rated_torque_mNm: 500     # motor side: the loop's 50 N m joint limit through the gear
  cia402_counts_per_rev: 131072    # 17-bit motor encoder
  cia402_boot: sdo                 # factory-default drives, configured by SDO before any torque
  cia402_boot_bus: iiwa14-cia402.bus.yaml   # host_sim/drives/: the tables come from the drives' EDS
  # The motor feedback is one SYNC old: the loop predicts the state to the instant its command
  # acts (docs/delay.md). Without it this run tracks about 400x worse (docs/drives.md).
  delay_compensation: predict
# Otherwise the defaults, as the image has them: the ideal wire, one bus; the loop's torque limit,
# 50 N m a joint, is above the 42 N m this move needs.
initial_state:                # at rest on the move's start, springs holding gravity
  ql_rad: [0, 0.3, 0, -1.2, 0, 0.6, 0]
  dql_rad_s: [0, 0, 0, 0, 0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0, 0, 0, 0, 0]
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
