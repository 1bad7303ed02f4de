// Spong's composite control: the fast term -K_f (q_m' - q_l') is what keeps the rigid slow law
// (computed torque with M + J) usable on the elastic arm. Measured on the paper run, same slow
// gains, K_f = 5 vs 0 N m s/rad.
#include <gtest/gtest.h>

#include <cstdio>

#include "fj/control/singular_perturbation_controller.hpp"
#include "standard_runs.hpp"

namespace fj::test {
namespace {

struct DeflectionRate {
  double rms_rad_s = 0;          // rms of |q_m' - q_l'| over the window
  double first_over_0p1_s = -1;  // first time |e_l| > 0.1 rad, -1 if never
};

DeflectionRate deflection_rate(const RunResult<2>& r, double window_s) {
  DeflectionRate d;
  double sum = 0;
  int n = 0;
  for (const auto& t : r.ticks) {
    if (t.t_s < window_s) {
      sum += (t.x.dqm_rad_s - t.x.dql_rad_s).squaredNorm();
      ++n;
    }
    if (d.first_over_0p1_s < 0 && t.e_l_rad.cwiseAbs().maxCoeff() > 0.1) d.first_over_0p1_s = t.t_s;
  }
  d.rms_rad_s = std::sqrt(sum / n);
  return d;
}

RunResult<2> run_with_fast_damping(const StandardRun& run, double k_f) {
  SingularPerturbationGains<double, 2> g;
  g.K_f_Nms_per_rad.setConstant(k_f);
  SingularPerturbationController<Arm2> c(section5_arm(), run.desired, g, 1e-3);
  return run_standard(c, run);
}

// The slow law alone (K_f = 0) has no s^3 term in its joint-wise characteristic polynomial
// (docs/derivation_baselines.md, 2.2), so the deflection mode grows; the fast term damps it.
// Measured over the first 0.25 s (before K_f = 0 leaves the linear range): rms deflection rate
// 0.51 rad/s with K_f = 5 vs 4.16 rad/s with K_f = 0; over the whole 5 s run K_f = 0 diverges
// (|e_l| > 0.1 rad at 0.31 s) while K_f = 5 keeps the deflection rate at 0.12 rad/s rms.
TEST(SingularPerturbation, FastDampingReducesTheDeflectionRateOscillation) {
  const StandardRun run = paper_run();
  const RunResult<2> damped = run_with_fast_damping(run, 5.0);
  const RunResult<2> undamped = run_with_fast_damping(run, 0.0);
  const DeflectionRate d_early = deflection_rate(damped, 0.25);
  const DeflectionRate u_early = deflection_rate(undamped, 0.25);
  const DeflectionRate d_all = deflection_rate(damped, run.duration_s);
  std::printf(
      "deflection rate rms over 0.25 s: K_f = 5 %.4g, K_f = 0 %.4g rad/s; whole run "
      "K_f = 5 %.4g rad/s; K_f = 0 error > 0.1 rad at %.3f s (finite %d)\n",
      d_early.rms_rad_s, u_early.rms_rad_s, d_all.rms_rad_s, u_early.first_over_0p1_s,
      undamped.finite);
  EXPECT_LT(d_early.rms_rad_s, 0.3 * u_early.rms_rad_s);
  EXPECT_LT(d_all.rms_rad_s, 0.5);
  EXPECT_GT(u_early.first_over_0p1_s, 0.0);  // without the fast term the run is lost
  EXPECT_LT(damped.max_error_rad, 0.05);
}

// With exact parameters and the default gains it tracks both standard runs; its residual error is
// the O(1/K) slow-manifold error and the hold. Measured: paper rms 0.0072 rad, max 0.031 rad (the
// initial velocity error), max 0.0031 rad over the last second; move max 0.019 rad, 3e-7 rad at
// the end (1 s after the target stopped).
TEST(SingularPerturbation, TracksThePaperTrajectoryAndTheMove) {
  const StandardRun paper = paper_run(), move = move_run();
  const RunResult<2> rp = run_with_fast_damping(paper, 5.0);
  const RunResult<2> rm = run_with_fast_damping(move, 5.0);
  double late = 0;
  for (const auto& t : rp.ticks)
    if (t.t_s > paper.duration_s - 1.0) late = std::max(late, t.e_l_rad.cwiseAbs().maxCoeff());
  std::printf("paper: rms %.4g max %.4g last-second max %.4g rad; move: max %.4g final %.3g rad\n",
              rp.rms_error_rad, rp.max_error_rad, late, rm.max_error_rad, rm.final_error_rad);
  ASSERT_TRUE(rp.finite && rm.finite);
  EXPECT_LT(late, 0.01);
  EXPECT_LT(rm.max_error_rad, 0.04);
  EXPECT_LT(rm.final_error_rad, 1e-4);
}

}  // namespace
}  // namespace fj::test
