// A lossy bus stops no controller that does not diverge: fj-sweep's trials at
// 5 % frame loss (every frame, both directions), exact parameters, random encoder resolution and
// latency, with the loop's default limits (stale_after_s 10 ms, heartbeat_timeout_s 0.75 s) -
// and the same trials with the former limits in ticks (3 ticks, 250 ticks at 1 kHz), which the
// loss did stop. Measured: none of the 84 trials stopped; with the former limits 34 did (27 by
// a lost heartbeat, fault 300; 7 by stale feedback, fault 200). feedback_linearization and
// rigid_ct are left out: they diverge by themselves
// (docs/comparison.md), and a diverging arm's link speed leaves the wire's range, which also
// ends a run as feedback_stale, loss or not.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>

#include "fj/sim/runner.hpp"
#include "fj/sim/sweep.hpp"

namespace fj::sim {
namespace {

SweepConfig lossy_sweep() {
  SweepConfig cfg;
  cfg.controllers.clear();
  for (const char* c : {"nonadaptive", "adaptive", "motor_pd", "singular_perturbation",
                        "passivity_based", "torque_feedback", "adaptive_passivity"})
    cfg.controllers.emplace_back(c);
  cfg.mismatch_levels = {0.0};
  cfg.drop_probability_choices = {0.05};
  cfg.trials_per_cell = 6;
  cfg.duration_s = 5;
  return cfg;
}

// Failed trials per failure reason, running each trial's scenario through `adjust` first.
template <class Adjust>
std::map<std::string, int> failures(const SweepConfig& cfg, Adjust adjust) {
  std::map<std::string, int> out;
  for (const Trial& t : make_trials(cfg)) {
    Scenario s = trial_scenario(cfg, t);
    adjust(s);
    const RunResult r = simulate(s);
    const auto& fw = r.summary.at("firmware");
    const std::string state = fw.at("final_state").get<std::string>();
    if (state != "Run") ++out[state + " " + std::to_string(fw.at("latched_fault").get<int>())];
  }
  return out;
}

TEST(LossyBus, FivePercentFrameLossStopsNoControllerWithTheDefaultLimits) {
  const SweepConfig cfg = lossy_sweep();
  ASSERT_EQ(make_trials(cfg).size(), 84u);
  const auto now = failures(cfg, [](Scenario&) {});
  const auto before = failures(cfg, [](Scenario& s) {
    s.hardware.stale_after_s = 3 * s.period_s;
    s.hardware.heartbeat_timeout_s = 250 * s.period_s;
  });
  int n_before = 0;
  for (const auto& [why, n] : before) {
    std::printf("former limits: %d trials stopped (%s)\n", n, why.c_str());
    n_before += n;
  }
  for (const auto& [why, n] : now) std::printf("default limits: %d trials stopped (%s)\n", n, why.c_str());
  EXPECT_TRUE(now.empty());
  EXPECT_GE(n_before, 10);  // the same trials with the former limits: the loss did stop them
}

}  // namespace
}  // namespace fj::sim
