// The sign test, in continuous time: at random states and times, the time derivative of V
// along the plant's true vector field, with the law's torque and its k' and estimate rates,
// equals the claimed  -s_l'K_l s_l - s_m'K_m s_m  (Theorem 1) and  -s_l'K_l s_l - s_m^'K_m s_m^
// (Theorem 2). d/dt of the s-terms is by central differences along x' (error O(h^2)); the k and
// parameter-error terms are exact (their rates are known in closed form). Any wrong sign in
// (6)-(8) or (9)-(11) breaks this by O(1).
#include <gtest/gtest.h>

#include <random>

#include <Eigen/LU>

#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"

namespace fj {
namespace {

using Arm = TwoLinkPlanarArm<double>;
using State = sim::PlantState<double, 2>;

JointMeasurement<double, 2> measure(const State& x) {
  return {x.ql_rad, x.dql_rad_s, x.qm_rad, x.dqm_rad_s};
}

State random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> q(0.3, 1.7), dq(-2, 2), defl(-0.2, 0.2);
  State x;
  x.ql_rad << q(rng), q(rng);
  x.dql_rad_s << dq(rng), dq(rng);
  x.qm_rad = x.ql_rad + Vec<double, 2>(defl(rng), defl(rng));
  x.dqm_rad_s << dq(rng), dq(rng);
  return x;
}

double half_sMs(const Arm& arm, const State& x, const Vec<double, 2>& s_l, const Vec<double, 2>& s_m) {
  return 0.5 * s_l.dot(arm.inertia(x.ql_rad) * s_l) +
         0.5 * s_m.dot(arm.motor_inertia_kgm2.cwiseProduct(s_m));
}

TEST(Theorem1, VdotAlongTheTrueVectorFieldEqualsTheClaimedRate) {
  const Arm arm = Arm::from_physical({});
  const sim::Plant<Arm> plant(arm, {});
  TrackingGains<double, 2> g;
  g.K_l << 7, 1, 1, 5;  // non-diagonal on purpose
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> tt(0, 20), kk(-3, 3);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    NonadaptiveController<Arm> c(arm, paper_trajectory<double>(), g, 1e-3);
    c.reset(kk(rng));
    const State x = random_state(rng);
    const double t = tt(rng);
    const auto e = c.evaluate(measure(x), t);
    const State dx = plant.derivative(x, e.tau_Nm);
    const auto ep = c.evaluate(measure(x + dx * h), t + h);
    const auto em = c.evaluate(measure(x + dx * (-h)), t - h);
    const double dV = (half_sMs(arm, x + dx * h, ep.s_l, ep.s_m) -
                       half_sMs(arm, x + dx * (-h), em.s_l, em.s_m)) / (2 * h) +
                      e.k_energy_rate;
    const double claimed = -e.s_l.dot(g.K_l * e.s_l) - e.s_m.dot(g.K_m * e.s_m);
    EXPECT_NEAR(dV, claimed, 1e-5 * (1 + std::fabs(claimed))) << "trial " << trial;
  }
}

TEST(Theorem2, VdotAlongTheTrueVectorFieldEqualsTheClaimedRate) {
  const Arm arm = Arm::from_physical({});
  const sim::Plant<Arm> plant(arm, {});
  TrackingGains<double, 2> g;
  AdaptationGains<double, 2, 5> a;
  a.Gamma_theta.diagonal() << 0.5, 0.4, 0.3, 0.2, 0.6;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> tt(0, 20), kk(-3, 3), est(0.5, 1.5);
  const double h = 1e-6;
  for (int trial = 0; trial < 200; ++trial) {
    InitialEstimates<double, 2, 5> e0;  // estimates scattered around the truth
    for (int i = 0; i < 5; ++i) e0.theta_hat(i) = arm.theta(i) * est(rng);
    for (int i = 0; i < 2; ++i) {
      e0.J_hat(i) = arm.motor_inertia_kgm2(i) * est(rng);
      e0.K_hat(i) = arm.stiffness_Nm_per_rad(i) * est(rng);
    }
    AdaptiveController<Arm> c(paper_trajectory<double>(), g, a, e0, 1e-3);
    const double k0 = kk(rng);
    c.reset(e0, k0);
    const State x = random_state(rng);
    const double t = tt(rng);
    const auto e = c.evaluate(measure(x), t);
    const State dx = plant.derivative(x, e.tau_Nm);
    auto shifted = [&](double s) {
      InitialEstimates<double, 2, 5> es = e0;
      es.theta_hat += s * e.dtheta_hat;
      es.J_hat += s * e.dJ_hat;
      es.K_hat += s * e.dK_hat;
      AdaptiveController<Arm> cs(paper_trajectory<double>(), g, a, es, 1e-3);
      const State xs = x + dx * s;
      const auto ev = cs.evaluate(measure(xs), t + s);
      return half_sMs(arm, xs, ev.s_l, ev.s_m_hat);
    };
    const auto th = (e0.theta_hat - arm.theta).eval();
    const auto dj = (e0.J_hat - arm.motor_inertia_kgm2).eval();
    const auto dk = (e0.K_hat - arm.stiffness_Nm_per_rad).eval();
    const double dV = (shifted(h) - shifted(-h)) / (2 * h) +
                      th.dot(a.Gamma_theta.inverse() * e.dtheta_hat) +
                      dj.dot(a.Gamma_J.inverse() * e.dJ_hat) + dk.dot(a.Gamma_K.inverse() * e.dK_hat) +
                      e.k_energy_rate;
    const double claimed = -e.s_l.dot(g.K_l * e.s_l) - e.s_m_hat.dot(g.K_m * e.s_m_hat);
    EXPECT_NEAR(dV, claimed, 1e-5 * (1 + std::fabs(claimed))) << "trial " << trial;
  }
}

}  // namespace
}  // namespace fj

namespace fj {
namespace {

// Why Theorem 1's conclusion fails (docs/reproduction.md): on s_m = 0 the commanded torque makes
// the motor acceleration exactly q_md'' whatever the link error and k are - the link-feedback
// term is multiplied by s_m. So the motors follow the feed-forward and the links are not damped.
TEST(Theorem1Structure, LinkFeedbackActsOnlyAlongSm) {
  const Arm arm = Arm::from_physical({});
  const sim::Plant<Arm> plant(arm, {});
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> tt(0, 20), kk(-3, 3);
  for (int trial = 0; trial < 50; ++trial) {
    NonadaptiveController<Arm> c(arm, paper_trajectory<double>(), {}, 1e-3);
    c.reset(kk(rng));
    const double t = tt(rng);
    const auto ref = c.evaluate({}, t);
    State x = random_state(rng);  // arbitrary link state
    x.qm_rad = ref.q_md;          // motors exactly on the reference: e_m = e_m' = 0, s_m = 0
    x.dqm_rad_s = ref.dq_md;
    const auto e = c.evaluate(measure(x), t);
    ASSERT_LT(e.s_m.norm(), 1e-12);
    const State dx = plant.derivative(x, e.tau_Nm);
    EXPECT_LT((dx.dqm_rad_s - e.ddq_md).norm(), 1e-9 * (1 + e.ddq_md.norm())) << "trial " << trial;
  }
}

}  // namespace
}  // namespace fj
