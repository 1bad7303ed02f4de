// Along closed-loop runs with exact parameters, V of Theorem 1 (and of Theorem 2) changes at the
// claimed rate -s_l'K_l s_l - s_m'K_m s_m while |k| stays away from 0. The discrete run differs
// from the continuous-time identity (checked to 1e-5 in tests/unit/lyapunov_identity_test.cpp)
// only by the zero-order hold of the torque over one 1 ms period and the Euler step of k and
// the estimates: an O(T) error per unit time. Measured on paper-case1 over the window |k| > 0.1
// (185 ticks): cumulative relative error 0.36 %, worst 50-tick sub-window 7.4 % (the last one,
// where V' is small and the hold error is not); paper-case2 with exact initial estimates: 0.47 %
// and 6.5 %. The bounds (2 % cumulative, 15 % per sub-window) leave margin for rounding on other
// platforms, while a wrong sign anywhere in the law gives errors of order 100 %.
//
// Also: the measured counterexample to Theorem 1's conclusion (docs/reproduction.md).
#include <gtest/gtest.h>

#include "fj/control/nonadaptive_controller.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/runner.hpp"

namespace fj::sim {
namespace {

// The theorems are about the continuous plant and the law: the direct path (exact measurements).
Scenario scenario(const char* name) {
  Scenario s = load_scenario(resolve_scenario_path(name));
  s.path = "direct";
  return s;
}

struct RateCheck {
  std::size_t window_ticks = 0;
  double cumulative_rel_error = 0;
  double worst_subwindow_rel_error = 0;
};

RateCheck check_rate(const TraceTable& tr, double period_s, double k_threshold) {
  const std::size_t cV = tr.column("V"), cR = tr.column("Vdot_claimed"), cK = tr.column("k");
  RateCheck out;
  std::size_t n = 0;
  while (n < tr.rows() && std::fabs(tr.at(n, cK)) > k_threshold) ++n;
  out.window_ticks = n;
  double dv = 0, pred = 0, sub_dv = 0, sub_pred = 0;
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const double a = tr.at(i + 1, cV) - tr.at(i, cV);
    const double b = 0.5 * period_s * (tr.at(i, cR) + tr.at(i + 1, cR));
    dv += a;
    pred += b;
    sub_dv += a;
    sub_pred += b;
    if ((i + 1) % 50 == 0) {
      out.worst_subwindow_rel_error =
          std::max(out.worst_subwindow_rel_error, std::fabs(sub_dv - sub_pred) / std::fabs(sub_pred));
      sub_dv = sub_pred = 0;
    }
  }
  out.cumulative_rel_error = std::fabs(dv - pred) / std::fabs(pred);
  return out;
}

TEST(Theorem1Run, VDecreasesAtTheClaimedRateWhileKIsAwayFromZero) {
  Scenario s = scenario("paper-case1");
  s.duration_s = 1.0;
  const RunResult r = simulate(s);
  const RateCheck c = check_rate(r.trace, s.period_s, 0.1);
  ASSERT_GE(c.window_ticks, 150u) << "k fell below 0.1 too early to test";
  EXPECT_LT(c.cumulative_rel_error, 0.02);
  EXPECT_LT(c.worst_subwindow_rel_error, 0.15);
  std::printf("Theorem 1: %zu ticks, cumulative %.4f, worst sub-window %.4f\n", c.window_ticks,
              c.cumulative_rel_error, c.worst_subwindow_rel_error);
}

TEST(Theorem2Run, VDecreasesAtTheClaimedRateWhileKIsAwayFromZero) {
  Scenario s = scenario("paper-case2");
  s.duration_s = 1.0;
  // "Exact parameters": the estimates start at the truth (they then adapt; V2 carries their error).
  const auto truth = build_model<TwoLinkPlanarArm<double>>(s.model);
  s.controller.theta_hat0.assign(truth.theta.data(), truth.theta.data() + 5);
  s.controller.J_hat0 = s.model.motor_inertia_kgm2;
  s.controller.K_hat0 = s.model.stiffness_Nm_per_rad;
  const RunResult r = simulate(s);
  const RateCheck c = check_rate(r.trace, s.period_s, 0.1);
  ASSERT_GE(c.window_ticks, 150u) << "k fell below 0.1 too early to test";
  EXPECT_LT(c.cumulative_rel_error, 0.02);
  EXPECT_LT(c.worst_subwindow_rel_error, 0.15);
  std::printf("Theorem 2: %zu ticks, cumulative %.4f, worst sub-window %.4f\n", c.window_ticks,
              c.cumulative_rel_error, c.worst_subwindow_rel_error);
}

// The structural flaw, measured. The link-feedback term of (7) acts along s_m only:
// J s_m' = -K_m s_m - c(t) s_m with c = (1 + k) tau_l / (|s_m|^2 + eps) (the exact identity is in
// tests/unit/lyapunov_identity_test.cpp, LinkFeedbackActsOnlyAlongSm). Start with s_m = 0 (motors
// exactly on q_md) and a 0.1 rad link error: the motors follow the feed-forward q_md and nothing
// damps the link. Theorem 1 predicts e_l -> 0; the run shows a sustained oscillation (measured rms
// e_l1 over the last 5 s: 0.05 rad) and k driven to 0 within 0.5 s, where V' <= 0 no longer holds.
// Run at 10 kHz so that the sampled high-gain term c(t) does not itself destabilise the loop (at
// 1 kHz this initial state diverges at t = 1.5 s - a second, discrete-time failure).
TEST(Theorem1Counterexample, WithSmZeroTheLinkErrorDoesNotConverge) {
  Scenario s = scenario("paper-case1");
  s.period_s = 1e-4;
  s.plant_substeps = 2;
  s.duration_s = 10;
  const auto truth = build_model<TwoLinkPlanarArm<double>>(s.model);
  NonadaptiveController<TwoLinkPlanarArm<double>> probe(
      truth, build_trajectory<double, 2>(s.trajectory), build_tracking_gains<double, 2>(s.controller),
      s.period_s);
  const auto e0 = probe.evaluate({}, 0.0);
  s.initial.qm_rad = std::vector<double>{e0.q_md(0), e0.q_md(1)};
  s.initial.dqm_rad_s = std::vector<double>{e0.dq_md(0), e0.dq_md(1)};
  const RunResult r = simulate(s);
  ASSERT_FALSE(r.summary["diverged"].get<bool>()) << r.summary["diverged_reason"];
  const double rms1 = r.summary["rms_error_rad"][0].get<double>();
  const double max1 = r.summary["max_abs_error_rad"][0].get<double>();
  std::printf("rms e_l1 over last 5 s = %.4f rad (max %.4f), k zero events = %d\n", rms1, max1,
              r.summary["k_zero_events"].get<int>());
  EXPECT_GT(rms1, 0.02);  // initial error 0.1 rad; Theorem 1 claims it tends to 0
  EXPECT_GT(max1, 0.05);
  EXPECT_GT(r.summary["k_zero_events"].get<int>(), 0);
}

}  // namespace
}  // namespace fj::sim
