// The rigid computed-torque baseline on the elastic arm. On a frictionless elastic joint its
// linearised closed loop J M s^4 + K (J + M) s^2 + K M (Kd s + Kp) has no s^3 term, so its four
// roots sum to zero: a stable slow pair forces an unstable deflection pair, for every Kp, Kd > 0
// (docs/derivation_baselines.md, 2.2). Checked two ways:
//  - on the one-link arm without gravity (an exactly linear plant) the measured growth rate of the
//    run equals the largest real part of the roots;
//  - on the standard two-link runs it diverges where feedback linearisation tracks.
#include <gtest/gtest.h>

#include <cstdio>

#include <Eigen/Eigenvalues>

#include "fj/control/feedback_linearization_controller.hpp"
#include "fj/control/rigid_computed_torque_controller.hpp"
#include "fj/model/one_link_arm.hpp"
#include "standard_runs.hpp"

namespace fj::test {
namespace {

// Largest real part of the roots of J M s^4 + K (J + M) s^2 + K M Kd s + K M Kp.
double predicted_growth_rate(double J, double M, double K, double kp, double kd) {
  Eigen::Matrix4d companion = Eigen::Matrix4d::Zero();  // monic: s^4 + c2 s^2 + c1 s + c0
  const double c2 = K * (J + M) / (J * M), c1 = K * kd / J, c0 = K * kp / J;
  companion(0, 0) = 0.0;
  companion(0, 1) = -c2;
  companion(0, 2) = -c1;
  companion(0, 3) = -c0;
  companion(1, 0) = companion(2, 1) = companion(3, 2) = 1.0;
  const Eigen::EigenSolver<Eigen::Matrix4d> es(companion);
  double sum = 0, worst = -1e9;
  for (int i = 0; i < 4; ++i) {
    sum += es.eigenvalues()(i).real();
    worst = std::max(worst, es.eigenvalues()(i).real());
  }
  EXPECT_NEAR(sum, 0.0, 1e-9);
  return worst;
}

// Growth rate of max|e| between the windows [t1 - 0.5 s, t1] and [t2 - 0.5 s, t2] (each spans
// several periods of the ~40 rad/s deflection mode).
double measured_growth_rate(const RunResult<1>& r, double t1, double t2) {
  double a = 0, b = 0;
  for (const auto& t : r.ticks) {
    if (t.t_s > t1 - 0.5 && t.t_s <= t1) a = std::max(a, std::fabs(t.e_l_rad(0)));
    if (t.t_s > t2 - 0.5 && t.t_s <= t2) b = std::max(b, std::fabs(t.e_l_rad(0)));
  }
  return std::log(b / a) / (t2 - t1);
}

// One link without gravity (M = 0.083 kg m^2, J = 0.1 kg m^2, K = 100 N m/rad), set point 0,
// starting 1 mrad off, run for 12 e-foldings of the predicted rate so that the growing pair
// dominates the decaying one; the rate is fitted over the second half. Measured vs predicted for
// three gain pairs: 9.19 vs 9.12, 4.553 vs 4.558, 2.254 vs 2.275 /s (within 1 %); asserted within
// 3 % (the 1 ms hold shifts the roots by O(T)).
TEST(RigidComputedTorque, IsUnstableOnAFrictionlessElasticJointAtThePredictedRate) {
  OneLinkPhysicalParams<double> p;
  p.gravity_m_s2 = 0;
  const auto arm = OneLinkArm<double>::from_physical(p);
  const sim::Plant<OneLinkArm<double>> plant(arm, {});
  DesiredTrajectory<double, 1> hold;
  hold.sinusoid.amplitude_rad.setZero();
  for (const auto& [kp, kd] :
       {std::pair{400.0, 40.0}, std::pair{100.0, 20.0}, std::pair{25.0, 10.0}}) {
    ComputedTorqueGains<double, 1> g;
    g.Kp(0, 0) = kp;
    g.Kd(0, 0) = kd;
    RigidComputedTorqueController<OneLinkArm<double>> c(arm, hold, g, 1e-3);
    sim::PlantState<double, 1> x;
    x.ql_rad << 1e-3;
    x.qm_rad << 1e-3;
    const double predicted = predicted_growth_rate(arm.motor_inertia_kgm2(0), arm.theta(0),
                                                   arm.stiffness_Nm_per_rad(0), kp, kd);
    const double duration_s = std::round(12.0 / predicted * 1e3) / 1e3;
    const RunResult<1> r = run_closed_loop(c, plant, hold, x, duration_s);
    ASSERT_TRUE(r.finite);
    const double measured = measured_growth_rate(r, 0.5 * duration_s, duration_s);
    std::printf("Kp %5.1f Kd %4.1f: growth rate predicted %.4f /s, measured %.4f /s\n", kp, kd,
                predicted, measured);
    EXPECT_GT(predicted, 0.0);
    EXPECT_NEAR(measured, predicted, 0.03 * predicted);
  }
}

// The same runs as the feedback-linearisation tests, same 10 rad/s bandwidth. Measured: rigid CT
// leaves 0.1 rad at 0.389 s (paper) and 1.272 s (move) and diverges (185 and 818 rad when the run
// is stopped); feedback linearisation: paper rms 0.0217 / max 0.068 rad (the initial velocity
// error), move rms 0.0041 / max 0.0097 rad.
TEST(RigidComputedTorque, DivergesOnTheElasticArmWhereFeedbackLinearizationTracks) {
  const auto arm = section5_arm();
  for (const StandardRun& run : {paper_run(), move_run()}) {
    RigidComputedTorqueController<Arm2> rigid(arm, run.desired, {}, 1e-3);
    FeedbackLinearizationController<Arm2> fl(arm, run.desired, {}, 1e-3);
    const RunResult<2> rr = run_standard(rigid, run);
    const RunResult<2> rf = run_standard(fl, run);
    double lost_at = -1, worst = 0;
    for (const auto& t : rr.ticks) {
      worst = std::max(worst, t.e_l_rad.cwiseAbs().maxCoeff());
      if (lost_at < 0 && worst > 0.1) lost_at = t.t_s;
    }
    std::printf(
        "%s: rigid CT |e_l| > 0.1 rad at %.3f s, max recorded %.3g rad, diverged %d; "
        "feedback linearisation rms %.4g max %.4g rad\n",
        run.name, lost_at, worst, !rr.finite, rf.rms_error_rad, rf.max_error_rad);
    ASSERT_TRUE(rf.finite);
    EXPECT_GT(lost_at, 0.0);
    EXPECT_GT(worst, 10.0 * rf.max_error_rad);
    EXPECT_GT(rr.rms_error_rad, 10.0 * rf.rms_error_rad);
  }
}

}  // namespace
}  // namespace fj::test
