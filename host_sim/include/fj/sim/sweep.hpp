#pragma once
// fj-sweep's Monte Carlo study: every controller on its shipped scenarios
// (host_sim/scenarios/<controller>-<trajectory>.yaml, firmware path), with the controller's model
// parameters theta, J, K scaled by independent factors drawn uniformly in [1 - level, 1 + level]
// (controller.model_scale; the plant keeps the truth), and the simulated hardware's link-encoder
// resolution, CAN latency and frame-loss probability drawn from fixed choices. Each trial is
// independent: its random numbers come from (base seed, trial index) alone, so any subset of
// trials (a shard) gives the same rows as the full run. A friction axis adds motor Coulomb friction
// to the plant (plant.motor_coulomb_Nm, the same on every joint) and optionally the laws'
// feed-forward (controller.friction_compensation) with its level scaled by one more factor of
// the trial's mismatch range.
// Named scenarios (SweepConfig::scenarios) replace the controller-trajectory grid, and the
// interaction monitor can run in every trial (the scenario's `interaction` block, or K_O and the
// thresholds given here); its rows then carry the events and the largest |r| per joint over the
// rows with no external torque (free space).
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "fj/sim/scenario.hpp"

namespace fj::sim {

struct SweepConfig {
  std::vector<std::string> controllers = controller_types();
  std::vector<std::string> trajectories{"paper", "p2p"};
  std::vector<double> mismatch_levels{0.0, 0.1, 0.3};  // half-widths of the factors' range
  int trials_per_cell = 50;                             // per controller, trajectory and level
  double duration_s = 5;
  std::uint64_t seed = 1;
  std::vector<double> counts_per_rev_choices{4096, 16384, 65536, 1048576};
  std::vector<double> latency_us_choices{0, 100, 250, 500};
  std::vector<double> drop_probability_choices{0, 0.01, 0.05};
  // The friction axis: motor Coulomb friction [N m] per joint; {0}: none (the trials, their
  // indices and draws are then those of a sweep without the axis).
  std::vector<double> motor_coulomb_Nm_levels{0.0};
  bool friction_compensation = false;  // the feed-forward, on the laws that have it
  double settle_s = 1.0;         // rms/max link error over t >= settle_s (skips the start)
  // failed: rejected by the controller's validation or the boot, stopped (diverged, or the
  // firmware loop left Run), or a settled max |e| above this: a gross failure, not a ranking.
  double fail_error_rad = 0.5;
  // Scenarios by name (host_sim/scenarios/NAME.yaml) or path, each a cell of its own, instead of
  // the <controller>-<trajectory> grid (controllers and trajectories are then not used).
  std::vector<std::string> scenarios;
  // The interaction monitor in every trial: on when `interaction` is set or any list below is
  // given. Each list holds one value for every joint or one per joint; an empty list keeps the
  // scenario's (K_O 50 1/s without one; the thresholds are then required). The reaction is the
  // scenario's, or none.
  bool interaction = false;
  std::vector<double> observer_gain_per_s, contact_threshold_Nm, collision_threshold_Nm;
  bool interaction_on() const {
    return interaction || !observer_gain_per_s.empty() || !contact_threshold_Nm.empty() ||
           !collision_threshold_Nm.empty();
  }
};

struct Trial {
  std::size_t index = 0;
  std::string controller, trajectory;
  std::string scenario;  // SweepConfig::scenarios' entry; empty: <controller>-<trajectory>
  double mismatch_level = 0;
  std::uint64_t seed = 0;  // from (config seed, index)
  std::vector<double> theta_scale, J_scale, K_scale;
  double link_encoder_counts_per_rev = 0;
  double bus_latency_us = 0;
  double bus_drop_probability = 0;
  double motor_coulomb_Nm = 0;
  double friction_compensation_scale = 0;  // the feed-forward's level / the truth's; 0: none
};

// All trials of the sweep in index order (controller, trajectory, level, repetition). Needs the
// model's parameter count and dof: taken from each controller's scenario.
std::vector<Trial> make_trials(const SweepConfig& cfg);

// The scenario of a trial: the shipped one with the trial's model_scale, hardware and duration
// (and the sweep's interaction monitor). Throws std::invalid_argument when the monitor's options
// do not fit the scenario (a list of the wrong length, no thresholds, contact above collision,
// K_O T > 1); make_trials checks every cell the same way before any trial runs.
Scenario trial_scenario(const SweepConfig& cfg, const Trial& t);

// Runs one trial; the row of the results table (one JSON object, no timing: rows are
// reproducible bit for bit). With named scenarios the row also has `scenario` (the cell's
// `trajectory` is then the scenario's name and `controller` its law); with the monitor on it
// also has observer_gain_per_s, contact_threshold_Nm, collision_threshold_Nm (per joint),
// contact_events and collision_events (rising edges, summary.json's interaction counters) and
// max_abs_residual_Nm (per joint, over the rows whose true external torque is zero).
nlohmann::json run_trial(const SweepConfig& cfg, const Trial& t);

// Reads JSON-lines shard files and returns their rows sorted by trial index. Throws
// std::runtime_error on a duplicate trial, on rows of different sweeps (seed, trial count), or
// on missing trials.
std::vector<nlohmann::json> merge_rows(const std::vector<std::string>& files);

}  // namespace fj::sim
