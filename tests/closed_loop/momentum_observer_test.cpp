// The momentum observer (fj/observer/momentum_observer.hpp) on the trace of a closed-loop run
// with a 5 N m external torque pulse on one joint (scenario external_torques), K_O = 50 1/s:
// r follows tau_ext as the first-order lag of gain K_O, the pulsed joint is the one flagged, and
// the same run without the pulse keeps r under a small bound over the whole move (the margin
// below the thresholds). Double and float observers agree. The measured numbers are printed;
// docs/interaction.md has them, the bounds keep a margin of 2-3x on them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "fj/model/two_link_planar_arm.hpp"
#include "fj/observer/momentum_observer.hpp"
#include "fj/robots/lbr_iiwa14.hpp"
#include "fj/sim/builders.hpp"
#include "fj/sim/runner.hpp"
#include "fj/sim/scenario.hpp"
#include "fj/sim/serial_chains.hpp"

namespace fj::sim {
namespace {

constexpr double kGain_per_s = 50;
constexpr double kPulse_Nm = 5;
constexpr double kPulseStart_s = 1.0;
constexpr double kPulseLength_s = 0.5;

struct ObserverRun {
  std::vector<std::vector<double>> r;  // per row, per joint
  std::vector<int> latched;            // latched_joint() per row
};

// The observer (model in S) on each row of the trace, sampled from ql, dql, qm.
template <class Model>
ObserverRun observe(const Model& model, const TraceTable& tr, double period_s, double contact_Nm,
                    double collision_Nm) {
  using S = typename Model::Scalar;
  constexpr int N = Model::kDof;
  MomentumObserverOptions<S, N> o;
  o.gain_per_s.setConstant(static_cast<S>(kGain_per_s));
  o.contact_threshold_Nm.setConstant(static_cast<S>(contact_Nm));
  o.collision_threshold_Nm.setConstant(static_cast<S>(collision_Nm));
  o.period_s = static_cast<S>(period_s);
  MomentumObserver<Model> obs(model, o);
  EXPECT_TRUE(obs.valid());
  std::size_t ql[N], dql[N], qm[N];
  for (int j = 0; j < N; ++j) {
    const std::string i = std::to_string(j + 1);
    ql[j] = tr.column("ql_" + i);
    dql[j] = tr.column("dql_" + i);
    qm[j] = tr.column("qm_" + i);
  }
  ObserverRun out;
  for (std::size_t k = 0; k < tr.rows(); ++k) {
    JointMeasurement<S, N> y;
    for (int j = 0; j < N; ++j) {
      y.ql_rad(j) = static_cast<S>(tr.at(k, ql[j]));
      y.dql_rad_s(j) = static_cast<S>(tr.at(k, dql[j]));
      y.qm_rad(j) = static_cast<S>(tr.at(k, qm[j]));
    }
    if (k == 0) obs.reset(y);
    else EXPECT_TRUE(obs.update(y));
    std::vector<double> r(N);
    for (int j = 0; j < N; ++j) r[static_cast<std::size_t>(j)] = static_cast<double>(obs.residual()(j));
    out.r.push_back(r);
    out.latched.push_back(obs.latched_joint());
  }
  return out;
}

Scenario with_pulse(const char* name, const char* law, double duration_s, int joint, bool pulse,
                    const char* path = "direct") {
  enable_serial_chains();
  Scenario s = load_scenario(resolve_scenario_path(name), law);
  s.path = path;
  s.duration_s = duration_s;
  if (pulse) s.external_torques.push_back({joint, kPulse_Nm, kPulseStart_s, kPulseLength_s});
  return s;
}

struct PulseMeasures {
  double lag_error_Nm = 0;       // max |r_j - ideal discrete lag of tau_ext_j| over the run
  double steady_error_Nm = 0;    // |r_j - 5| at the pulse's last row
  double other_joints_Nm = 0;    // max |r_i|, i != j, over the run
  double detect_delay_s = -1;    // onset to the first row with the collision level latched
  int latched = -1;
};

PulseMeasures measure_pulse(const ObserverRun& o, const TraceTable& tr, double period_s, int joint, int n) {
  PulseMeasures m;
  const std::size_t ext = tr.column("tau_ext_" + std::to_string(joint + 1));
  double ideal = 0;  // r_k = (1 - K_O T) r_{k-1} + K_O T tau_ext_{k-1}
  const double a = kGain_per_s * period_s;
  for (std::size_t k = 0; k < o.r.size(); ++k) {
    if (k > 0) ideal = (1 - a) * ideal + a * tr.at(k - 1, ext);
    m.lag_error_Nm = std::max(m.lag_error_Nm, std::fabs(o.r[k][static_cast<std::size_t>(joint)] - ideal));
    for (int i = 0; i < n; ++i)
      if (i != joint) m.other_joints_Nm = std::max(m.other_joints_Nm, std::fabs(o.r[k][static_cast<std::size_t>(i)]));
    const double t = tr.at(k, 0);
    if (tr.at(k, ext) != 0 && (k + 1 == o.r.size() || tr.at(k + 1, ext) == 0))
      m.steady_error_Nm = std::fabs(o.r[k][static_cast<std::size_t>(joint)] - kPulse_Nm);
    if (m.detect_delay_s < 0 && o.latched[k] >= 0) {
      m.detect_delay_s = t - kPulseStart_s;
      m.latched = o.latched[k];
    }
  }
  return m;
}

double max_abs(const ObserverRun& o) {
  double m = 0;
  for (const auto& r : o.r)
    for (double v : r) m = std::max(m, std::fabs(v));
  return m;
}

double max_diff(const ObserverRun& a, const ObserverRun& b) {
  double m = 0;
  for (std::size_t k = 0; k < std::min(a.r.size(), b.r.size()); ++k)
    for (std::size_t j = 0; j < a.r[k].size(); ++j) m = std::max(m, std::fabs(a.r[k][j] - b.r[k][j]));
  return m;
}

// Collision level 2.5 N m (half the pulse): the ideal lag crosses it ln 2 / K_O = 13.9 ms after
// the onset. Contact at 1 N m.
constexpr double kContact_Nm = 1.0;
constexpr double kCollision_Nm = 2.5;

TEST(MomentumObserver, TracksAFiveNmPulseOnTheTwoLinkArmAsAFirstOrderLagAndFlagsItsJoint) {
  const int joint = 1;
  const Scenario s = with_pulse("paper-case1", "passivity_based", 2.0, joint, true);
  const RunResult run = simulate(s);
  ASSERT_FALSE(run.summary["diverged"].get<bool>()) << run.summary["diverged_reason"];
  const auto model = build_model<TwoLinkPlanarArm<double>>(s.model);
  const ObserverRun d = observe(model, run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const ObserverRun f =
      observe(cast_model<TwoLinkPlanarArm, float>(model), run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const PulseMeasures m = measure_pulse(d, run.trace, s.period_s, joint, 2);
  const double fd = max_diff(f, d);
  std::printf("two-link: lag error %.3g N m, steady error %.3g N m, other joint %.3g N m, delay %.4f s, "
              "float-double %.3g N m\n",
              m.lag_error_Nm, m.steady_error_Nm, m.other_joints_Nm, m.detect_delay_s, fd);
  // Measured: 5.8e-4, 7.3e-9, 1.2e-3 (the start transient from the file's 0.1 rad offset),
  // 14.0 ms, 5.9e-6 N m.
  EXPECT_LT(m.lag_error_Nm, 2e-3);
  EXPECT_LT(m.steady_error_Nm, 1e-6);
  EXPECT_LT(m.other_joints_Nm, 3e-3);
  EXPECT_EQ(m.latched, joint);
  // The ideal lag's 13.9 ms, to the period the pulse is sampled on.
  EXPECT_NEAR(m.detect_delay_s, std::log(2.0) / kGain_per_s, 2 * s.period_s);
  EXPECT_LT(fd, 2e-5);
}

TEST(MomentumObserver, StaysFarBelowTheContactLevelWithoutExternalTorqueOnTheTwoLinkArm) {
  const Scenario s = with_pulse("paper-case1", "passivity_based", 2.0, 0, false);
  const RunResult run = simulate(s);
  ASSERT_FALSE(run.summary["diverged"].get<bool>());
  const auto model = build_model<TwoLinkPlanarArm<double>>(s.model);
  const ObserverRun d = observe(model, run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const double peak = max_abs(d);
  std::printf("two-link free: max |r| %.3g N m\n", peak);
  EXPECT_LT(peak, 3e-3);  // measured 1.2e-3, at the start transient
  EXPECT_EQ(d.latched.back(), -1);
}

TEST(MomentumObserver, SeesThePulseOnTheFirmwarePathToo) {
  const int joint = 0;
  const Scenario s = with_pulse("paper-case1", "passivity_based", 1.6, joint, true, "firmware");
  const RunResult run = simulate(s);
  ASSERT_FALSE(run.summary["diverged"].get<bool>()) << run.summary["diverged_reason"];
  const ObserverRun d = observe(build_model<TwoLinkPlanarArm<double>>(s.model), run.trace, s.period_s,
                                kContact_Nm, kCollision_Nm);
  const PulseMeasures m = measure_pulse(d, run.trace, s.period_s, joint, 2);
  std::printf("two-link firmware path: lag error %.3g N m, steady error %.3g N m\n", m.lag_error_Nm,
              m.steady_error_Nm);
  EXPECT_LT(m.lag_error_Nm, 3e-3);  // measured 1.2e-3
  EXPECT_LT(m.steady_error_Nm, 1e-6);  // measured 2.3e-7
  EXPECT_EQ(m.latched, joint);
}

SerialChain<double, 7> iiwa_model(const Scenario& s) {
  SerialChain<double, 7> c = robots::lbr_iiwa14<double>();
  c.motor_inertia_kgm2 = to_vec<double, 7>(s.model.motor_inertia_kgm2);
  c.stiffness_Nm_per_rad = to_vec<double, 7>(s.model.stiffness_Nm_per_rad);
  return c;
}

SerialChain<float, 7> iiwa_model_float(const Scenario& s) {
  SerialChain<float, 7> c = robots::lbr_iiwa14<float>();
  c.motor_inertia_kgm2 = to_vec<float, 7>(s.model.motor_inertia_kgm2);
  c.stiffness_Nm_per_rad = to_vec<float, 7>(s.model.stiffness_Nm_per_rad);
  return c;
}

TEST(MomentumObserver, TracksAFiveNmPulseOnTheIiwaDuringTheMoveAndFlagsItsJoint) {
  const int joint = 3;
  const Scenario s = with_pulse("iiwa14-move", "", 1.6, joint, true);
  const RunResult run = simulate(s);
  ASSERT_FALSE(run.summary["diverged"].get<bool>()) << run.summary["diverged_reason"];
  const ObserverRun d = observe(iiwa_model(s), run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const ObserverRun f = observe(iiwa_model_float(s), run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const PulseMeasures m = measure_pulse(d, run.trace, s.period_s, joint, 7);
  const double fd = max_diff(f, d);
  std::printf("iiwa: lag error %.3g N m, steady error %.3g N m, other joints %.3g N m, delay %.4f s, "
              "float-double %.3g N m\n",
              m.lag_error_Nm, m.steady_error_Nm, m.other_joints_Nm, m.detect_delay_s, fd);
  // Measured: 8.5e-4, 3.6e-7, 4.9e-4, 14.0 ms, 1.0e-4 N m.
  EXPECT_LT(m.lag_error_Nm, 2e-3);
  EXPECT_LT(m.steady_error_Nm, 1e-6);
  EXPECT_LT(m.other_joints_Nm, 1.5e-3);
  EXPECT_EQ(m.latched, joint);
  EXPECT_NEAR(m.detect_delay_s, std::log(2.0) / kGain_per_s, 2 * s.period_s);
  EXPECT_LT(fd, 3e-4);
}

TEST(MomentumObserver, StaysFarBelowTheContactLevelOverTheWholeIiwaMoveWithoutExternalTorque) {
  const Scenario s = with_pulse("iiwa14-move", "", 3.0, 0, false);
  const RunResult run = simulate(s);
  ASSERT_FALSE(run.summary["diverged"].get<bool>());
  const ObserverRun d = observe(iiwa_model(s), run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const ObserverRun f = observe(iiwa_model_float(s), run.trace, s.period_s, kContact_Nm, kCollision_Nm);
  const double peak = max_abs(d), peak_f = max_abs(f);
  std::printf("iiwa free (3 s move): max |r| %.3g N m double, %.3g N m float\n", peak, peak_f);
  EXPECT_LT(peak, 1e-5);    // measured 2.9e-6
  EXPECT_LT(peak_f, 3e-4);  // measured 1.0e-4: float rounding of p - p(0) - I
  EXPECT_EQ(d.latched.back(), -1);
  EXPECT_EQ(f.latched.back(), -1);
}

}  // namespace
}  // namespace fj::sim
