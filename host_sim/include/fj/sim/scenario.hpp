#pragma once
// A simulation scenario: model, plant options, trajectory, controller and initial state, as read
// from a YAML file in host_sim/scenarios/ (or from the `params` of a summary.json, which is the
// same schema written as JSON). Host-side only: uses std::vector/std::string and throws
// ScenarioError with a one-line message naming the file and the key.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "fj/protocol/canopen_boot_table.hpp"
#include "fj/sim/external_torques.hpp"
#include "fj/sim/hardware_defaults.hpp"
#include "fj/sim/interaction_spec.hpp"

namespace fj::sim {

struct ScenarioError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Matrix = std::vector<std::vector<double>>;  // row-major, square

struct LinkParams {
  double mass_kg = 0;
  double length_m = 0;
};

struct ModelSpec {
  std::string type;  // "two_link_planar_arm" | "one_link_arm" | "serial_chain"
  std::vector<LinkParams> links;  // the hand-written arms (uniform beams)
  std::string urdf;               // serial_chain: the URDF file, resolved (docs/robots.md)
  int joints = 0;
  double gravity_m_s2 = 9.81;     // serial_chain: along -z of the URDF's root frame
  std::vector<double> motor_inertia_kgm2;
  std::vector<double> stiffness_Nm_per_rad;
  int dof() const { return joints; }
  // theta's length: a serial chain has ten inertial parameters per link.
  int param_count() const {
    return type == "serial_chain" ? 10 * joints : type == "two_link_planar_arm" ? 5 : 2;
  }
};

struct PlantSpec {
  std::vector<double> link_viscous_Nms_per_rad;   // empty: zero
  std::vector<double> motor_viscous_Nms_per_rad;  // empty: zero
  std::vector<double> torque_limit_Nm;            // empty: unlimited
  // Coulomb and Stribeck friction (fj/model/joint_friction.hpp, docs/friction.md), each side;
  // empty: zero. N m, N m, rad/s.
  std::vector<double> motor_coulomb_Nm, motor_stribeck_Nm, motor_stribeck_velocity_rad_s;
  std::vector<double> link_coulomb_Nm, link_stribeck_Nm, link_stribeck_velocity_rad_s;
  double friction_smoothing_velocity_rad_s = 1e-3;  // v_e, JointFriction's default
  bool has_friction() const {
    return !motor_coulomb_Nm.empty() || !motor_stribeck_Nm.empty() || !link_coulomb_Nm.empty() ||
           !link_stribeck_Nm.empty();
  }
};

// controller.friction_compensation: the law's motor-side friction feed-forward
// (ModelBasedLaw::set_friction_compensation, docs/friction.md); present: on. Empty: zero.
struct FrictionCompensationSpec {
  bool enabled = false;
  std::vector<double> motor_coulomb_Nm, motor_stribeck_Nm, motor_stribeck_velocity_rad_s,
      motor_viscous_Nms_per_rad;
  double smoothing_velocity_rad_s = 1e-3;
};

struct TrajectorySpec {
  std::string type;  // "sinusoid" | "rest_to_rest" | "fourier"
  std::vector<double> offset_rad, amplitude_rad, frequency_rad_s, phase_rad;
  std::vector<double> start_rad, goal_rad;
  // fourier (fj/trajectory/fourier_series.hpp): period_s, q0_rad, and per joint the harmonics'
  // velocity amplitudes a and b [rad/s] (N rows of L <= kFourierMaxHarmonics).
  double period_s = 0;
  std::vector<double> q0_rad;
  Matrix fourier_a_rad_s, fourier_b_rad_s;
  double start_s = 0;
  double move_duration_s = 1;
  // trajectory.stream: the trajectory above is not compiled into the controller; a sender
  // samples it every stream_period_s and streams the waypoints (on time) into a
  // StreamedReference, which the controller tracks. 0: compiled in.
  double stream_period_s = 0;
  int stream_lookahead_samples = 6;
};

struct ControllerSpec {
  std::string type;  // one of controller_types()
  Matrix Lambda_l, Lambda_m, K_l, K_m;
  double epsilon = 0.5;
  double delta = 1;
  double k0 = 1;
  std::string k_integration = "energy";  // "energy" | "euler"
  // adaptive only
  double r = 150;
  Matrix Gamma_theta, Gamma_J, Gamma_K;
  std::vector<double> theta_hat0, J_hat0, K_hat0;
  // `theta_hat0: model` (J_hat0, K_hat0 likewise): the estimate starts at the scenario model's
  // own values (a URDF's inertial parameters, the model section's J and K); the vector is empty.
  bool theta_hat0_from_model = false, J_hat0_from_model = false, K_hat0_from_model = false;
  // The baselines (derivation_baselines.md). Missing keys take the core gains structs' defaults
  // (resolved on load): rigid_ct and singular_perturbation Kp [1/s^2], Kd [1/s]; motor_pd Kp
  // [N m/rad], Kd [N m s/rad]; the four k?_per_s? of feedback_linearization.
  Matrix Kp, Kd;
  std::vector<double> K_f_Nms_per_rad;               // singular_perturbation
  double gravity_gradient_bound_Nm_per_rad = 0;      // motor_pd
  std::vector<double> k0_per_s4, k1_per_s3, k2_per_s2, k3_per_s;  // feedback_linearization
  // passivity_based (docs/derivation_passivity.md); per joint, defaults PassivityBasedGains'.
  std::vector<double> Lambda_per_s, Kv_link_Nms_per_rad, Kv_motor_Nms_per_rad;
  // torque_feedback; per joint, defaults TorqueFeedbackGains'.
  std::vector<double> inertia_ratio, Kp_Nm_per_rad, Kd_Nms_per_rad;
  std::vector<double> offset_gain_per_s, link_damping_s;  // its options; default 0 (off)
  // adaptive_passivity (docs/derivation_adaptive_passivity.md); missing keys take
  // AdaptivePassivityGains' defaults; its estimates start at theta_hat0 (above; default 0).
  // adaptation_gain empty: the model's default (adaptive_passivity_default_gamma). theta_min,
  // theta_max empty: no bound (given, both finite, theta_min <= theta_hat0 <= theta_max).
  std::vector<double> lead_corner_rad_s, spring_share, motor_bandwidth_rad_s;
  double cross_position_per_s = 0, cross_lead = 0, estimate_filter_rad_s = 0;
  std::vector<double> adaptation_gain, theta_min, theta_max;
  // Parameter mismatch (controller.model_scale): the controller's model is the truth with
  // theta_i, J_j, K_j multiplied by these factors; the plant keeps the truth. Empty: 1 each.
  // Used by every law that takes a model (nonadaptive and the four baselines); the adaptive law
  // has no model, its estimates start at theta_hat0, J_hat0, K_hat0 as given (or at the truth's
  // values, `model`).
  std::vector<double> theta_scale, J_scale, K_scale;
  FrictionCompensationSpec friction_compensation;
  // torque_feedback's friction observer (docs/derivation_passivity.md, 2.2); per joint, 0: off.
  std::vector<double> friction_observer_rad_s;
  // joint_impedance (docs/interaction.md, Joint impedance in a scenario); per joint. K_q [N m/rad]
  // and D [N m s/rad] default JointImpedanceGains'; inertia_ratio (above) is its rho. The guards
  // (fj/interaction/joint_guard.hpp) on the motor angle: limits [rad] (empty: no walls), wall
  // width [rad], k_w [N m/rad], d_w [N m s/rad], the velocity limit [rad/s] (empty: none), d_v
  // [N m s/rad].
  std::vector<double> stiffness_Nm_per_rad, damping_Nms_per_rad;
  std::vector<double> lower_limit_rad, upper_limit_rad, wall_width_rad, wall_stiffness_Nm_per_rad,
      wall_damping_Nms_per_rad, velocity_limit_rad_s, velocity_damping_Nms_per_rad;
};

// The controller types of `controller.type` and fj-sim --controller.
inline const std::vector<std::string>& controller_types() {
  static const std::vector<std::string> v{"nonadaptive", "adaptive", "rigid_ct", "motor_pd",
                                          "singular_perturbation", "feedback_linearization",
                                          "passivity_based", "torque_feedback",
                                          "adaptive_passivity"};
  return v;
}

// The laws of `controller.type` that are not in controller_types() (the tracking laws that the
// sweeps, the firmware path and the HIL tools run): joint_impedance runs in fj-sim on the direct
// path, in double, on the two-link arm and the serial chains.
inline const std::vector<std::string>& interaction_law_types() {
  static const std::vector<std::string> v{"joint_impedance"};
  return v;
}

struct InitialStateSpec {
  std::vector<double> ql_rad, dql_rad_s, qm_rad, dqm_rad_s;
  bool qm_static = false;  // qm = spring equilibrium with gravity at ql (resolved on load)
};

// The simulated hardware of the firmware path (ignored by the direct path). Defaults are the
// ideal rig: an ideal wire (no bit time, no latency, no loss), a 20-bit link encoder, reported
// velocities - the configuration that must match the direct path.
// Defaults: fj::sim::hardware_defaults (firmware_path_config.hpp), the one place they live.
struct HardwareSpec {
  std::vector<double> gear_ratio;                  // motor rev per joint rev; empty: 100 each
  std::vector<double> link_encoder_counts_per_rev; // empty: 2^20 each
  std::vector<double> link_encoder_noise_counts;   // std dev [counts]; empty: 0
  std::string link_velocity = "reported";          // "reported" | "estimated"
  std::string motor_velocity = "reported";
  double estimator_bandwidth_rad_s = hardware_defaults::kEstimatorBandwidth_rad_s;
  double bus_bitrate_bps = 0;                      // 0: ideal wire; 1e6: serialised classic CAN
  double bus_latency_us = 0;
  double bus_latency_jitter_us = 0;
  double bus_drop_probability = 0;
  double seed = hardware_defaults::kSeed;
  double watchdog_timeout_us = -1;                 // 0: off; < 0: derived (CiA 402: the RPDO timeout)
  std::string drive_protocol = "odrive";           // "odrive" (CANSimple) | "cia402"
  double cia402_rated_torque_mNm = hardware_defaults::kCia402RatedTorque_mNm;  // motor side
  double cia402_counts_per_rev = hardware_defaults::kCia402CountsPerRev;       // motor encoder
  // "none": the drives hold the fixed mapping; "sdo": they boot with factory defaults and the
  // loop configures them by SDO (docs/drives.md, Boot by SDO).
  std::string cia402_boot = "none";
  // With "sdo": a CANopen bus file (docs/drives.md), resolved. The boot tables are its drives',
  // each checked against the drive's EDS as fj-canopen-config checks them (one per joint, node
  // j + 1 for joint j). Empty: the simulated drive's identity and the default table.
  std::string cia402_boot_bus;
  std::vector<protocol::canopen::DefaultBootTable> cia402_boot_tables;
  std::vector<double> loop_torque_limit_Nm;        // empty: 50 each
  double loop_torque_slew_Nm_per_s = hardware_defaults::kLoopTorqueSlew_Nm_per_s;
  double stale_after_s = hardware_defaults::kStaleAfter_s;
  double heartbeat_timeout_s = hardware_defaults::kHeartbeatTimeout_s;
  std::vector<double> max_deflection_rad;          // |q_m - q_l| plausibility; empty: derived
  std::vector<double> max_start_offset_rad;        // reference vs arm at a run start; empty: 0.5
  double start_blend_s = 0;                        // LoopOptions::start_blend_s; 0: off
  // The bus (0 .. kMaxBuses-1) of each joint's drive and link encoder; empty: all on bus 0.
  // Every bus from 0 to the largest index carries a joint. Fault injection acts on the bus of
  // joint 0; a streamed reference's planner sends on planner_bus.
  std::vector<double> bus_of_joint;
  double planner_bus = 0;
  // "classic" | "can_fd": the link encoders send their state as CAN FD frames with bit-rate
  // switch, the data phase at bus_data_bitrate_bps (0: at bus_bitrate_bps).
  std::string link_encoder_frames = "classic";
  double bus_data_bitrate_bps = 0;
  // Transport-delay compensation of the firmware loop (docs/delay.md): "none" | "predict". The
  // feedback ages (whole ticks) and the command delay [us] default (-1) to the protocol's and
  // the wire's (firmware_path_config.hpp derive_delay_options).
  std::string delay_compensation = "none";
  double link_age_ticks = -1;
  double motor_age_ticks = -1;
  double command_delay_us = -1;
  double prediction_substeps = 4;
};

// Faults injected into the simulated hardware (firmware path and fj-plant; ignored by the direct
// path), each at a time counted from the run's start (the tick that entered Run is 0 s) and
// applied on the control period that contains it (tick = round(at_s / period_s)), after that
// tick's commands and before the rig advances. A negative time: not injected.
// Random faults (faults.random): a repeatable list expanded from `seed` by FaultSchedule
// (fault_schedule.hpp) with its own integer generator, so every build and machine injects the
// same fault on the same tick. The gap to the next fault is uniform in whole ticks over
// [min_interval_s, max_interval_s]; each fault's kind is drawn from the enabled kinds:
// loss_burst (the fault bus silent for loss_burst_s), drive_reboot (a random joint's drive),
// garbage_frames (1..max_garbage_frames frames of random id, DLC and payload from the injector;
// the ids are feedback ids the loop decodes, so the frames reach its decoders).
struct RandomFaultSpec {
  std::uint64_t seed = 1;
  double min_interval_s = -1;  // < 0: off
  double max_interval_s = -1;
  double loss_burst_s = 0.05;
  bool loss_burst = false, drive_reboot = false, garbage_frames = false;
  int max_garbage_frames = 4;
  bool any() const { return min_interval_s > 0 && (loss_burst || drive_reboot || garbage_frames); }
};

struct FaultSpec {
  double silence_at_s = -1;   // bus silence: every frame whose transmission starts in the window is lost
  double silence_for_s = 0;
  int reboot_drive = -1;      // joint whose drive reboots (SimDrive::reboot)
  double reboot_at_s = -1;
  int glitch_encoder = -1;    // joint whose link encoder sends wrong positions (SimLinkEncoder::glitch)
  double glitch_at_s = -1;
  int glitch_frames = 1;
  double malformed_at_s = -1; // one Get_Encoder_Estimates of drive 0 with DLC 4 (must be 8)
  // Simulated CiA 402 drives' faults from the start, for the boot by SDO (SimCia402DriveFaults):
  // the drive of the joint (0-based; -1: none) reports another product code in 0x1018 sub 2,
  // never answers SDO, or refuses writes of one object (index, sub) with abort 0x06010002.
  int cia402_wrong_identity = -1;
  int cia402_sdo_silent = -1;
  int cia402_read_only_joint = -1;
  std::uint16_t cia402_read_only_index = 0;
  std::uint8_t cia402_read_only_subindex = 0;
  RandomFaultSpec random;
  bool any() const {
    return silence_at_s >= 0 || reboot_at_s >= 0 || glitch_at_s >= 0 || malformed_at_s >= 0 || random.any();
  }
};

// The operator of a long run (key `operator`; firmware path and fj-controller, through
// OperatorPolicy in operator_policy.hpp): request_resume() once the loop has been in SafeStop
// for resume_after_s, request_recovery() once it has been in Fault for recover_after_s (each
// repeated after as long again while the state lasts). Negative: never. With either set, a run
// goes on through SafeStop and Fault, and every tick from the first entry into Run is a trace row.
struct OperatorSpec {
  double resume_after_s = -1;
  double recover_after_s = -1;
  bool any() const { return resume_after_s >= 0 || recover_after_s >= 0; }
};

struct Scenario {
  std::string name;
  std::string description;
  double duration_s = 20;
  double period_s = 0.001;
  int plant_substeps = 10;
  double divergence_threshold_rad = 10;  // |e_l| beyond this ends the run as diverged
  ModelSpec model;
  PlantSpec plant;
  TrajectorySpec trajectory;
  ControllerSpec controller;
  InitialStateSpec initial;
  // external_torques: link-side joint torque events (external_torques.hpp); empty: none.
  std::vector<ExternalTorqueSpec> external_torques;
  // interaction / joint_walls (interaction_spec.hpp); disabled / empty: none.
  InteractionSpec interaction;
  std::vector<JointWallSpec> joint_walls;
  std::string path = "direct";  // "direct" | "firmware" (fj-sim --path overrides)
  // The controller's (and on the firmware path the loop's) scalar: "double", or "float" as on
  // the Cortex-M4F (fj-sim --scalar); the plant is double either way.
  std::string scalar = "double";
  // Keep every trace_every-th tick in the trace (fj-sim --trace-every; long runs). The
  // per-window tracking metrics (RunResult::windows) count every tick.
  std::size_t trace_every = 1;
  // The length of RunResult::windows' windows (fj-sim --window-s); 0: kTrackingWindow_s.
  double window_s = 0;
  HardwareSpec hardware;
  FaultSpec faults;
  OperatorSpec operator_policy;  // key `operator`
  // fj-sim: write the trace's rows to this file as they are made (bounded memory);
  // RunResult::trace then holds the columns only. Empty: the trace is kept in memory.
  std::string trace_stream_path;
};

// Resolves NAME to host_sim/scenarios/NAME.yaml (directory from $FJ_SCENARIO_DIR, else the
// source tree), or treats the argument as a path if it names a file.
std::string resolve_scenario_path(const std::string& name_or_path);

// Parses and validates. Throws ScenarioError("FILE: key: what is wrong").
// controller_type, if not empty, replaces `controller.type` (fj-sim --controller): the section
// may then hold the keys of both its own type and the new one; the new type's required keys
// must be present (the baselines have none: their gains default).
// robot_override, if not empty (fj-sim --robot FILE.urdf), replaces the model by that serial
// chain; the scenario's per-joint vectors must then name as many joints.
Scenario load_scenario(const std::string& path, const std::string& controller_type = {},
                       const std::string& robot_override = {});
Scenario parse_scenario(const std::string& text, const std::string& origin,
                        const std::string& controller_type = {}, const std::string& robot_override = {});

// The fully resolved scenario in the file schema (matrices in full, qm explicit).
nlohmann::json to_json(const Scenario& s);

}  // namespace fj::sim
