# paper-case1 with CANopen CiA 402 servo drives instead of ODrives: the firmware is the NMT master
# and SYNC producer; each period it sends RPDO1 (controlword, target torque in per mille of the
# rated torque 0x6076) to every drive and then SYNC; the drives apply it at the SYNC and answer
# with TPDO1 (statusword, torque actual) and TPDO2 (position and velocity actual, encoder counts)
# (docs/drives.md). Against the CANSimple run this adds what CiA 402 costs: the target torque is
# quantised to one per mille of 0.5 N m (0.05 N m at the joint through the 100:1 gear), the motor
# angle to 2^17 counts per motor turn, and the motor feedback is the state sampled at the last
# SYNC, one period old when the loop reads it. The drives boot with factory defaults and the
# firmware configures them by SDO before enabling them (hardware.cia402_boot: sdo, 64 ticks a
# drive; `cia402_boot: none` runs drives that stored the mapping: from Run on the same trace).
# Otherwise paper-case1, whose notes follow.
#
# The paper's Section 5, Case I: nonadaptive law (7)-(8), all parameters known exactly.
#
# The paper gives no physical parameters. We choose a light two-link arm of uniform aluminium
# beams driven through series-elastic joints by geared DC motors:
#  - link 1: 1.0 kg, 0.5 m; link 2: 0.8 kg, 0.4 m (e.g. 40x20x2 mm aluminium box section with an
#    end-effector load lumped into link 2, as the paper says).
#  - motor inertia reflected to the link side: J = N^2 J_rotor. A 1e-5 kg m^2 rotor behind a
#    100:1 gearbox gives 0.1 kg m^2 (joint 1); joint 2's smaller motor gives 0.05 kg m^2.
#  - joint stiffness 100 and 80 N m/rad: a series-elastic spring, deliberately soft (a harmonic
#    drive is 1e3-1e4 N m/rad). With the link inertias here the locked-motor link modes are at
#    about 2-3 Hz, well inside the controller's bandwidth, so elasticity matters. The paper's r =
#    150 ("replacing the stiffness level of the joints") is of the same order.
#  - gravity 9.81 m/s^2 in the plane of motion (vertical arm), no friction (the paper has none).
# Gains: the paper's Lambda_l = 2I, Lambda_m = 3I, eps = 0.5. It leaves K_l, K_m, delta and k(0)
# open: K_l = K_m = 10 I, delta = 1, k(0) = 1 (the smallest k(0) that does not put (1 + k) near 0).
# Initial state: links at rest 0.1 rad off the trajectory's start, motors in static equilibrium
# (spring deflection holds gravity) - a plausible power-on state.
name: paper-case1-cia402
description: Paper Section 5 Case I through CiA 402 servo drives (cyclic synchronous torque)
duration_s: 20
control:
  period_s: 0.001      # 1 kHz loop, the usual rate of a CAN-commanded torque loop
  plant_substeps: 10   # RK4 at 0.1 ms; the fastest plant mode (sqrt(K/J) ~ 40 rad/s) is resolved
model:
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
  type: sinusoid            # q1d = 1 - 0.5 sin t, q2d = 1.2 - 0.4 sin t [rad]
  offset_rad: [1.0, 1.2]
  amplitude_rad: [-0.5, -0.4]
  frequency_rad_s: [1, 1]
controller:
  type: nonadaptive
  Lambda_l: [2, 2]
  Lambda_m: [3, 3]
  K_l: [10, 10]
  K_m: [10, 10]
  epsilon: 0.5
  delta: 1.0
  k0: 1.0
  k_integration: energy
# The run goes through the firmware loop, CANSimple over the simulated bus, simulated drives and
# link encoders (docs/firmware_path.md). The hardware is the ideal rig: an ideal wire, 2^20-count
# link encoders, reported velocities, 100:1 gears; it matches the direct path to 2.3e-6 rad
# (tests/closed_loop/firmware_path_test.cpp). `fj-sim --path direct` runs without it.
path: firmware
hardware:
  drive_protocol: cia402
  cia402_rated_torque_mNm: 500     # motor side: the loop's 50 N m joint limit through the gear
  cia402_counts_per_rev: 131072    # 17-bit motor encoder
  cia402_boot: sdo                 # factory-default drives, configured by SDO at boot (docs/drives.md)
  cia402_boot_bus: paper-case1-cia402.bus.yaml   # host_sim/drives/: the boot tables come from the drives' EDS
  gear_ratio: [100, 100]
  link_encoder_counts_per_rev: [1048576, 1048576]
  bus_bitrate_bps: 0
  bus_latency_us: 0
  # Plausibility of q_m - q_l (fault 202, SafeStop): what the spring can deflect under the
  # loop's 50 N m limit, doubled for the overshoot of a torque step (an undamped spring swings to
  # twice its static deflection), plus the deflection holding gravity: 2 * 50 / K + G_max / K =
  # 1.08 rad (joint 1) and 1.27 rad (joint 2). A quarter-turn encoder glitch (1.57 rad) trips it.
  max_deflection_rad: [1.1, 1.3]
initial_state:
  ql_rad: [1.1, 1.1]
  dql_rad_s: [0, 0]
  qm_rad: static
  dqm_rad_s: [0, 0]
