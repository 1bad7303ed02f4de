// The interface contract of the baseline controllers (and the passivity-based and torque-feedback
// laws), on both models and both scalars:
// they satisfy the firmware loop's TrackingController concept; invalid gains are reported once,
// with the field, and such a controller commands zero torque with kInvalidConfig; a non-finite
// measurement gives zero torque with kNonFiniteMeasurement and leaves the stored evaluation
// untouched; step() never touches the heap.
#include <gtest/gtest.h>

#include <limits>

#include "alloc_trap.hpp"
#include "fj/control/adaptive_passivity_controller.hpp"
#include "fj/control/feedback_linearization_controller.hpp"
#include "fj/control/motor_pd_gravity_controller.hpp"
#include "fj/control/passivity_based_controller.hpp"
#include "fj/control/rigid_computed_torque_controller.hpp"
#include "fj/control/singular_perturbation_controller.hpp"
#include "fj/control/torque_feedback_controller.hpp"
#include "fj/control/tracking_controller.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"

namespace fj {
namespace {

template <template <class> class Controller>
constexpr bool all_satisfy_the_loop_concept() {
  return TrackingController<Controller<TwoLinkPlanarArm<float>>> &&
         TrackingController<Controller<TwoLinkPlanarArm<double>>> &&
         TrackingController<Controller<OneLinkArm<float>>> &&
         TrackingController<Controller<OneLinkArm<double>>>;
}
static_assert(all_satisfy_the_loop_concept<RigidComputedTorqueController>());
static_assert(all_satisfy_the_loop_concept<MotorPdGravityController>());
static_assert(all_satisfy_the_loop_concept<SingularPerturbationController>());
static_assert(all_satisfy_the_loop_concept<FeedbackLinearizationController>());
static_assert(all_satisfy_the_loop_concept<PassivityBasedController>());
static_assert(all_satisfy_the_loop_concept<TorqueFeedbackController>());
static_assert(all_satisfy_the_loop_concept<AdaptivePassivityController>());

template <class T>
TwoLinkPlanarArm<T> arm2() {
  return TwoLinkPlanarArm<T>::from_physical({});
}

template <class T, int N>
JointMeasurement<T, N> some_measurement() {
  JointMeasurement<T, N> y;
  y.ql_rad.setConstant(T(0.9));
  y.dql_rad_s.setConstant(T(0.1));
  y.qm_rad.setConstant(T(1.0));
  y.dqm_rad_s.setConstant(T(-0.2));
  return y;
}

// A controller built with invalid gains reports `field` and never commands.
template <class C>
void expect_rejected(const C& built, ConfigError error, const char* field) {
  C c = built;
  EXPECT_EQ(c.config_status().error, error) << field;
  EXPECT_STREQ(c.config_status().field, field);
  const auto cmd = c.step(some_measurement<typename C::T, C::N>(), typename C::T(0.5));
  EXPECT_EQ(cmd.fault, StepFault::kInvalidConfig);
  EXPECT_TRUE(cmd.tau_Nm.isZero());
}

template <class T>
void check_invalid_gains() {
  using Arm = TwoLinkPlanarArm<T>;
  const Arm arm = arm2<T>();
  const auto d = paper_trajectory<T>();
  {
    ComputedTorqueGains<T, 2> g;
    g.Kp = -g.Kp;
    expect_rejected(RigidComputedTorqueController<Arm>(arm, d, g, T(1e-3)),
                    ConfigError::kNotPositiveDefinite, "gains.Kp");
    g = {};
    g.Kd(0, 1) = std::numeric_limits<T>::quiet_NaN();
    expect_rejected(RigidComputedTorqueController<Arm>(arm, d, g, T(1e-3)), ConfigError::kNonFinite,
                    "gains.Kd");
    expect_rejected(RigidComputedTorqueController<Arm>(arm, d, {}, T(0)), ConfigError::kNotPositive,
                    "control.period_s");
  }
  {
    MotorPdGains<T, 2> g;
    g.Kp *= T(0.1);  // 5 N m/rad: lambda_min of Tomei's matrix ~2.4 < alpha = 9.5 N m/rad
    expect_rejected(MotorPdGravityController<Arm>(arm, d, g, T(1e-3)), ConfigError::kOutOfRange,
                    "gains.Kp");
    g = {};
    g.gravity_gradient_bound_Nm_per_rad = T(-1);
    expect_rejected(MotorPdGravityController<Arm>(arm, d, g, T(1e-3)), ConfigError::kOutOfRange,
                    "gains.gravity_gradient_bound_Nm_per_rad");
    g = {};
    g.gravity_gradient_bound_Nm_per_rad = T(1000);  // a user bound above the model's: enforced
    expect_rejected(MotorPdGravityController<Arm>(arm, d, g, T(1e-3)), ConfigError::kOutOfRange,
                    "gains.Kp");
    Arm bad = arm;
    bad.stiffness_Nm_per_rad(1) = T(0);
    expect_rejected(MotorPdGravityController<Arm>(bad, d, {}, T(1e-3)), ConfigError::kNotPositive,
                    "model.stiffness_Nm_per_rad");
  }
  {
    SingularPerturbationGains<T, 2> g;
    g.K_f_Nms_per_rad(1) = T(-0.1);
    expect_rejected(SingularPerturbationController<Arm>(arm, d, g, T(1e-3)),
                    ConfigError::kOutOfRange, "gains.K_f_Nms_per_rad");
    g = {};
    g.K_f_Nms_per_rad.setZero();  // allowed: the rigid law with M + J
    EXPECT_TRUE(SingularPerturbationController<Arm>(arm, d, g, T(1e-3)).config_status().ok());
  }
  {
    FeedbackLinearizationGains<T, 2> g;
    g.k0_per_s4(1) = T(0);
    expect_rejected(FeedbackLinearizationController<Arm>(arm, d, g, T(1e-3)),
                    ConfigError::kNotPositive, "gains.k0_per_s4");
    g = {};
    g.k3_per_s.setConstant(T(1));  // k3 k2 = 600 < k1 = 4000: two poles in the right half plane
    expect_rejected(FeedbackLinearizationController<Arm>(arm, d, g, T(1e-3)),
                    ConfigError::kOutOfRange, "gains.k_hurwitz");
    g = FeedbackLinearizationGains<T, 2>::all_poles_at(T(3));
    EXPECT_TRUE(g.validate().ok());
  }
  {
    PassivityBasedGains<T, 2> g;
    g.Lambda_per_s(1) = T(0);
    expect_rejected(PassivityBasedController<Arm>(arm, d, g, T(1e-3)), ConfigError::kNotPositive,
                    "gains.Lambda_per_s");
    g = {};
    g.Kv_motor_Nms_per_rad(0) = std::numeric_limits<T>::quiet_NaN();
    expect_rejected(PassivityBasedController<Arm>(arm, d, g, T(1e-3)), ConfigError::kNonFinite,
                    "gains.Kv_motor_Nms_per_rad");
    Arm bad = arm;
    bad.motor_inertia_kgm2(0) = T(-1);
    expect_rejected(PassivityBasedController<Arm>(bad, d, {}, T(1e-3)), ConfigError::kNotPositive,
                    "model.motor_inertia_kgm2");
  }
  {
    TorqueFeedbackGains<T, 2> g;
    g.inertia_ratio(1) = T(1.5);  // a torque loop that makes the rotor heavier: refused
    expect_rejected(TorqueFeedbackController<Arm>(arm, d, g, T(1e-3)), ConfigError::kOutOfRange,
                    "gains.inertia_ratio");
    g.inertia_ratio(1) = T(0);
    expect_rejected(TorqueFeedbackController<Arm>(arm, d, g, T(1e-3)), ConfigError::kOutOfRange,
                    "gains.inertia_ratio");
    g = {};
    g.Kd_Nms_per_rad(0) = T(0);
    expect_rejected(TorqueFeedbackController<Arm>(arm, d, g, T(1e-3)), ConfigError::kNotPositive,
                    "gains.Kd_Nms_per_rad");
    g = {};
    g.offset_gain_per_s(1) = T(-1);
    expect_rejected(TorqueFeedbackController<Arm>(arm, d, g, T(1e-3)), ConfigError::kOutOfRange,
                    "gains.offset_gain_per_s");
    g = {};
    g.link_damping_s(0) = std::numeric_limits<T>::quiet_NaN();
    expect_rejected(TorqueFeedbackController<Arm>(arm, d, g, T(1e-3)), ConfigError::kNonFinite,
                    "gains.link_damping_s");
    g = {};
    g.inertia_ratio.setOnes();  // allowed: no torque loop, a motor PD on the same reference
    EXPECT_TRUE(TorqueFeedbackController<Arm>(arm, d, g, T(1e-3)).config_status().ok());
  }
  {
    using G = AdaptivePassivityGains<T, 2, Arm::kParams>;
    using C = AdaptivePassivityController<Arm>;
    G g;
    g.spring_share(1) = T(1);  // all of the spring into the lead: no stiffness left
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kOutOfRange, "gains.spring_share");
    g = {};
    g.cross_lead = T(1);  // the lead's energy would not bound its cross term
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kOutOfRange, "gains.cross_lead");
    g = {};
    g.cross_position_per_s = T(9);  // eps_v b = 8 < eps_c: e' undamped in V'
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kOutOfRange, "gains.cross_position_per_s");
    g = {};
    g.adaptation_gain(3) = T(-1);
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kOutOfRange, "gains.adaptation_gain");
    g = {};
    g.estimate_filter_rad_s = std::numeric_limits<T>::infinity();
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kNonFinite, "gains.estimate_filter_rad_s");
    g = {};
    g.theta_max.setZero();
    g.theta_hat0(0) = T(1);  // outside the projection's box
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kOutOfRange, "gains.theta_min");
    g = {};
    g.theta_hat0(2) = std::numeric_limits<T>::quiet_NaN();
    expect_rejected(C(arm, d, g, T(1e-3)), ConfigError::kNonFinite, "gains.theta_hat0");
  }
  EXPECT_TRUE(PassivityBasedController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
  EXPECT_TRUE(TorqueFeedbackController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
  EXPECT_TRUE(AdaptivePassivityController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
  EXPECT_TRUE(RigidComputedTorqueController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
  EXPECT_TRUE(MotorPdGravityController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
  EXPECT_TRUE(SingularPerturbationController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
  EXPECT_TRUE(FeedbackLinearizationController<Arm>(arm, d, {}, T(1e-3)).config_status().ok());
}

TEST(BaselineConfig, InvalidGainsAreReportedWithTheFieldAndCommandNothing) {
  check_invalid_gains<double>();
  check_invalid_gains<float>();
}

template <class C>
void expect_non_finite_rejected(C c) {
  using T = typename C::T;
  const auto good = some_measurement<T, C::N>();
  const auto first = c.step(good, T(0.25));
  ASSERT_EQ(first.fault, StepFault::kNone);
  ASSERT_FALSE(first.tau_Nm.isZero());
  const auto before = c.last().tau_Nm;
  for (int field = 0; field < 5; ++field) {
    auto y = good;
    T t = T(0.5);
    const T nan = std::numeric_limits<T>::quiet_NaN();
    if (field == 0) y.ql_rad(0) = nan;
    if (field == 1) y.dql_rad_s(0) = std::numeric_limits<T>::infinity();
    if (field == 2) y.qm_rad(C::N - 1) = nan;
    if (field == 3) y.dqm_rad_s(0) = nan;
    if (field == 4) t = nan;
    const auto cmd = c.step(y, t);
    EXPECT_EQ(cmd.fault, StepFault::kNonFiniteMeasurement) << field;
    EXPECT_TRUE(cmd.tau_Nm.isZero());
    EXPECT_EQ(c.last().tau_Nm, before);
  }
}

template <class Arm>
void check_non_finite(const Arm& arm, const DesiredTrajectory<typename Arm::Scalar, Arm::kDof>& d) {
  using T = typename Arm::Scalar;
  expect_non_finite_rejected(RigidComputedTorqueController<Arm>(arm, d, {}, T(1e-3)));
  expect_non_finite_rejected(MotorPdGravityController<Arm>(arm, d, {}, T(1e-3)));
  expect_non_finite_rejected(SingularPerturbationController<Arm>(arm, d, {}, T(1e-3)));
  expect_non_finite_rejected(FeedbackLinearizationController<Arm>(arm, d, {}, T(1e-3)));
  expect_non_finite_rejected(PassivityBasedController<Arm>(arm, d, {}, T(1e-3)));
  expect_non_finite_rejected(TorqueFeedbackController<Arm>(arm, d, {}, T(1e-3)));
  expect_non_finite_rejected(AdaptivePassivityController<Arm>(arm, d, {}, T(1e-3)));
}

template <class T>
DesiredTrajectory<T, 1> one_link_sinusoid() {
  DesiredTrajectory<T, 1> d;
  d.sinusoid.offset_rad << T(0.8);
  d.sinusoid.amplitude_rad << T(0.5);
  return d;
}

TEST(BaselineConfig, NonFiniteMeasurementsCommandZeroAndLeaveTheLastEvaluation) {
  check_non_finite(arm2<double>(), paper_trajectory<double>());
  check_non_finite(arm2<float>(), paper_trajectory<float>());
  check_non_finite(OneLinkArm<double>::from_physical({}), one_link_sinusoid<double>());
  check_non_finite(OneLinkArm<float>::from_physical({}), one_link_sinusoid<float>());
}

template <class C>
std::size_t allocations_in_steps(C c, int steps) {
  using T = typename C::T;
  auto y = some_measurement<T, C::N>();
  fj::test::NoHeapScope scope;
  for (int i = 0; i < steps; ++i) {
    const auto cmd = c.step(y, static_cast<T>(i) * T(1e-3));
    y.dqm_rad_s += T(1e-5) * cmd.tau_Nm;
  }
  return scope.allocations();
}

template <class Arm>
void check_no_heap(const Arm& arm, const DesiredTrajectory<typename Arm::Scalar, Arm::kDof>& d) {
  using T = typename Arm::Scalar;
  EXPECT_EQ(allocations_in_steps(RigidComputedTorqueController<Arm>(arm, d, {}, T(1e-3)), 300), 0u);
  EXPECT_EQ(allocations_in_steps(MotorPdGravityController<Arm>(arm, d, {}, T(1e-3)), 300), 0u);
  EXPECT_EQ(allocations_in_steps(SingularPerturbationController<Arm>(arm, d, {}, T(1e-3)), 300),
            0u);
  EXPECT_EQ(allocations_in_steps(FeedbackLinearizationController<Arm>(arm, d, {}, T(1e-3)), 300),
            0u);
  EXPECT_EQ(allocations_in_steps(PassivityBasedController<Arm>(arm, d, {}, T(1e-3)), 300), 0u);
  EXPECT_EQ(allocations_in_steps(TorqueFeedbackController<Arm>(arm, d, {}, T(1e-3)), 300), 0u);
  EXPECT_EQ(allocations_in_steps(AdaptivePassivityController<Arm>(arm, d, {}, T(1e-3)), 300), 0u);
}

TEST(BaselineNoHeap, StepNeverAllocatesOnEitherModelInEitherScalar) {
  check_no_heap(arm2<double>(), paper_trajectory<double>());
  check_no_heap(arm2<float>(), paper_trajectory<float>());
  check_no_heap(OneLinkArm<double>::from_physical({}), one_link_sinusoid<double>());
  check_no_heap(OneLinkArm<float>::from_physical({}), one_link_sinusoid<float>());
}

}  // namespace
}  // namespace fj
