// The delay predictor's contract without a loop (fj/loop/delay_predictor.hpp): options refused
// with the key named, inactive it hands the measurement through and leaves the run time alone,
// and against the plant (the paper's two-link arm, RK4 at 0.1 ms, exact model) it predicts the
// state one period and a command delay ahead from the one-period-old state and the torques
// already sent, to a bounded error far below what the delay itself makes; no heap in predict().
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "alloc_trap.hpp"
#include "fj/loop/delay_predictor.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"

namespace fj {
namespace delay_predictor_test {

using Arm = TwoLinkPlanarArm<double>;
using Predictor = DelayPredictor<Arm>;
constexpr double kPeriod_s = 0.001;

TEST(DelayOptions, RefusesAgesAboveThreeSubstepsOutOfRangeAndACommandDelayOfAPeriod) {
  auto field = [](auto change) {
    DelayOptions<double, 2> o;
    change(o);
    return std::string(o.validate(kPeriod_s).field ? o.validate(kPeriod_s).field : "");
  };
  EXPECT_EQ(field([](auto&) {}), "");
  EXPECT_NE(field([](auto& o) { o.link_age_ticks = 4; }).find("feedback_age_ticks"), std::string::npos);
  EXPECT_NE(field([](auto& o) { o.motor_age_ticks = 4; }).find("feedback_age_ticks"), std::string::npos);
  EXPECT_NE(field([](auto& o) { o.substeps = 0; }).find("prediction_substeps"), std::string::npos);
  EXPECT_NE(field([](auto& o) { o.substeps = 17; }).find("prediction_substeps"), std::string::npos);
  EXPECT_NE(field([](auto& o) { o.command_delay_s(1) = kPeriod_s; }).find("command_delay_s"), std::string::npos);
  EXPECT_NE(field([](auto& o) { o.command_delay_s(0) = -1e-6; }).find("command_delay_s"), std::string::npos);
  EXPECT_NE(field([](auto& o) { o.command_delay_s(0) = std::numeric_limits<double>::quiet_NaN(); })
                .find("command_delay_s"),
            std::string::npos);
}

TEST(DelayPredictor, InactiveHandsTheMeasurementThroughAndKeepsTheRunTime) {
  DelayOptions<double, 2> o;
  o.link_age_ticks = 1;
  o.motor_age_ticks = 1;
  o.command_delay_s.setConstant(3e-4);
  Predictor p(Arm::from_physical({}), o, kPeriod_s);  // mode kNone
  ASSERT_TRUE(p.config_status().ok());
  JointMeasurement<double, 2> y;
  y.ql_rad << 0.3, -0.2;
  y.dql_rad_s << 1.0, 2.0;
  y.qm_rad << 0.31, -0.19;
  const JointMeasurement<double, 2> out = p.predict(y);
  EXPECT_EQ(out.ql_rad, y.ql_rad);
  EXPECT_EQ(out.dqm_rad_s, y.dqm_rad_s);
  const RunTime<double> t = p.law_time(1234, 1'000'000);
  EXPECT_EQ(t.ticks(), 1234u);
  EXPECT_EQ(t.period_ns(), 1'000'000u);
}

// The plant from rest in static equilibrium at q0 under the torque holding it plus a torque
// that changes every period (a prediction that ignored the sent torques would be off by the
// spring-motor response to it), moving the links at up to about 1 rad/s, as the tracked moves do.
struct PlantRun {
  PlantRun() : arm(Arm::from_physical({})), plant(arm, options()) {
    x.ql_rad << 0.4, 0.6;
    hold = arm.gravity(x.ql_rad);
    x.qm_rad = x.ql_rad + hold.cwiseQuotient(arm.stiffness_Nm_per_rad);
  }
  static sim::PlantOptions<double, 2> options() { return sim::PlantOptions<double, 2>(); }
  Arm arm;
  sim::Plant<Arm> plant;
  sim::PlantState<double, 2> x{};
  Vec<double, 2> hold = Vec<double, 2>::Zero();
  Vec<double, 2> torque(int k) const {
    const double t = k * kPeriod_s;
    return hold + Vec<double, 2>(1.0 * std::sin(7.0 * t), 0.5 * std::cos(11.0 * t));
  }
  // 0.1 ms RK4 steps; the torque sent at tick m acts from m + c_sub/10 of a period.
  void advance_substeps(int from_sub, int n, int c_sub) {
    for (int s = from_sub; s < from_sub + n; ++s) {
      const int tick_of_torque = (s - c_sub) >= 0 ? (s - c_sub) / 10 : -1;
      const Vec<double, 2> u = tick_of_torque >= 0 ? torque(tick_of_torque) : hold;
      x = plant.step(x, u, kPeriod_s / 10, Vec<double, 2>::Zero());
    }
  }
};

JointMeasurement<double, 2> measurement_of(const sim::PlantState<double, 2>& x) {
  JointMeasurement<double, 2> y;
  y.ql_rad = x.ql_rad;
  y.dql_rad_s = x.dql_rad_s;
  y.qm_rad = x.qm_rad;
  y.dqm_rad_s = x.dqm_rad_s;
  return y;
}

// One period of feedback age and a 0.3 ms command delay (the serialised bus of fj-sim), 1 s of
// the torque above from the arm at rest in its static equilibrium.
TEST(DelayPredictor, PredictsThePlantOnePeriodAndACommandDelayAheadWithinABound) {
  PlantRun run;
  DelayOptions<double, 2> o;
  o.mode = DelayCompensation::kPredict;
  o.link_age_ticks = 1;
  o.motor_age_ticks = 1;
  o.command_delay_s.setConstant(3e-4);
  o.substeps = 10;
  Predictor p(run.arm, o, kPeriod_s);
  ASSERT_TRUE(p.config_status().ok());
  EXPECT_EQ(p.horizon_substeps(), 13u);
  EXPECT_EQ(p.target_substeps(), 3u);
  const RunTime<double> at = p.law_time(5, 1'000'000);  // 5.3 ms
  EXPECT_EQ(at.ticks() * at.period_ns(), 5'300'000u);

  constexpr int kCSub = 3;
  double worst_q = 0, worst_dq = 0, worst_qm = 0, worst_delay_q = 0, fastest = 0;
  sim::PlantState<double, 2> previous = run.x;  // the state at tick k - 1, read at tick k
  p.reset();
  for (int k = 0; k < 1000; ++k) {
    // At tick k the loop reads the state of tick k - 1 (at k = 0: the initial state).
    p.record_sent(k > 0 ? run.torque(k - 1) : run.hold);
    const JointMeasurement<double, 2> pred = p.predict(measurement_of(previous));
    // The truth at k + 0.3 ms; then on to k + 1.
    const sim::PlantState<double, 2> at_k = run.x;
    run.advance_substeps(10 * k, kCSub, kCSub);
    if (k > 0) {
      worst_q = std::max(worst_q, (pred.ql_rad - run.x.ql_rad).cwiseAbs().maxCoeff());
      worst_dq = std::max(worst_dq, (pred.dql_rad_s - run.x.dql_rad_s).cwiseAbs().maxCoeff());
      worst_qm = std::max(worst_qm, (pred.qm_rad - run.x.qm_rad).cwiseAbs().maxCoeff());
      worst_delay_q = std::max(worst_delay_q, (previous.ql_rad - run.x.ql_rad).cwiseAbs().maxCoeff());
      fastest = std::max(fastest, run.x.dql_rad_s.cwiseAbs().maxCoeff());
    }
    run.advance_substeps(10 * k + kCSub, 10 - kCSub, kCSub);
    previous = at_k;  // tick k's state, read at k + 1
  }
  std::printf("1.3 ms ahead over 1 s (links up to %.2f rad/s): max |q error| %.3g rad, |q' error| %.3g rad/s, "
              "|theta error| %.3g rad; without prediction |q error| %.3g rad\n",
              fastest, worst_q, worst_dq, worst_qm, worst_delay_q);
  // The frozen M and bias over 1.3 ms: measured 5.0e-8 rad (a 2^20-count link encoder resolves
  // 6e-6), 1.2e-4 rad/s (the link velocity's LSB is 1e-3), 6.8e-12 rad.
  EXPECT_LT(worst_q, 2e-7);
  EXPECT_LT(worst_dq, 5e-4);
  EXPECT_LT(worst_qm, 1e-9);
  EXPECT_GT(worst_delay_q, 1e4 * worst_q);  // the delay itself: measured 2.5e-3 rad
}

template <class T>
std::size_t allocations_in_predict() {
  using M = TwoLinkPlanarArm<T>;
  DelayOptions<T, 2> o;
  o.mode = DelayCompensation::kPredict;
  o.link_age_ticks = 1;
  o.motor_age_ticks = 1;
  o.command_delay_s.setConstant(T(5e-4));
  DelayPredictor<M> p(M::from_physical({}), o, T(0.001));
  JointMeasurement<T, 2> y;
  y.ql_rad.setConstant(T(0.3));
  y.qm_rad.setConstant(T(0.31));
  fj::test::NoHeapScope scope;
  for (int k = 0; k < 100; ++k) {
    p.record_sent(Vec<T, 2>::Constant(T(1)));
    y = p.predict(y);
  }
  return scope.allocations();
}

TEST(DelayPredictor, PredictsWithoutTheHeapInFloatAndDouble) {
  EXPECT_EQ(allocations_in_predict<double>(), 0u);
  EXPECT_EQ(allocations_in_predict<float>(), 0u);
}

}  // namespace delay_predictor_test
}  // namespace fj
