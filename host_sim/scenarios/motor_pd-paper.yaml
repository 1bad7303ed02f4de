# motor-side PD with gravity compensation (Tomei; a regulator) on the paper's sinusoid (Section 5), from paper-case1's initial state.
# Part of the controller comparison (docs/comparison.md; fj-sweep runs every <controller>-paper).
name: motor_pd-paper
description: motor-side PD with gravity compensation (Tomei; a regulator) - the paper's sinusoid (Section 5), from paper-case1's initial state
duration_s: 20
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
  type: sinusoid            # the paper's: q1d = 1 - 0.5 sin t, q2d = 1.2 - 0.4 sin t [rad]
  offset_rad: [1.0, 1.2]
  amplitude_rad: [-0.5, -0.4]
  frequency_rad_s: [1, 1]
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
initial_state:              # paper-case1's: links at rest 0.1 rad off q_ld(0), springs holding gravity
  ql_rad: [1.1, 1.1]
  dql_rad_s: [0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0]
