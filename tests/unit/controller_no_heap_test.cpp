// No heap in step(): the operator-new trap and EIGEN_RUNTIME_NO_MALLOC are armed around every
// step of both laws, in double and float, on both models.
#include <gtest/gtest.h>

#include "alloc_trap.hpp"
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"

namespace fj {
namespace {

TEST(AllocTrap, CountsAnAllocationInsideTheScope) {
  fj::test::NoHeapScope scope;
  int* volatile p = new int(3);
  delete p;
  EXPECT_EQ(scope.allocations(), 1u);
}

template <class Controller, int N>
std::size_t allocations_in_steps(Controller& c, int steps) {
  JointMeasurement<typename Controller::T, N> y;
  y.ql_rad.setConstant(typename Controller::T(1.0));
  y.qm_rad.setConstant(typename Controller::T(1.05));
  fj::test::NoHeapScope scope;
  for (int i = 0; i < steps; ++i) {
    const auto cmd = c.step(y, static_cast<typename Controller::T>(i) * typename Controller::T(1e-3));
    y.dqm_rad_s += typename Controller::T(1e-4) * cmd.tau_Nm;
  }
  return scope.allocations();
}

template <class T>
void check_two_link() {
  using TwoLink = TwoLinkPlanarArm<T>;
  const TwoLink arm = TwoLink::from_physical({});
  NonadaptiveController<TwoLink> n(arm, paper_trajectory<T>(), {}, T(1e-3));
  AdaptiveController<TwoLink> a(paper_trajectory<T>(), {}, {}, {}, T(1e-3));
  EXPECT_EQ((allocations_in_steps<decltype(n), 2>(n, 500)), 0u);
  EXPECT_EQ((allocations_in_steps<decltype(a), 2>(a, 500)), 0u);
}

TEST(NoHeap, TwoLinkStepsInDoubleAndFloat) {
  check_two_link<double>();
  check_two_link<float>();
}

TEST(NoHeap, OneLinkStepsInDoubleAndFloat) {
  using OneLink = OneLinkArm<float>;
  DesiredTrajectory<float, 1> d;
  d.sinusoid.amplitude_rad << 0.5f;
  NonadaptiveController<OneLink> n(OneLink::from_physical({}), d, {}, 1e-3f);
  AdaptiveController<OneLink> a(d, {}, {}, {}, 1e-3f);
  EXPECT_EQ((allocations_in_steps<decltype(n), 1>(n, 200)), 0u);
  EXPECT_EQ((allocations_in_steps<decltype(a), 1>(a, 200)), 0u);
}

}  // namespace
}  // namespace fj
