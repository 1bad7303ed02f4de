# motor-side PD with gravity compensation (Tomei; a regulator) on the C4 point-to-point move, 2 s move then 3 s hold.
# Part of the controller comparison (docs/comparison.md; fj-sweep runs every <controller>-p2p).
name: motor_pd-p2p
description: motor-side PD with gravity compensation (Tomei; a regulator) - the C4 point-to-point move, 2 s move then 3 s hold
duration_s: 5
control:
  period_s: 0.001
  plant_substeps: 10
model:                      # the arm of paper-case1.yaml (see its header for the choices)
  type: two_link_planar_arm
  links:
    - {mass_kg: 1.0, length_m: 0.5}
    - {mass_kg: 0.8, length_m: 0.4}
  gravity_m_s2: 9.81
  motor_inertia_kgm2: [0.1, 0.05]
  stiffness_Nm_per_rad: [100, 80]
plant:
  torque_limit_Nm: null
trajectory:
  type: rest_to_rest        # C4 (degree-9) rest-to-rest move [0.2, 0.3] -> [1.2, 1.0] rad in 2 s
  start_rad: [0.2, 0.3]
  goal_rad: [1.2, 1.0]
  start_s: 0
  move_duration_s: 2
controller:
  type: motor_pd            # Tomei's motor PD + gravity compensation; MotorPdGains defaults
  Kp: [50, 50]              # [N m/rad]
  Kd: [5, 5]                # [N m s/rad]
  gravity_gradient_bound_Nm_per_rad: 0   # 0: the model's own bound
# The firmware path on the ideal rig, as paper-case1 (docs/firmware_path.md); fj-sweep varies
# link_encoder_counts_per_rev, bus_latency_us and bus_drop_probability.
path: firmware
hardware:
  gear_ratio: [100, 100]
  link_encoder_counts_per_rev: [1048576, 1048576]
  bus_bitrate_bps: 0
  bus_latency_us: 0
initial_state:              # at rest on the move's start, springs holding gravity
  ql_rad: [0.2, 0.3]
  dql_rad_s: [0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0]
