# The closed-loop identification proof on the paper's arm (identify_proof.sh): the excitation
# of fj-excite (the trajectory below; the script writes it again) run on the firmware path with
# CiA 402 drives (2^17-count motor encoders behind 100:1 gears), 2^17-count link encoders, 500 us
# of bus latency and 1 % of the frames lost, by passivity_based with a model 30 % off (K, J and
# each of the arm's five dynamic parameters, alternately +30 % and -30 %). The plant (the truth)
# is paper-case1's arm with motor Coulomb friction at about 3 % of each joint's peak excitation
# torque (9.1 and 2.0 N m, fj-excite's limit_use) and viscous friction.
name: paper-excite-cia402
description: fj-excite's excitation of the paper arm through CiA 402 drives, 500 us latency, 1 % loss, model 30 % off
duration_s: 20             # two periods
control:
  period_s: 0.001
  plant_substeps: 10
model:                      # the arm of paper-case1.yaml; host_sim/robots/paper_arm.urdf is the same arm
  type: two_link_planar_arm
  links:
    - {mass_kg: 1.0, length_m: 0.5}
    - {mass_kg: 0.8, length_m: 0.4}
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.1, 0.05]
  stiffness_Nm_per_rad: [100, 80]
plant:
  torque_limit_Nm: null
  motor_coulomb_Nm: [0.3, 0.06]
  motor_viscous_Nms_per_rad: [0.05, 0.02]
trajectory:
  type: fourier
  period_s: 10
  q0_rad: [1, 1.2]
  a:
    - [-0.6199993452, 0.3843807111, 0.3079496335, 0.2089772463, -0.2813082457]
    - [-0.4727797825, 0.0231982226, 0.5999041865, 0.1401205689, -0.2904431956]
  b:
    - [0.1605250648, -0.2239569098, -0.1526963628, -0.3051881775, 0.3932461107]
    - [-0.07994247195, 0.1237859002, 0.108582852, 0.01767059118, -0.1128120499]
path: firmware
hardware:
  drive_protocol: cia402
  cia402_counts_per_rev: 131072    # 17-bit motor encoder
  cia402_rated_torque_mNm: 200     # motor side: 20 N m at the joint, 0.02 N m per thousandth
  gear_ratio: [100, 100]
  link_encoder_counts_per_rev: [131072, 131072]
  bus_bitrate_bps: 0
  bus_latency_us: 500
  bus_drop_probability: 0.01
  loop_torque_limit_Nm: [20, 20]
  max_deflection_rad: [1.1, 1.3]   # paper-case1-cia402's
initial_state:              # at rest at the excitation's q0, springs holding gravity
  ql_rad: [1, 1.2]
  dql_rad_s: [0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0]
controller:
  type: passivity_based     # passivity_based-paper's gains
  Lambda_per_s: [20, 20]
  Kv_link_Nms_per_rad: [10, 10]
  Kv_motor_Nms_per_rad: [5, 5]
  model_scale:
    K_scale: [1.3, 0.7]
    J_scale: [0.7, 1.3]
    theta_scale: [1.3, 0.7, 1.3, 0.7, 1.3]
