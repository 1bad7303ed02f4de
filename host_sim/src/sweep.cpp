// fj-sweep's trials: generation from (seed, index), one trial's run and its row, and the merge.
#include "fj/sim/sweep.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "fj/sim/runner.hpp"

namespace fj::sim {
namespace {

// SplitMix64 (Steele, Lea, Flood 2014): a counter-based generator, so that a trial's numbers
// depend on its (seed, index) only and not on which trials ran before it in this process.
class TrialRandom {
 public:
  explicit TrialRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  double uniform01() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }  // [0, 1)
  double pick(const std::vector<double>& choices) {
    return choices.at(static_cast<std::size_t>(next() % choices.size()));
  }

 private:
  std::uint64_t state_;
};

std::uint64_t trial_seed(std::uint64_t base, std::size_t index) {
  TrialRandom a(base);
  TrialRandom b(a.next() ^ static_cast<std::uint64_t>(index));
  return b.next();
}

std::string scenario_name(const std::string& controller, const std::string& trajectory) {
  return controller + "-" + trajectory;
}

// Link error and torque metrics of a trace (columns t, el_*, tau_*).
struct TrialMetrics {
  double rms_error_rad = 0, max_abs_error_rad = 0, max_abs_error_all_rad = 0;
  double max_abs_torque_Nm = 0, max_abs_torque_rate_Nm_per_s = 0;
};

TrialMetrics trial_metrics(const TraceTable& tr, int dof, double period_s, double settle_s) {
  TrialMetrics m;
  const std::size_t c_el = tr.column("el_1"), c_tau = tr.column("tau_1");
  const auto n = static_cast<std::size_t>(dof);
  double sum_sq = 0;
  std::size_t count = 0;
  for (std::size_t r = 0; r < tr.rows(); ++r) {
    const bool settled = tr.at(r, 0) >= settle_s - 0.5 * period_s;
    for (std::size_t j = 0; j < n; ++j) {
      const double e = std::fabs(tr.at(r, c_el + j));
      const double tau = tr.at(r, c_tau + j);
      m.max_abs_error_all_rad = std::max(m.max_abs_error_all_rad, e);
      m.max_abs_torque_Nm = std::max(m.max_abs_torque_Nm, std::fabs(tau));
      if (r > 0)
        m.max_abs_torque_rate_Nm_per_s = std::max(
            m.max_abs_torque_rate_Nm_per_s, std::fabs(tau - tr.at(r - 1, c_tau + j)) / period_s);
      if (!settled) continue;
      sum_sq += e * e;
      ++count;
      m.max_abs_error_rad = std::max(m.max_abs_error_rad, e);
    }
  }
  // No row after settle_s (a run shorter than settle_s, or one that diverged before it): NaN,
  // written as null.
  const double none = std::numeric_limits<double>::quiet_NaN();
  m.rms_error_rad = count ? std::sqrt(sum_sq / static_cast<double>(count)) : none;
  if (!count) m.max_abs_error_rad = none;
  return m;
}

// The largest |r_j| per joint over the rows where every true external torque is zero (all rows
// when the trace has no tau_ext columns); the monitor's columns r_1..N.
std::vector<double> free_space_residual_Nm(const TraceTable& tr, int dof) {
  const auto n = static_cast<std::size_t>(dof);
  const std::size_t c_r = tr.column("r_1");
  const bool ext = std::find(tr.columns.begin(), tr.columns.end(), "tau_ext_1") != tr.columns.end();
  const std::size_t c_ext = ext ? tr.column("tau_ext_1") : 0;
  std::vector<double> out(n, 0.0);
  for (std::size_t r = 0; r < tr.rows(); ++r) {
    bool free = true;
    for (std::size_t j = 0; ext && j < n; ++j) free = free && tr.at(r, c_ext + j) == 0.0;
    if (!free) continue;
    for (std::size_t j = 0; j < n; ++j) out[j] = std::max(out[j], std::fabs(tr.at(r, c_r + j)));
  }
  return out;
}

// The per-joint list of an option: one value for every joint, or one per joint.
std::vector<double> per_joint(const std::vector<double>& v, std::size_t dof, const std::string& what,
                              const std::string& scenario) {
  if (v.size() == 1) return std::vector<double>(dof, v.front());
  if (v.size() == dof) return v;
  throw std::invalid_argument(scenario + ": " + what + ": expected 1 or " + std::to_string(dof) +
                              " values, got " + std::to_string(v.size()));
}

// The sweep's interaction monitor on a trial's scenario (SweepConfig::interaction_on()).
void apply_interaction(const SweepConfig& cfg, Scenario& sc) {
  const auto dof = static_cast<std::size_t>(sc.model.dof());
  InteractionSpec& it = sc.interaction;
  if (!it.enabled) it = InteractionSpec{};  // reaction none
  it.enabled = true;
  if (!cfg.observer_gain_per_s.empty())
    it.observer_gain_per_s = per_joint(cfg.observer_gain_per_s, dof, "observer gain", sc.name);
  if (!cfg.contact_threshold_Nm.empty())
    it.contact_threshold_Nm = per_joint(cfg.contact_threshold_Nm, dof, "contact threshold", sc.name);
  if (!cfg.collision_threshold_Nm.empty())
    it.collision_threshold_Nm = per_joint(cfg.collision_threshold_Nm, dof, "collision threshold", sc.name);
  if (it.contact_threshold_Nm.size() != dof || it.collision_threshold_Nm.size() != dof)
    throw std::invalid_argument(sc.name + ": the interaction monitor needs contact and collision thresholds "
                                "(the scenario has no interaction block)");
  if (it.observer_gain_per_s.empty()) it.observer_gain_per_s.assign(dof, 50.0);
  for (std::size_t i = 0; i < dof; ++i) {
    const double g = it.observer_gain_per_s[i], c = it.contact_threshold_Nm[i], k = it.collision_threshold_Nm[i];
    if (!(g > 0) || g * sc.period_s > 1)
      throw std::invalid_argument(sc.name + ": observer gain must be > 0 and at most 1 / control.period_s");
    if (!(c > 0) || !(c <= k) || !std::isfinite(k))
      throw std::invalid_argument(sc.name + ": contact threshold must be > 0 and at most the collision threshold, "
                                  "joint by joint");
  }
}

}  // namespace

