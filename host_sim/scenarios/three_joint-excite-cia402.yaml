# three_joint-excite on the firmware path, with the hardware and the model error of a real first
# run: CiA 402 drives with 2^17-count motor encoders behind 100:1 gears, 2^17-count link
# encoders, 500 us of bus latency and 1 % of the frames lost (an ideal-bitrate wire: at 1 Mbit/s
# three CiA 402 joints and their link encoders load the bus to 99.9 % and the feedback goes
# stale), motor Coulomb friction, and a controller whose model is 30 % off (K, J and every link
# parameter). The log fj-identify reads is this run's trace (docs/identification.md).
name: three_joint-excite-cia402
description: three_joint-excite through CiA 402 drives, 500 us latency, 1 % loss, model 30 % off
duration_s: 10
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
  motor_viscous_Nms_per_rad: [0.5, 1.0, 0.3]
  motor_coulomb_Nm: [1.0, 2.0, 0.5]   # 1 to 2 % of the peak torques (Gaz et al. 2019's range)
trajectory:
  type: sinusoid
  offset_rad: [0, -0.8, 1.2]
  amplitude_rad: [0.9, 0.5, 0.5]
  frequency_rad_s: [1.5, 1.9, 2.7]
path: firmware
hardware:
  drive_protocol: cia402
  cia402_counts_per_rev: 131072    # 17-bit motor encoder
  cia402_rated_torque_mNm: 2000    # the loop's 200 N m limit at the joint through the gear
  gear_ratio: [100, 100, 100]
  link_encoder_counts_per_rev: [131072, 131072, 131072]
  bus_bitrate_bps: 0
  bus_latency_us: 500
  bus_drop_probability: 0.01
  loop_torque_limit_Nm: [200, 200, 200]
initial_state:
  ql_rad: [0, -0.8, 1.2]
  dql_rad_s: [1.35, 0.95, 1.35]
  qm_rad: static
  dqm_rad_s: [1.35, 0.95, 1.35]
controller:
  type: passivity_based
  Lambda_per_s: [20, 20, 20]
  Kv_link_Nms_per_rad: [54.4578, 36.9748, 1.7904]
  Kv_motor_Nms_per_rad: [22.8, 95, 17.24]
  model_scale:
    K_scale: [1.3, 0.7, 1.3]
    J_scale: [0.7, 1.3, 0.7]
    theta_scale: [1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3,
                  0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7,
                  1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3]
