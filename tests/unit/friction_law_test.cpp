// The laws' motor friction compensation (ModelBasedLaw::set_friction_compensation and
// torque_feedback's observer): the feed-forward is the model's friction at the law's nominal
// motor velocity, not the measured one; an invalid model disables the law; no heap in step(),
// in double and float.
#include <gtest/gtest.h>

#include "alloc_trap.hpp"
#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/model/two_link_planar_arm.hpp"

namespace fj {
// Named: the unit tests build as one translation unit (CMake unity build).
namespace friction_law_test {

template <class T>
JointFriction<T, 2> motor_friction() {
  JointFriction<T, 2> f;
  f.coulomb_Nm << T(0.19), T(0.049);
  f.stribeck_Nm << T(0.05), T(0.02);
  f.stribeck_velocity_rad_s << T(0.1), T(0.1);
  f.viscous_Nms_per_rad << T(0.01), T(0.02);
  return f;
}

template <class T>
JointMeasurement<T, 2> near_the_reference() {
  JointMeasurement<T, 2> y;
  y.ql_rad << T(1.0), T(1.2);
  y.dql_rad_s << T(-0.5), T(-0.4);
  y.qm_rad << T(1.08), T(1.23);
  y.dqm_rad_s << T(-0.5), T(-0.4);
  return y;
}

// tau with the feed-forward minus tau without is the model's friction at q_md' (the motor
// reference's velocity), and flipping the measured q_m' to the other side of zero does not flip it.
template <class Law>
void expect_feedforward_at_the_motor_reference(Law with, Law without) {
  using T = typename Law::T;
  with.set_friction_compensation(motor_friction<T>());
  ASSERT_TRUE(with.config_status().ok());
  JointMeasurement<T, 2> y = near_the_reference<T>();
  for (const T dqm : {T(-0.5), T(0.3)}) {
    y.dqm_rad_s.setConstant(dqm);
    const auto a = with.evaluate(y, T(0));
    const auto b = without.evaluate(y, T(0));
    const Vec<T, 2> expected = motor_friction<T>().torque_Nm(a.dq_md);
    EXPECT_TRUE(a.dq_md.isApprox(b.dq_md));
    EXPECT_LT((a.tau_Nm - b.tau_Nm - expected).cwiseAbs().maxCoeff(), T(1e-5)) << dqm;
    EXPECT_TRUE(a.friction_feedforward_Nm.isApprox(expected));
    EXPECT_LT(a.dq_md(0), T(0));  // q_ld'(0) = -0.5 rad/s: the feed-forward pushes along it
    EXPECT_LT(a.friction_feedforward_Nm(0), T(0)) << "followed the measured velocity";
  }
}

TEST(FrictionLaw, TheFeedForwardIsTheModelsFrictionAtTheMotorReferenceVelocity) {
  using Arm = TwoLinkPlanarArm<double>;
  const Arm arm = Arm::from_physical({});
  const auto d = paper_trajectory<double>();
  expect_feedforward_at_the_motor_reference(PassivityBasedController<Arm>(arm, d, {}, 1e-3),
                                            PassivityBasedController<Arm>(arm, d, {}, 1e-3));
  expect_feedforward_at_the_motor_reference(TorqueFeedbackController<Arm>(arm, d, {}, 1e-3),
                                            TorqueFeedbackController<Arm>(arm, d, {}, 1e-3));
  expect_feedforward_at_the_motor_reference(AdaptivePassivityController<Arm>(arm, d, {}, 1e-3),
                                            AdaptivePassivityController<Arm>(arm, d, {}, 1e-3));
}

TEST(FrictionLaw, AnInvalidFrictionModelDisablesTheLaw) {
  using Arm = TwoLinkPlanarArm<double>;
  PassivityBasedController<Arm> c(Arm::from_physical({}), paper_trajectory<double>(), {}, 1e-3);
  JointFriction<double, 2> f = motor_friction<double>();
  f.coulomb_Nm(1) = -0.1;
  c.set_friction_compensation(f);
  EXPECT_FALSE(c.config_status().ok());
  EXPECT_EQ(c.step(near_the_reference<double>(), 0.0).fault, StepFault::kInvalidConfig);
}

// The observer starts its nominal motor at the measured one (no kick: with the measurement on
// the nominal state, e = 0 and its estimate is 0), and restart() forgets it.
TEST(FrictionLaw, TheObserverStartsAtTheMeasuredMotorAndRestartForgetsIt) {
  using Arm = TwoLinkPlanarArm<double>;
  TorqueFeedbackGains<double, 2> g;
  g.friction_observer_rad_s.setConstant(200);
  TorqueFeedbackController<Arm> c(Arm::from_physical({}), paper_trajectory<double>(), g, 1e-3);
  const JointMeasurement<double, 2> y = near_the_reference<double>();
  ASSERT_EQ(c.step(y, 0.0).fault, StepFault::kNone);
  EXPECT_EQ(c.last().friction_estimate_Nm, (Vec<double, 2>::Zero()));
  EXPECT_FALSE(c.observer_state().qm_nominal_rad.isApprox(y.qm_rad)) << "the nominal motor did not move";
  for (int i = 1; i < 50; ++i) ASSERT_EQ(c.step(y, 1e-3 * i).fault, StepFault::kNone);
  EXPECT_GT(c.last().friction_estimate_Nm.cwiseAbs().maxCoeff(), 0.0);
  c.restart();
  ASSERT_EQ(c.step(y, 0.0).fault, StepFault::kNone);
  EXPECT_EQ(c.last().friction_estimate_Nm, (Vec<double, 2>::Zero()));
}

template <class Controller>
std::size_t allocations_in_steps(Controller& c, int steps) {
  using T = typename Controller::T;
  JointMeasurement<T, 2> y = near_the_reference<T>();
  fj::test::NoHeapScope scope;
  for (int i = 0; i < steps; ++i) {
    const auto cmd = c.step(y, static_cast<T>(i) * T(1e-3));
    y.dqm_rad_s += T(1e-4) * cmd.tau_Nm;
  }
  return scope.allocations();
}

template <class T>
void check_no_heap() {
  using Arm = TwoLinkPlanarArm<T>;
  const Arm arm = Arm::from_physical({});
  const auto d = paper_trajectory<T>();
  TorqueFeedbackGains<T, 2> g;
  g.friction_observer_rad_s.setConstant(T(200));
  g.offset_gain_per_s.setConstant(T(1));
  TorqueFeedbackController<Arm> tf(arm, d, g, T(1e-3));
  PassivityBasedController<Arm> pb(arm, d, {}, T(1e-3));
  AdaptivePassivityController<Arm> ap(arm, d, {}, T(1e-3));
  tf.set_friction_compensation(motor_friction<T>());
  pb.set_friction_compensation(motor_friction<T>());
  ap.set_friction_compensation(motor_friction<T>());
  EXPECT_EQ(allocations_in_steps(tf, 300), 0u);
  EXPECT_EQ(allocations_in_steps(pb, 300), 0u);
  EXPECT_EQ(allocations_in_steps(ap, 300), 0u);
  EXPECT_TRUE(all_finite(tf.last().tau_Nm));
}

TEST(FrictionLaw, NoHeapInStepWithCompensationInDoubleAndFloat) {
  check_no_heap<double>();
  check_no_heap<float>();
}

}  // namespace friction_law_test
}  // namespace fj