std::vector<Trial> make_trials(const SweepConfig& cfg) {
  std::vector<Trial> out;
  struct Cell {
    std::string scenario, controller, trajectory;
  };
  std::vector<Cell> cells;
  if (cfg.scenarios.empty()) {
    for (const auto& c : cfg.controllers)
      for (const auto& tj : cfg.trajectories) cells.push_back({"", c, tj});
  } else {
    for (const auto& name : cfg.scenarios) {
      const Scenario base = load_scenario(resolve_scenario_path(name));
      cells.push_back({name, base.controller.type, base.name});
    }
  }
  for (const Cell& cell : cells) {
      const std::string& c = cell.controller;
      const std::string& tj = cell.trajectory;
      Scenario base = load_scenario(
          resolve_scenario_path(cell.scenario.empty() ? scenario_name(c, tj) : cell.scenario));
      if (cfg.interaction_on()) apply_interaction(cfg, base);  // refuses bad options before any trial
      const auto dof = static_cast<std::size_t>(base.model.dof());
      const auto params = static_cast<std::size_t>(base.model.param_count());  // theta's length
      for (double level : cfg.mismatch_levels)
        for (double friction : cfg.motor_coulomb_Nm_levels)
        for (int rep = 0; rep < cfg.trials_per_cell; ++rep) {
          Trial t;
          t.index = out.size();
          t.controller = c;
          t.trajectory = tj;
          t.scenario = cell.scenario;
          t.mismatch_level = level;
          t.seed = trial_seed(cfg.seed, t.index);
          TrialRandom rng(t.seed);
          auto factors = [&](std::size_t count) {
            std::vector<double> f(count);
            for (auto& v : f) v = 1.0 + level * (2.0 * rng.uniform01() - 1.0);
            return f;
          };
          t.theta_scale = factors(params);
          t.J_scale = factors(dof);
          t.K_scale = factors(dof);
          t.link_encoder_counts_per_rev = rng.pick(cfg.counts_per_rev_choices);
          t.bus_latency_us = rng.pick(cfg.latency_us_choices);
          t.bus_drop_probability = rng.pick(cfg.drop_probability_choices);
          t.motor_coulomb_Nm = friction;
          // Drawn last, and only when used, so that the draws above stay a friction-free sweep's.
          if (friction > 0 && cfg.friction_compensation && c != "nonadaptive" && c != "adaptive")
            t.friction_compensation_scale = factors(1).front();
          out.push_back(std::move(t));
        }
    }
  return out;
}

