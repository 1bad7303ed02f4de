// Adaptive tracking with a position-only link layer (docs/derivation_adaptive_passivity.md) on
// the paper's arm:
//  - the local certificate: along the paper trajectory, the linearised closed loop's
//    V' = -X'Q(t)X has Q(t) > 0 for the default gains, the theta~ terms cancelling exactly; at
//    twice the default Gamma it fails (the check is not vacuous);
//  - V never increases along a continuous-time run started near the trajectory;
//  - the goal: paper-case2 from theta^ = 0, 60 s, <= 1e-4 rad over the last 5 s.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cstdio>

#include "continuous_run.hpp"
#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "standard_runs.hpp"

namespace fj::test {
namespace {

using Apc = AdaptivePassivityController<Arm2>;
using Gains = Apc::Gains;
constexpr int N = 2;
constexpr int P = Arm2::kParams;
using DMat = Eigen::MatrixXd;

// The Lyapunov function's free weights (the law does not depend on them): mu scales the e-lead
// cross term's natural value (eps_v K_e - eps_c K_x / b) / b, beta weighs the estimate filter's
// energy, kappa the motor error's (a cascade: any large kappa dominates the K e_m coupling).
struct Weights {
  double mu_scale = 0.7, beta = 0.05, kappa = 1e10;
  bool cross_terms = true;  // false: the energy alone (a check that the V test can fail)
};

// The motor error's Lyapunov matrix: A'P + PA = -I for A = [[0, 1], [-w^2, -2w]].
Eigen::Matrix2d motor_lyapunov(double w) {
  const double k = w * w, c = 2 * w;
  Eigen::Matrix2d p;
  p << c / (2 * k) + (k + 1) / (2 * c), 1 / (2 * k), 1 / (2 * k), (1 + 1 / k) / (2 * c);
  return p;
}

struct Linearisation {
  DMat A, P, Pdot;
  int theta_row = 0;
};

// The closed loop linearised about the reference at time t (the derivation, "Certificate"):
// state X = (e, e', lead, theta~, theta_f - theta^, theta_f' / a, e_m, e_m'), true model.
Linearisation linearise(const Arm2& arm, const DesiredTrajectory<double, N>& traj, const Gains& g,
                        const Weights& w, double t) {
  const auto d = traj.sample(t);
  const Vec<double, N>& K = arm.stiffness_Nm_per_rad;
  const double h = 1e-6;
  auto h_of = [&](const Vec<double, N>& q) {
    return Vec<double, N>(arm.inertia(q) * d.ddq_rad_s2 + arm.coriolis(q, d.dq_rad_s) * d.dq_rad_s +
                          arm.gravity(q));
  };
  Eigen::Matrix2d H, Dv;
  for (int j = 0; j < N; ++j) {
    Vec<double, N> dq = Vec<double, N>::Zero();
    dq(j) = h;
    H.col(j) = (h_of(d.q_rad + dq) - h_of(d.q_rad - dq)) / (2 * h);
    const Vec<double, N> vp = d.dq_rad_s + dq, vm = d.dq_rad_s - dq;
    Dv.col(j) = (arm.coriolis(d.q_rad, vp) * vp - arm.coriolis(d.q_rad, vm) * vm) / (2 * h);
  }
  const Eigen::Matrix2d M = arm.inertia(d.q_rad);
  const Eigen::Matrix2d Mdot =
      (arm.inertia(traj.sample(t + h).q_rad) - arm.inertia(traj.sample(t - h).q_rad)) / (2 * h);
  const Eigen::Matrix2d Mi = M.inverse();
  const Mat<double, N, P> Y = arm.regressor(d.q_rad, d.dq_rad_s, d.dq_rad_s, d.ddq_rad_s2);
  const Vec<double, N> Kx = g.spring_share.cwiseProduct(K);
  const Eigen::Matrix2d Ke = (K - Kx).asDiagonal();
  const Vec<double, N> b = g.lead_corner_rad_s;
  const Eigen::Matrix2d D = Kx.cwiseQuotient(b).asDiagonal();
  const Vec<double, N> mu = w.mu_scale * (g.cross_lead * (K - Kx) - g.cross_position_per_s * Kx.cwiseQuotient(b))
                                             .cwiseQuotient(b);
  const DMat G = g.adaptation_gain.asDiagonal();
  const double a = g.estimate_filter_rad_s, ec = g.cross_position_per_s, ev = g.cross_lead;

  const int ie = 0, ide = N, iv = 2 * N, it = 3 * N, i1 = 3 * N + P, i2 = 3 * N + 2 * P,
            im = 3 * N + 3 * P, idm = 4 * N + 3 * P, n = 5 * N + 3 * P;
  DMat S = DMat::Zero(N, n);  // sigma = e' + eps_c e - eps_v lead
  S.block(0, ide, N, N).setIdentity();
  S.block(0, ie, N, N) = ec * Eigen::Matrix2d::Identity();
  S.block(0, iv, N, N) = -ev * Eigen::Matrix2d::Identity();
  Linearisation L;
  L.theta_row = it;
  DMat& A = L.A;
  A = DMat::Zero(n, n);
  A.block(ie, ide, N, N).setIdentity();
  A.block(ide, ide, N, N) = -Mi * Dv;
  A.block(ide, ie, N, N) = -Mi * (H + Ke);
  A.block(ide, iv, N, N) = -Mi * D;
  A.block(ide, it, N, P) = -Mi * Y;
  A.block(ide, i1, N, P) = Mi * Y;
  A.block(ide, im, N, N) = Mi * K.asDiagonal();
  A.block(iv, ide, N, N) = b.asDiagonal();
  A.block(iv, iv, N, N) = -DMat(b.asDiagonal());
  A.block(it, 0, P, n) = G * Y.transpose() * S;
  A.block(i1, i2, P, P) = a * DMat::Identity(P, P);
  A.block(i1, 0, P, n) += G * Y.transpose() * S;
  A.block(i2, i1, P, P) = -a * DMat::Identity(P, P);
  A.block(i2, i2, P, P) = -2 * a * DMat::Identity(P, P);
  A.block(im, idm, N, N).setIdentity();
  const Vec<double, N>& wm = g.motor_bandwidth_rad_s;
  A.block(idm, im, N, N) = -DMat(wm.cwiseAbs2().asDiagonal());
  A.block(idm, idm, N, N) = -2 * DMat(wm.asDiagonal());

  DMat& Pm = L.P;
  DMat& Pd = L.Pdot;
  Pm = DMat::Zero(n, n);
  Pd = DMat::Zero(n, n);
  Pm.block(ie, ie, N, N) = Ke;
  Pm.block(ide, ide, N, N) = M;
  Pm.block(iv, iv, N, N) = D * DMat(b.cwiseInverse().asDiagonal());
  Pm.block(ie, ide, N, N) = Pm.block(ide, ie, N, N) = ec * M;
  Pm.block(iv, ide, N, N) = Pm.block(ide, iv, N, N) = -ev * M;
  Pm.block(ie, iv, N, N) = Pm.block(iv, ie, N, N) = DMat(mu.asDiagonal());
  Pd.block(ide, ide, N, N) = Mdot;
  Pd.block(ie, ide, N, N) = Pd.block(ide, ie, N, N) = ec * Mdot;
  Pd.block(iv, ide, N, N) = Pd.block(ide, iv, N, N) = -ev * Mdot;
  Pm.block(it, it, P, P) = G.inverse();
  Eigen::Matrix2d P0;  // A0'P0 + P0 A0 = -I, A0 = [[0, 1], [-1, -2]] (the filter in t a)
  P0 << 1.5, 0.5, 0.5, 0.5;
  for (int k = 0; k < P; ++k) {
    const int r[2] = {i1 + k, i2 + k};
    for (int x = 0; x < 2; ++x)
      for (int y = 0; y < 2; ++y) Pm(r[x], r[y]) = 2 * w.beta * P0(x, y);
  }
  for (int j = 0; j < N; ++j) {
    const Eigen::Matrix2d pm = motor_lyapunov(wm(j));
    const int r[2] = {im + j, idm + j};
    for (int x = 0; x < 2; ++x)
      for (int y = 0; y < 2; ++y) Pm(r[x], r[y]) = 2 * w.kappa * pm(x, y);
  }
  return L;
}

struct Certificate {
  double min_Q = 1e300;        // smallest eigenvalue of Q(t) without theta~'s rows, over t
  double min_P = 1e300;        // the same of P(t)
  double theta_coupling = 0;   // largest |Q| entry in theta~'s rows (0: the terms cancel)
};

DMat without_rows(const DMat& m, int from, int count) {
  const int n = static_cast<int>(m.rows()), r = n - count;
  DMat out(r, r);
  std::vector<int> keep;
  for (int i = 0; i < n; ++i)
    if (i < from || i >= from + count) keep.push_back(i);
  for (int i = 0; i < r; ++i)
    for (int j = 0; j < r; ++j) out(i, j) = m(keep[static_cast<std::size_t>(i)], keep[static_cast<std::size_t>(j)]);
  return out;
}

Certificate certify(const Gains& g, const Weights& w = {}) {
  const Arm2 arm = section5_arm();
  const auto traj = paper_trajectory<double>();
  Certificate c;
  for (int k = 0; k < 128; ++k) {
    const double t = 2 * M_PI * k / 128;  // the reference's period is 2 pi s
    const Linearisation L = linearise(arm, traj, g, w, t);
    const DMat Q = -0.5 * (L.A.transpose() * L.P + L.P * L.A + L.Pdot);
    c.theta_coupling = std::max(c.theta_coupling, Q.middleRows(L.theta_row, P).cwiseAbs().maxCoeff());
    const DMat Qr = without_rows(Q, L.theta_row, P), Pr = without_rows(L.P, L.theta_row, P);
    c.min_Q = std::min(c.min_Q, Eigen::SelfAdjointEigenSolver<DMat>(Qr).eigenvalues().minCoeff());
    c.min_P = std::min(c.min_P, Eigen::SelfAdjointEigenSolver<DMat>(Pr).eigenvalues().minCoeff());
  }
  return c;
}

Gains default_gains() {
  Gains g;
  g.adaptation_gain = adaptive_passivity_default_gamma<Arm2>();
  return g;
}

// Measured: min eig Q 0.0385, min eig P 0.0188, theta~ rows 2.7e-15 (128 instants of the 2 pi s
// period); at 2 x Gamma min eig Q is -0.21 (the estimate filter's lag, 2 / a, no longer
// dominated).
TEST(AdaptivePassivity, LocalCertificateHoldsAlongThePaperTrajectoryForTheDefaultGains) {
  const Gains g = default_gains();
  ASSERT_TRUE(g.validate().ok());
  const Certificate c = certify(g);
  std::printf("default gains: min eig Q %.4g, min eig P %.4g, theta~ coupling %.3g\n", c.min_Q,
              c.min_P, c.theta_coupling);
  EXPECT_LT(c.theta_coupling, 1e-9);
  EXPECT_GT(c.min_Q, 0.0);
  EXPECT_GT(c.min_P, 0.0);

  Gains fast = g;
  fast.adaptation_gain *= 2;
  const Certificate f = certify(fast);
  std::printf("2 x Gamma: min eig Q %.4g\n", f.min_Q);
  EXPECT_LT(f.theta_coupling, 1e-9);
  EXPECT_LT(f.min_Q, 0.0);
}


// The nonlinear V of the derivation on the true model, at plant state x and law state s.
double lyapunov(const Arm2& arm, const Apc& c, const sim::PlantState<double, N>& x,
                const Apc::State& s, double t, const Weights& w = {}) {
  const Gains& g = c.gains();
  const JointMeasurement<double, N> y{x.ql_rad, x.dql_rad_s, x.qm_rad, x.dqm_rad_s};
  const auto ev = c.evaluate_at(y, t, s);
  const Vec<double, N>& K = arm.stiffness_Nm_per_rad;
  const Vec<double, N> Kx = g.spring_share.cwiseProduct(K), b = g.lead_corner_rad_s;
  const Vec<double, N> mu = w.mu_scale * (g.cross_lead * (K - Kx) - g.cross_position_per_s * Kx.cwiseQuotient(b))
                                             .cwiseQuotient(b);
  const Vec<double, N>& e = ev.e_l_rad;
  const Vec<double, N> de = x.dql_rad_s - ev.desired.dq_rad_s;
  const Vec<double, N>& lead = ev.lead_rad_s;
  const Eigen::Matrix2d M = arm.inertia(x.ql_rad);
  double v = 0.5 * de.dot(M * de) + 0.5 * e.dot((K - Kx).cwiseProduct(e)) +
             0.5 * lead.dot(Kx.cwiseQuotient(b.cwiseAbs2()).cwiseProduct(lead));
  if (w.cross_terms)
    v += g.cross_position_per_s * e.dot(M * de) - g.cross_lead * lead.dot(M * de) +
         e.dot(mu.cwiseProduct(lead));
  const Vec<double, P> th = arm.theta - s.theta_hat;
  v += 0.5 * th.dot(th.cwiseQuotient(g.adaptation_gain));
  Eigen::Matrix2d P0;
  P0 << 1.5, 0.5, 0.5, 0.5;
  for (int k = 0; k < P; ++k) {
    const Eigen::Vector2d xi(s.theta_f(k) - s.theta_hat(k), s.dtheta_f(k) / g.estimate_filter_rad_s);
    v += w.beta * xi.dot(P0 * xi);
  }
  const Vec<double, N> de_m = x.dqm_rad_s - ev.dq_md;
  for (int j = 0; j < N; ++j) {
    const Eigen::Vector2d eta(ev.e_m_rad(j), de_m(j));
    v += w.kappa * eta.dot(motor_lyapunov(g.motor_bandwidth_rad_s(j)) * eta);
  }
  return v;
}

struct VTrace {
  double v0 = 0, v_end = 0, max_rise = 0, e_late_rad = 0;
};

// Continuous time near the reference: the law and its states at every RK4 stage (h = 0.1 ms),
// from links 0.01 rad off the reference with its velocity, the motors on their reference, theta^
// 5 % off theta (alternately up and down), 10 s; V evaluated with weights w after every step.
VTrace continuous_run_near_the_reference(const Weights& w) {
  const Arm2 arm = section5_arm();
  const sim::Plant<Arm2> plant(arm, {});
  Gains g = default_gains();
  for (int k = 0; k < P; ++k) g.theta_hat0(k) = arm.theta(k) * (k % 2 ? 0.95 : 1.05);
  const auto traj = paper_trajectory<double>();
  const Apc c(arm, traj, g, 1e-3);
  EXPECT_TRUE(c.config_status().ok());
  using X = sim::PlantState<double, N>;
  using S = Apc::State;
  const auto d0 = traj.sample(0.0);
  X x{d0.q_rad + Vec<double, N>(0.01, -0.01), d0.dq_rad_s, Vec<double, N>::Zero(), Vec<double, N>::Zero()};
  S s = c.state();
  s.link_filter_rad = x.ql_rad - d0.q_rad;
  const auto ev0 = c.evaluate_at({x.ql_rad, x.dql_rad_s, x.qm_rad, x.dqm_rad_s}, 0.0, s);
  x.qm_rad = ev0.q_md;
  x.dqm_rad_s = ev0.dq_md;
  struct Z {
    X x;
    S s;
  };
  auto f = [&](const Z& z, double t) {
    const auto ev = c.evaluate_at({z.x.ql_rad, z.x.dql_rad_s, z.x.qm_rad, z.x.dqm_rad_s}, t, z.s);
    return Z{plant.derivative(z.x, ev.tau_Nm), S{ev.lead_rad_s, ev.dtheta_hat, z.s.dtheta_f, ev.ddtheta_f}};
  };
  auto add = [](const Z& a, const Z& b, double k) {
    return Z{a.x + b.x * k, S{a.s.link_filter_rad + k * b.s.link_filter_rad, a.s.theta_hat + k * b.s.theta_hat,
                              a.s.theta_f + k * b.s.theta_f, a.s.dtheta_f + k * b.s.dtheta_f}};
  };
  const double h = 1e-4;
  Z z{x, s};
  VTrace out;
  out.v0 = lyapunov(arm, c, z.x, z.s, 0.0, w);
  double v_prev = out.v0;
  for (int k = 0; k < 100000; ++k) {
    const double t = k * h;
    const Z k1 = f(z, t), k2 = f(add(z, k1, h / 2), t + h / 2), k3 = f(add(z, k2, h / 2), t + h / 2),
            k4 = f(add(z, k3, h), t + h);
    z = add(add(add(add(z, k1, h / 6), k2, h / 3), k3, h / 3), k4, h / 6);
    const double v = lyapunov(arm, c, z.x, z.s, t + h, w);
    out.max_rise = std::max(out.max_rise, v - v_prev);
    v_prev = v;
    if (t >= 9.0)
      out.e_late_rad = std::max(out.e_late_rad, (z.x.ql_rad - traj.sample(t + h).q_rad).cwiseAbs().maxCoeff());
  }
  out.v_end = v_prev;
  return out;
}

// Measured: V falls from 7.28e-3 J to 2.82e-4 J and no step raises it (largest rise 0 J); the
// link error over the last second is below 2.9e-4 rad. The energy alone (V without its cross
// terms) rises along the same run (by up to 6.8e-7 J in a step), so the check can fail. The run stays
// where the certificate's linearisation is accurate; it does not test the region's size.
TEST(AdaptivePassivity, LyapunovFunctionNeverIncreasesInContinuousTimeNearTheReference) {
  const VTrace r = continuous_run_near_the_reference({});
  std::printf("V(0) %.4g J, V(10 s) %.4g J, largest rise %.3g J, max |e| over the last 1 s %.3g rad\n",
              r.v0, r.v_end, r.max_rise, r.e_late_rad);
  EXPECT_LE(r.max_rise, 1e-12 * r.v0);
  EXPECT_LT(r.v_end, 0.1 * r.v0);
  Weights energy;
  energy.cross_terms = false;
  const VTrace e = continuous_run_near_the_reference(energy);
  std::printf("the energy alone: largest rise %.3g J\n", e.max_rise);
  EXPECT_GT(e.max_rise, 1e-5 * e.v0);
}

// The goal, through fj-sim's own scenario path: paper-case2 (the firmware path on the
// ideal rig, theta^(0) = 0, the links 0.1 rad off), the law's defaults, 60 s, link rms over the
// last 5 s <= 1e-4 rad. Measured: 5.42e-5 and 6.66e-5 rad; no fault.
TEST(AdaptivePassivity, PaperCase2FromNoKnowledgeMeetsTheGoalInSixtySeconds) {
  sim::Scenario sc =
      sim::load_scenario(sim::resolve_scenario_path("paper-case2"), "adaptive_passivity");
  sc.duration_s = 60;
  const sim::RunResult r = sim::simulate(sc);
  ASSERT_FALSE(r.summary.at("diverged").get<bool>());
  EXPECT_EQ(r.summary.at("firmware").at("latched_fault").get<int>(), 0);
  const auto rms = r.summary.at("rms_error_rad").get<std::vector<double>>();
  std::printf("paper-case2, 60 s: rms over the last 5 s [%.3g, %.3g] rad\n", rms[0], rms[1]);
  EXPECT_LT(std::max(rms[0], rms[1]), 1e-4);
}

}  // namespace
}  // namespace fj::test
