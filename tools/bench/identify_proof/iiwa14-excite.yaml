# The closed-loop identification proof on the 7-joint iiwa (identify_proof.sh): fj-excite's
# excitation (the trajectory below, --max-effort-Nm 45; the script writes it again) run on the
# firmware path with CiA 402 drives (2^17-count motor encoders behind 100:1 gears), 2^17-count
# link encoders, 500 us of bus latency and 1 % of the frames lost, by passivity_based with a
# model 30 % off (K, J and every link's ten parameters, alternately +30 % and -30 % by joint).
# The plant (the truth) is iiwa14-move's arm with motor Coulomb and viscous friction and link
# viscous friction.
# The gains are iiwa14-four-buses' (a quarter of iiwa14-move's: 20 rad/s is unstable with a
# period of feedback delay, see that file).
name: iiwa14-excite-cia402
description: fj-excite's excitation of the iiwa through CiA 402 drives, 500 us latency, 1 % loss, model 30 % off
duration_s: 20             # two periods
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
  motor_coulomb_Nm: [1.0, 1.5, 0.5, 1.0, 0.2, 0.1, 0.05]
  motor_viscous_Nms_per_rad: [1.0, 1.0, 0.5, 0.5, 0.2, 0.1, 0.1]
  # Link-side bearing damping. Without it, 500 us of latency on top of CiA 402's one period of
  # feedback age destabilises the light distal links (joint 7's link mode is about 1000 rad/s):
  # the loop stops on stale feedback after 6.4 s with the exact model and 7.8 s with the 30 %
  # error (measured; 250 us of latency: 7.6 s; no latency: runs). fj-identify estimates it
  # (--link-friction).
  link_viscous_Nms_per_rad: [0.2, 0.2, 0.1, 0.1, 0.05, 0.05, 0.05]
trajectory:
  type: fourier
  period_s: 10
  q0_rad: [0, 0, 0, 0, 0, 0, 0]
  a:
    - [-0.2067656589, 0.06460762935, 0.2581691138, -0.0583433583, -0.057667726]
    - [-0.3063480322, 0.2148621559, 0.1498181228, 0.04923972605, -0.1075719725]
    - [-0.2199943181, 0.3601322672, -0.1164301181, -0.04667023194, 0.02296240092]
    - [-0.09484652247, -0.06921866817, 0.3138224927, -0.143472368, -0.00628493402]
    - [-0.1420035776, 0.1197735676, -0.01338710651, 0.1230038497, -0.08738673315]
    - [0.008229655262, -0.02676830062, 0.07876743046, -0.09951736673, 0.03928858163]
    - [-0.03159140201, 0.03669345892, -0.03276087386, 0.05686722141, -0.02920840446]
  b:
    - [0.1467042578, -0.2361272531, -0.2915292842, 0.2281141422, 0.05753630642]
    - [0.03726368481, -0.0604834922, -0.0163099788, -0.07656231723, 0.08777650097]
    - [-0.08307821981, 0.1463440049, 0.141213147, -0.1314984712, -0.02145106921]
    - [0.05715215444, -0.0511409131, -0.1199481284, -0.08664389659, 0.1503099287]
    - [-0.01599119639, 0.02683048534, 0.09254894659, -0.1740114508, 0.07614583786]
    - [-0.05666008002, 0.06572601091, 0.08712800027, 0.09112717232, -0.1401369264]
    - [-0.04870203173, 0.1352499383, -0.05716834263, 0.02383210504, -0.02912424744]
path: firmware
hardware:
  drive_protocol: cia402
  cia402_counts_per_rev: 131072    # 17-bit motor encoder
  cia402_rated_torque_mNm: 500     # motor side: the loop's 50 N m at the joint, 0.05 N m per thousandth
  gear_ratio: [100, 100, 100, 100, 100, 100, 100]
  link_encoder_counts_per_rev: [131072, 131072, 131072, 131072, 131072, 131072, 131072]
  bus_bitrate_bps: 0
  bus_latency_us: 500
  bus_drop_probability: 0.01
initial_state:              # at rest at the excitation's q0, springs holding gravity
  ql_rad: [0, 0, 0, 0, 0, 0, 0]
  dql_rad_s: [0, 0, 0, 0, 0, 0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0, 0, 0, 0, 0, 0]
controller:
  type: passivity_based
  Lambda_per_s: [5, 5, 5, 5, 5, 5, 5]
  Kv_link_Nms_per_rad: [8.64975, 18.74555, 3.92855, 4.2275, 0.0785, 0.0842, 0.005]
  Kv_motor_Nms_per_rad: [3, 3, 1.5, 1.5, 0.5, 0.25, 0.25]
  model_scale:
    K_scale: [1.3, 0.7, 1.3, 0.7, 1.3, 0.7, 1.3]
    J_scale: [0.7, 1.3, 0.7, 1.3, 0.7, 1.3, 0.7]
    theta_scale: [1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3,
                  0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7,
                  1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3,
                  0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7,
                  1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3,
                  0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7, 0.7,
                  1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3, 1.3]
