// Scenarios of every controller: the baselines' gains in the controller
// section (strict keys, core defaults), the --controller override, controller.model_scale, and
// the trace/summary conventions of the baselines (NaN columns, null k fields).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "fj/sim/builders.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/sweep.hpp"

namespace fj::sim {
namespace {

std::string file(const std::string& name) { return resolve_scenario_path(name); }

std::string text_of(const std::string& name) {
  std::ifstream in(file(name));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return s.replace(pos, from.size(), to);
}

std::string error_of(const std::string& text, const std::string& override_type = {}) {
  try {
    parse_scenario(text, "t.yaml", override_type);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerScenario, EveryControllerHasAPaperAndAPointToPointScenario) {
  for (const auto& c : controller_types())
    for (const char* t : {"paper", "p2p"}) {
      const Scenario s = load_scenario(file(c + "-" + t));
      EXPECT_EQ(s.controller.type, c);
      EXPECT_EQ(s.trajectory.type, std::string(t) == "paper" ? "sinusoid" : "rest_to_rest");
      EXPECT_EQ(s.path, "firmware");
    }
}

TEST(ControllerScenario, OverrideToABaselineTakesTheGainsStructsDefaults) {
  const Scenario fl = load_scenario(file("paper-case1"), "feedback_linearization");
  const FeedbackLinearizationGains<double, 2> d;
  const auto g = build_feedback_linearization_gains<double, 2>(fl.controller);
  EXPECT_EQ(g.k0_per_s4, d.k0_per_s4);
  EXPECT_EQ(g.k3_per_s, d.k3_per_s);
  const Scenario pb = load_scenario(file("paper-case1"), "passivity_based");
  const auto gb = build_passivity_based_gains<double, 2>(pb.controller);
  const PassivityBasedGains<double, 2> db;
  EXPECT_EQ(gb.Lambda_per_s, db.Lambda_per_s);
  EXPECT_EQ(gb.Kv_link_Nms_per_rad, db.Kv_link_Nms_per_rad);
  EXPECT_EQ(gb.Kv_motor_Nms_per_rad, db.Kv_motor_Nms_per_rad);
  const Scenario tf = load_scenario(file("paper-case1"), "torque_feedback");
  const auto gt = build_torque_feedback_gains<double, 2>(tf.controller);
  const TorqueFeedbackGains<double, 2> dt;
  EXPECT_EQ(gt.inertia_ratio, dt.inertia_ratio);
  EXPECT_EQ(gt.Kp_Nm_per_rad, dt.Kp_Nm_per_rad);
  EXPECT_EQ(gt.Kd_Nms_per_rad, dt.Kd_Nms_per_rad);
  EXPECT_EQ(gt.offset_gain_per_s, dt.offset_gain_per_s);
  EXPECT_EQ(gt.link_damping_s, dt.link_damping_s);
  const Scenario pd = load_scenario(file("paper-case1"), "motor_pd");
  const auto gp = build_motor_pd_gains<double, 2>(pd.controller);
  EXPECT_EQ(gp.Kp, (MotorPdGains<double, 2>{}.Kp));
  EXPECT_EQ(gp.Kd, (MotorPdGains<double, 2>{}.Kd));
  const Scenario sp = load_scenario(file("paper-case2"), "singular_perturbation");
  const auto gs = build_singular_perturbation_gains<double, 2>(sp.controller);
  EXPECT_EQ(gs.K_f_Nms_per_rad, (SingularPerturbationGains<double, 2>{}.K_f_Nms_per_rad));
  EXPECT_EQ(gs.Kp, (SingularPerturbationGains<double, 2>{}.Kp));
  // The resolved scenario carries only the new type's keys.
  const auto js = to_json(fl);
  EXPECT_FALSE(js.at("controller").contains("Lambda_l"));
  EXPECT_TRUE(js.at("controller").contains("k2_per_s2"));
}

TEST(ControllerScenario, GainsInTheFileAreReadAndKpIsNotCarriedAcrossUnits) {
  const std::string t = replace(text_of("rigid_ct-paper"), "Kp: [100, 100]", "Kp: [64, 81]");
  const Scenario ct = parse_scenario(t, "t.yaml");
  EXPECT_EQ(ct.controller.Kp[0][0], 64.0);
  EXPECT_EQ(ct.controller.Kp[1][1], 81.0);
  EXPECT_EQ(parse_scenario(t, "t.yaml", "singular_perturbation").controller.Kp[1][1], 81.0);
  // motor_pd's Kp is in N m/rad, the computed-torque laws' in 1/s^2: not read across.
  EXPECT_EQ(parse_scenario(t, "t.yaml", "motor_pd").controller.Kp[1][1], 50.0);
}

TEST(ControllerScenario, KeysAreStrict) {
  EXPECT_NE(error_of(replace(text_of("rigid_ct-paper"), "  Kd: [20, 20]", "  Kq: [20, 20]"))
                .find("controller.Kq: unknown key"),
            std::string::npos);
  // A key of another baseline is not allowed either.
  EXPECT_NE(error_of(replace(text_of("rigid_ct-paper"), "  Kd: [20, 20]", "  K_f_Nms_per_rad: 5"))
                .find("controller.K_f_Nms_per_rad: unknown key"),
            std::string::npos);
  EXPECT_NE(error_of(text_of("rigid_ct-paper"), "nonadaptive").find("controller.Lambda_l: missing"),
            std::string::npos);
  EXPECT_NE(error_of(text_of("paper-case1"), "pid").find("controller.type: unknown controller 'pid'"),
            std::string::npos);
  EXPECT_NE(error_of(replace(text_of("feedback_linearization-p2p"), "k3_per_s: [40, 40]", "k3_per_s: [40]"))
                .find("controller.k3_per_s: expected 2 numbers"),
            std::string::npos);
  const std::string scaled = replace(text_of("paper-case2"), "  r: 150", "  r: 150\n  model_scale: {K_scale: [1, 1]}");
  EXPECT_NE(error_of(scaled).find("controller.model_scale: unknown key"), std::string::npos);
  const std::string bad = replace(text_of("motor_pd-p2p"), "  Kd: [5, 5]",
                                  "  Kd: [5, 5]\n  model_scale: {J_scale: [1, -1]}");
  EXPECT_NE(error_of(bad).find("controller.model_scale: factors must be > 0"), std::string::npos);
}

TEST(ControllerScenario, ResolvedScenariosRoundTrip) {
  for (const auto& c : controller_types())
    for (const char* t : {"paper", "p2p"}) {
      Scenario s = load_scenario(file(c + "-" + t));
      if (c != "adaptive") s.controller.theta_scale = {1.1, 0.9, 1, 1, 1.2}, s.controller.J_scale = {1, 0.8},
                           s.controller.K_scale = {1.3, 1};
      const auto js = to_json(s);
      EXPECT_EQ(to_json(parse_scenario(js.dump(), "rt.json")), js) << c << "-" << t;
    }
}

TEST(ControllerScenario, ModelScaleScalesOnlyTheControllersModel) {
  Scenario s = load_scenario(file("feedback_linearization-p2p"));
  const auto truth = build_model<TwoLinkPlanarArm<double>>(s.model);
  s.controller.theta_scale = {1.1, 0.9, 1.0, 1.0, 1.2};
  s.controller.J_scale = {1.0, 0.8};
  s.controller.K_scale = {1.3, 1.0};
  const auto m = build_controller_model(truth, s.controller);
  EXPECT_DOUBLE_EQ(m.theta(0), 1.1 * truth.theta(0));
  EXPECT_DOUBLE_EQ(m.theta(4), 1.2 * truth.theta(4));
  EXPECT_DOUBLE_EQ(m.motor_inertia_kgm2(1), 0.8 * truth.motor_inertia_kgm2(1));
  EXPECT_DOUBLE_EQ(m.stiffness_Nm_per_rad(0), 1.3 * truth.stiffness_Nm_per_rad(0));
  // The same run with and without the mismatch: the plant is unchanged (same start), the
  // tracking is worse. Measured on the direct path over 2 s: exact max |e| 6.5e-3 rad.
  s.path = "direct";
  s.duration_s = 2;
  Scenario exact = s;
  exact.controller.theta_scale.clear();
  const RunResult a = simulate(exact), b = simulate(s);
  ASSERT_FALSE(a.summary.at("diverged").get<bool>());
  const double ea = a.summary.at("max_abs_error_rad")[1].get<double>();
  const double eb = b.summary.at("max_abs_error_rad")[1].get<double>();
  EXPECT_LT(ea, 0.012);
  EXPECT_GT(eb, 2 * ea);
  EXPECT_EQ(a.trace.at(0, a.trace.column("ql_1")), b.trace.at(0, b.trace.column("ql_1")));
}

TEST(ControllerScenario, BaselineTracesHaveNanWhereAColumnHasNoMeaning) {
  for (const char* c : {"rigid_ct", "motor_pd", "singular_perturbation", "feedback_linearization"}) {
    Scenario s = load_scenario(file(std::string(c) + "-p2p"));
    s.duration_s = 0.05;
    const RunResult r = simulate(s);
    for (const char* col : {"sl_1", "sm_2", "k", "tau_l", "V", "Vdot_claimed"})
      EXPECT_TRUE(std::isnan(r.trace.at(10, r.trace.column(col)))) << c << " " << col;
    for (const char* col : {"tau_1", "el_2", "qld_1"})
      EXPECT_TRUE(std::isfinite(r.trace.at(10, r.trace.column(col)))) << c << " " << col;
    EXPECT_EQ(std::isfinite(r.trace.at(10, r.trace.column("qmd_1"))), std::string(c) == "motor_pd") << c;
    for (const char* key : {"min_abs_k", "k_final", "k_zero_events", "k_energy_deficit"})
      EXPECT_TRUE(r.summary.at(key).is_null()) << c << " " << key;
    EXPECT_EQ(r.summary.at("controller"), c);
  }
}

// passivity_based traces its own s_l, s_m, V and V' (V never rising on the exact model at 1 kHz
// over these 50 ticks); torque_feedback has a motor reference but no tracking V.
TEST(ControllerScenario, PassivityAndTorqueFeedbackTraceWhatTheyHave) {
  for (const char* c : {"passivity_based", "torque_feedback"}) {
    Scenario s = load_scenario(file(std::string(c) + "-paper"));
    s.duration_s = 0.05;
    const RunResult r = simulate(s);
    const bool pbc = std::string(c) == "passivity_based";
    for (const char* col : {"sl_1", "sm_2", "V", "Vdot_claimed"})
      EXPECT_EQ(std::isfinite(r.trace.at(10, r.trace.column(col))), pbc) << c << " " << col;
    for (const char* col : {"k", "tau_l"}) EXPECT_TRUE(std::isnan(r.trace.at(10, r.trace.column(col)))) << c;
    EXPECT_TRUE(std::isfinite(r.trace.at(10, r.trace.column("qmd_1")))) << c;
    if (pbc) {
      const std::size_t cv = r.trace.column("V");
      for (std::size_t i = 1; i < r.trace.rows(); ++i) EXPECT_LE(r.trace.at(i, cv), r.trace.at(i - 1, cv)) << i;
      EXPECT_LT(r.trace.at(10, r.trace.column("Vdot_claimed")), 0.0);
    }
    EXPECT_TRUE(r.summary.at("min_abs_k").is_null()) << c;
  }
}

TEST(Sweep, TrialsDependOnSeedAndIndexOnly) {
  SweepConfig cfg;
  cfg.controllers = {"singular_perturbation", "motor_pd"};
  cfg.trajectories = {"p2p"};
  cfg.mismatch_levels = {0.3};
  cfg.trials_per_cell = 3;
  cfg.duration_s = 0.2;
  const auto trials = make_trials(cfg);
  ASSERT_EQ(trials.size(), 6u);
  for (const auto& t : trials)
    for (const auto* v : {&t.theta_scale, &t.J_scale, &t.K_scale})
      for (double f : *v) {
        EXPECT_GE(f, 0.7);
        EXPECT_LE(f, 1.3);
      }
  EXPECT_NE(trials[0].theta_scale, trials[1].theta_scale);
  // The same trial run twice gives the same row; its scenario carries the trial's draws.
  EXPECT_EQ(run_trial(cfg, trials[4]).dump(), run_trial(cfg, trials[4]).dump());
  const Scenario sc = trial_scenario(cfg, trials[4]);
  EXPECT_EQ(sc.controller.K_scale, trials[4].K_scale);
  EXPECT_EQ(sc.hardware.bus_latency_us, trials[4].bus_latency_us);
  EXPECT_EQ(sc.hardware.link_encoder_counts_per_rev[1], trials[4].link_encoder_counts_per_rev);
  // Level 0: exact model.
  cfg.mismatch_levels = {0.0};
  for (const auto& t : make_trials(cfg)) EXPECT_EQ(t.K_scale, (std::vector<double>{1.0, 1.0}));
}

}  // namespace
}  // namespace fj::sim