Scenario trial_scenario(const SweepConfig& cfg, const Trial& t) {
  Scenario sc = load_scenario(
      resolve_scenario_path(t.scenario.empty() ? scenario_name(t.controller, t.trajectory) : t.scenario));
  sc.name += "-trial-" + std::to_string(t.index);
  sc.duration_s = cfg.duration_s;
  sc.path = "firmware";  // latency, loss and quantisation live on the simulated hardware
  if (t.controller != "adaptive") {  // the adaptive law has no model: its estimates are as given
    sc.controller.theta_scale = t.theta_scale;
    sc.controller.J_scale = t.J_scale;
    sc.controller.K_scale = t.K_scale;
  }
  auto& hw = sc.hardware;
  hw.link_encoder_counts_per_rev.assign(static_cast<std::size_t>(sc.model.dof()),
                                        t.link_encoder_counts_per_rev);
  hw.bus_latency_us = t.bus_latency_us;
  hw.bus_drop_probability = t.bus_drop_probability;
  hw.seed = static_cast<double>(t.seed >> 33);  // an integer below 2^31, exact in a double
  const auto dof = static_cast<std::size_t>(sc.model.dof());
  if (t.motor_coulomb_Nm > 0) sc.plant.motor_coulomb_Nm.assign(dof, t.motor_coulomb_Nm);
  if (t.friction_compensation_scale > 0) {
    sc.controller.friction_compensation.enabled = true;
    sc.controller.friction_compensation.motor_coulomb_Nm.assign(dof, t.motor_coulomb_Nm * t.friction_compensation_scale);
  }
  if (cfg.interaction_on()) apply_interaction(cfg, sc);
  return sc;
}

