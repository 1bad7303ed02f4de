// Tomei's motor PD with gravity compensation: a regulator.
//  - its closed-loop equilibrium for a constant q_ld is q_l = q_ld, q_m = q_m* (exactly);
//  - W = E + (q_m - q_m*)'Kp(q_m - q_m*)/2 - G(q_ld)'q_m (E the plant's mechanical energy) has
//    W' = -q_m'Kd q_m' <= 0 without friction, so W does not increase along a run;
//  - it settles on a set point, and on the moving runs it lags (it is not a tracking law);
//  - Tomei's condition is enforced at construction.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>

#include "fj/control/motor_pd_gravity_controller.hpp"
#include "fj/model/one_link_arm.hpp"
#include "standard_runs.hpp"

namespace fj::test {
namespace {

template <int N>
DesiredTrajectory<double, N> constant_at(const Vec<double, N>& q) {
  DesiredTrajectory<double, N> d;
  d.sinusoid.offset_rad = q;
  d.sinusoid.amplitude_rad.setZero();
  return d;
}

template <class Model>
double worst_equilibrium_residual(const Model& m) {
  constexpr int N = Model::kDof;
  const sim::Plant<Model> plant(m, {});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-3.0, 3.0);
  double worst = 0;
  for (int trial = 0; trial < 100; ++trial) {
    Vec<double, N> qd;
    for (int i = 0; i < N; ++i) qd(i) = pos(rng);
    const MotorPdGravityController<Model> c(m, constant_at<N>(qd), {}, 1e-3);
    EXPECT_TRUE(c.config_status().ok());
    JointMeasurement<double, N> y;
    y.ql_rad = qd;
    y.qm_rad = plant.static_motor_position(qd);
    const auto e = c.evaluate(y, 0.0);
    const sim::PlantState<double, N> x{y.ql_rad, y.dql_rad_s, y.qm_rad, y.dqm_rad_s};
    const auto f = plant.derivative(x, e.tau_Nm);
    worst = std::max({worst, (e.qm_star_rad - y.qm_rad).cwiseAbs().maxCoeff(),
                      f.dql_rad_s.cwiseAbs().maxCoeff(), f.dqm_rad_s.cwiseAbs().maxCoeff()});
  }
  return worst;
}

TEST(MotorPdGravity, TheEquilibriumIsTheDesiredLinkPositionWithTheSpringsHoldingGravity) {
  const double two = worst_equilibrium_residual(section5_arm());
  const double one = worst_equilibrium_residual(OneLinkArm<double>::from_physical({}));
  std::printf("worst equilibrium residual: two-link %.3g, one-link %.3g\n", two, one);
  // Measured 4.4e-13 (two-link) and 2.6e-13 (one-link): rounding of K^-1 G and of the solve.
  EXPECT_LT(two, 1e-10);
  EXPECT_LT(one, 1e-10);
}

// W along a run from rest, 1 rad away from a constant set point.
struct Dissipation {
  double W0 = 0, W_end = 0;
  double worst_tick_increase = 0;  // max over ticks of W(k+1) - W(k)
  double dissipated = 0;           // trapezoid of q_m'Kd q_m' over the run
  double final_error_rad = 0;
  double final_speed_rad_s = 0;
};

Dissipation dissipation_run(double duration_s) {
  const auto arm = section5_arm();
  const sim::Plant<Arm2> plant(arm, {});
  const Vec<double, 2> qd(1.2, 1.0);
  const auto desired = constant_at<2>(qd);
  MotorPdGravityController<Arm2> c(arm, desired, {}, 1e-3);
  const auto r =
      run_closed_loop(c, plant, desired, at_rest_on(plant, Vec<double, 2>(0.2, 0.3)), duration_s);
  const Vec<double, 2> qm_star = plant.static_motor_position(qd);
  const SquareMat<double, 2>& Kp = c.gains().Kp;
  const SquareMat<double, 2>& Kd = c.gains().Kd;
  const Vec<double, 2> g_d = arm.gravity(qd);
  auto W = [&](const sim::PlantState<double, 2>& x) {
    const Vec<double, 2> dm = x.qm_rad - qm_star;
    return plant.energy_J(x) + 0.5 * dm.dot(Kp * dm) - g_d.dot(x.qm_rad);
  };
  Dissipation d;
  d.W0 = W(r.ticks.front().x);
  double prev = d.W0;
  for (std::size_t k = 1; k < r.ticks.size(); ++k) {
    const auto& x0 = r.ticks[k - 1].x;
    const auto& x1 = r.ticks[k].x;
    const double w = W(x1);
    d.worst_tick_increase = std::max(d.worst_tick_increase, w - prev);
    d.dissipated +=
        0.5 * 1e-3 * (x0.dqm_rad_s.dot(Kd * x0.dqm_rad_s) + x1.dqm_rad_s.dot(Kd * x1.dqm_rad_s));
    prev = w;
  }
  d.W_end = prev;
  d.final_error_rad = r.final_error_rad;
  d.final_speed_rad_s = std::max(r.ticks.back().x.dql_rad_s.cwiseAbs().maxCoeff(),
                                 r.ticks.back().x.dqm_rad_s.cwiseAbs().maxCoeff());
  return d;
}

// From rest 1 rad (joint 1) and 0.7 rad (joint 2) away from the set point, 6 s. In continuous
// time W' = -q_m'Kd q_m' exactly; the 1 ms torque hold adds an O(T) term q_m'(tau_held - tau(t)).
// Measured: W 35.47 -> 6.457 J, drop 29.017 J vs dissipation integral 29.167 J (0.5 %), worst
// rise over one tick 3.5e-6 J (1e-7 of W0), final error 7e-8 rad, final speeds 5e-7 rad/s.
// A destabilising sign (Kd < 0 or +Kp) would make W rise by joules per second.
TEST(MotorPdGravity, TheEnergyLikeFunctionDoesNotIncreaseWithoutFrictionAndTheArmSettles) {
  const Dissipation d = dissipation_run(6.0);
  std::printf("W0 %.6g J, W_end %.6g J, drop %.6g J, dissipated %.6g J, worst tick rise %.3g J\n",
              d.W0, d.W_end, d.W0 - d.W_end, d.dissipated, d.worst_tick_increase);
  std::printf("final error %.3g rad, final speed %.3g rad/s\n", d.final_error_rad,
              d.final_speed_rad_s);
  EXPECT_GT(d.W0 - d.W_end, 20.0);
  EXPECT_LT(d.worst_tick_increase, 1e-5 * d.W0);
  EXPECT_NEAR(d.W0 - d.W_end, d.dissipated, 0.02 * d.dissipated);
  EXPECT_LT(d.final_error_rad, 1e-5);
  EXPECT_LT(d.final_speed_rad_s, 1e-4);
}

// On the moving standard runs Tomei's law regulates to the current desired point: it lags while
// the target moves and settles once it rests. Measured (defaults Kp = 50, Kd = 5): paper run rms
// 0.052 rad, max 0.090 rad (no convergence: the target never rests); move max 0.168 rad during
// the move, 5.4e-4 rad at t = 3 s (1 s after the target stopped).
TEST(MotorPdGravity, OnMovingTargetsItLagsAndSettlesWhenTheTargetRests) {
  const auto arm = section5_arm();
  const StandardRun paper = paper_run(), move = move_run();
  MotorPdGravityController<Arm2> cp(arm, paper.desired, {}, 1e-3);
  MotorPdGravityController<Arm2> cm(arm, move.desired, {}, 1e-3);
  const auto rp = run_standard(cp, paper);
  const auto rm = run_standard(cm, move);
  std::printf("paper: rms %.4g max %.4g rad; move: max %.4g rad, final %.3g rad\n",
              rp.rms_error_rad, rp.max_error_rad, rm.max_error_rad, rm.final_error_rad);
  ASSERT_TRUE(rp.finite && rm.finite);
  EXPECT_GT(rp.rms_error_rad, 0.02);  // a regulator does not track
  EXPECT_LT(rp.max_error_rad, 0.2);
  EXPECT_GT(rm.max_error_rad, 0.05);
  EXPECT_LT(rm.max_error_rad, 0.3);
  EXPECT_LT(rm.final_error_rad, 2e-3);
}

TEST(MotorPdGravity, TomeisConditionUsesTheModelsGravityGradientBound) {
  const auto arm = section5_arm();
  MotorPdGravityController<Arm2> c(arm, paper_trajectory<double>(), {}, 1e-3);
  EXPECT_DOUBLE_EQ(c.gravity_gradient_bound_Nm_per_rad(), arm.theta(3) + 2.0 * arm.theta(4));
  // The bound is a bound: |dG/dq| (2-norm) at random configurations never exceeds it.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(-3.2, 3.2);
  double worst = 0;
  for (int i = 0; i < 1000; ++i) {
    const Vec<double, 2> q(pos(rng), pos(rng));
    SquareMat<double, 2> dg;
    for (int j = 0; j < 2; ++j) {
      Vec<double, 2> dq = Vec<double, 2>::Zero();
      dq(j) = 1e-6;
      dg.col(j) = (arm.gravity(q + dq) - arm.gravity(q - dq)) / 2e-6;
    }
    worst = std::max(worst, dg.operatorNorm());
  }
  std::printf("max |dG/dq| sampled %.4g <= bound %.4g N m/rad\n", worst,
              c.gravity_gradient_bound_Nm_per_rad());
  EXPECT_LE(worst, c.gravity_gradient_bound_Nm_per_rad());
  EXPECT_GT(worst, 0.8 * c.gravity_gradient_bound_Nm_per_rad());
}

}  // namespace
}  // namespace fj::test
