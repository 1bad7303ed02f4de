# Excitation for identification on the 3-joint arm (host_sim/robots/three_joint_arm.urdf): each
# joint follows its own sinusoid, at frequencies with no common low harmonic (1.5, 1.9 and
# 2.7 rad/s), so the link and motor regressors are not collinear over the run (fj-identify,
# docs/identification.md). Peak rates 1.35, 0.95 and 1.35 rad/s, within the URDF's 1.5 rad/s.
# Motor viscous friction in the plant, for fj-identify to find. Model and gains of
# three_joint-move.
name: three_joint-excite
description: passivity-based tracking of one sinusoid per joint on the 3-joint arm, for identification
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
trajectory:
  type: sinusoid
  offset_rad: [0, -0.8, 1.2]
  amplitude_rad: [0.9, 0.5, 0.5]
  frequency_rad_s: [1.5, 1.9, 2.7]
path: direct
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