nlohmann::json run_trial(const SweepConfig& cfg, const Trial& t) {
  nlohmann::json row = {
      {"sweep_seed", cfg.seed},
      {"trial", t.index},
      {"controller", t.controller},
      {"trajectory", t.trajectory},
      {"mismatch_level", t.mismatch_level},
      {"theta_scale", t.theta_scale},
      {"J_scale", t.J_scale},
      {"K_scale", t.K_scale},
      {"link_encoder_counts_per_rev", t.link_encoder_counts_per_rev},
      {"bus_latency_us", t.bus_latency_us},
      {"bus_drop_probability", t.bus_drop_probability},
      {"motor_coulomb_Nm", t.motor_coulomb_Nm},
      {"friction_compensation_scale", t.friction_compensation_scale},
      {"duration_s", cfg.duration_s},
      {"settle_s", cfg.settle_s},
  };
  if (!t.scenario.empty()) row["scenario"] = t.scenario;
  const Scenario sc = trial_scenario(cfg, t);
  const bool monitor = cfg.interaction_on();
  if (monitor) {
    row["observer_gain_per_s"] = sc.interaction.observer_gain_per_s;
    row["contact_threshold_Nm"] = sc.interaction.contact_threshold_Nm;
    row["collision_threshold_Nm"] = sc.interaction.collision_threshold_Nm;
  }
  try {
    const RunResult r = simulate(sc);
    const TrialMetrics m = trial_metrics(r.trace, sc.model.dof(), sc.period_s, cfg.settle_s);
    const bool diverged = r.summary.at("diverged").get<bool>();
    const bool large_error = !(m.max_abs_error_rad <= cfg.fail_error_rad);
    // Why a trial failed: the firmware's latched fault when the loop stopped (300: a drive's
    // heartbeat lost, 200: feedback stale), else the runner's divergence, or a large error.
    std::string failure;
    if (diverged) {
      const auto fw = r.summary.find("firmware");
      const int fault = fw != r.summary.end() ? fw->at("latched_fault").get<int>() : 0;
      failure = fault == 300 ? "heartbeat_lost" : fault == 200 ? "feedback_stale"
                : fault != 0  ? "fault_" + std::to_string(fault)
                              : "diverged";
    } else if (large_error) {
      failure = "large_error";
    }
    row.update({{"simulated_s", r.summary.at("simulated_s")},
                {"rms_error_rad", m.rms_error_rad},
                {"max_abs_error_rad", m.max_abs_error_rad},
                {"max_abs_error_all_rad", m.max_abs_error_all_rad},
                {"max_abs_torque_Nm", m.max_abs_torque_Nm},
                {"max_abs_torque_rate_Nm_per_s", m.max_abs_torque_rate_Nm_per_s},
                {"diverged", diverged},
                {"failed", diverged || large_error},
                {"failure", failure},
                {"reason", r.summary.at("diverged_reason")}});
    if (monitor) {
      const auto& in = r.summary.at("interaction");
      row.update({{"contact_events", in.at("contact_events")},
                  {"collision_events", in.at("collision_events")},
                  {"max_abs_residual_Nm", free_space_residual_Nm(r.trace, sc.model.dof())}});
    }
  } catch (const ScenarioError& e) {  // e.g. the scaled model breaks Tomei's condition
    row.update({{"simulated_s", 0.0}, {"rms_error_rad", nullptr}, {"max_abs_error_rad", nullptr},
                {"max_abs_error_all_rad", nullptr}, {"max_abs_torque_Nm", nullptr},
                {"max_abs_torque_rate_Nm_per_s", nullptr}, {"diverged", false}, {"failed", true}, {"failure", "rejected"},
                {"reason", std::string("rejected: ") + e.what()}});
    if (monitor)
      row.update({{"contact_events", nullptr}, {"collision_events", nullptr}, {"max_abs_residual_Nm", nullptr}});
  }
  return row;
}

std::vector<nlohmann::json> merge_rows(const std::vector<std::string>& files) {
  std::map<std::size_t, nlohmann::json> rows;
  std::optional<std::uint64_t> seed;
  std::optional<std::size_t> total;
  for (const auto& f : files) {
    std::ifstream in(f);
    if (!in) throw std::runtime_error(f + ": cannot read");
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.empty()) continue;
      nlohmann::json row;
      try {
        row = nlohmann::json::parse(line);
      } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(f + ":" + std::to_string(n) + ": not JSON: " + e.what());
      }
      const auto s = row.at("sweep_seed").get<std::uint64_t>();
      const auto tt = row.at("trials_total").get<std::size_t>();
      if ((seed && *seed != s) || (total && *total != tt))
        throw std::runtime_error(f + ":" + std::to_string(n) + ": row of a different sweep");
      seed = s;
      total = tt;
      const auto idx = row.at("trial").get<std::size_t>();
      if (!rows.emplace(idx, std::move(row)).second)
        throw std::runtime_error(f + ":" + std::to_string(n) + ": trial " + std::to_string(idx) +
                                 " appears twice");
    }
  }
  if (total && rows.size() != *total)
    throw std::runtime_error("merge: " + std::to_string(rows.size()) + " of " +
                             std::to_string(*total) + " trials present");
  std::vector<nlohmann::json> out;
  for (auto& kv : rows) out.push_back(std::move(kv.second));
  return out;
}

}  // namespace fj::sim
