// Controller step() cost: both laws, float and double, 1-link and 2-link.
// Method: law_steps.hpp's loop (the trajectory sample is part of step()), with a fixed
// measurement 0.05 rad off the trajectory's start.
#include <benchmark/benchmark.h>

#include "law_steps.hpp"
#include "fj/control/adaptive_controller.hpp"
#include "fj/control/nonadaptive_controller.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"

namespace fj::bench {
namespace {

constexpr double kPeriod_s = 1e-3;

template <class T, int N>
DesiredTrajectory<T, N> trajectory();

template <>
DesiredTrajectory<float, 2> trajectory<float, 2>() { return paper_trajectory<float>(); }
template <>
DesiredTrajectory<double, 2> trajectory<double, 2>() { return paper_trajectory<double>(); }

template <class T>
DesiredTrajectory<T, 1> one_link_trajectory() {
  DesiredTrajectory<T, 1> d;
  d.kind = TrajectoryKind::kSinusoid;
  d.sinusoid.offset_rad << T(0.5);
  d.sinusoid.amplitude_rad << T(-0.5);
  d.sinusoid.frequency_rad_s << T(1);
  d.sinusoid.phase_rad << T(0);
  return d;
}
template <>
DesiredTrajectory<float, 1> trajectory<float, 1>() { return one_link_trajectory<float>(); }
template <>
DesiredTrajectory<double, 1> trajectory<double, 1>() { return one_link_trajectory<double>(); }

template <class Model>
Model model();
template <>
TwoLinkPlanarArm<float> model() { return TwoLinkPlanarArm<float>::from_physical(TwoLinkPhysicalParams<float>()); }
template <>
TwoLinkPlanarArm<double> model() { return TwoLinkPlanarArm<double>::from_physical(TwoLinkPhysicalParams<double>()); }
template <>
OneLinkArm<float> model() { return OneLinkArm<float>::from_physical(OneLinkPhysicalParams<float>()); }
template <>
OneLinkArm<double> model() { return OneLinkArm<double>::from_physical(OneLinkPhysicalParams<double>()); }

// Gains are built in functions, not as `{}` member defaults (g++ 12 ICE, see the brief).
template <class Model>
NonadaptiveController<Model> make_nonadaptive() {
  using T = typename Model::Scalar;
  constexpr int N = Model::kDof;
  const TrackingGains<T, N> gains;
  return NonadaptiveController<Model>(model<Model>(), trajectory<T, N>(), gains, T(kPeriod_s));
}

template <class Model>
AdaptiveController<Model> make_adaptive() {
  using T = typename Model::Scalar;
  constexpr int N = Model::kDof;
  constexpr int P = Model::kParams;
  const TrackingGains<T, N> gains;
  const AdaptationGains<T, N, P> adaptation;
  const InitialEstimates<T, N, P> initial;
  return AdaptiveController<Model>(trajectory<T, N>(), gains, adaptation, initial, T(kPeriod_s));
}

template <class Controller, class Make>
void run_steps(benchmark::State& state, Make make) {
  using T = typename Controller::T;
  constexpr int N = Controller::N;
  Controller c = make();
  JointMeasurement<T, N> y;
  y.ql_rad = c.evaluate(y, T(0)).desired.q_rad + Vec<T, N>::Constant(T(0.05));
  y.qm_rad = y.ql_rad + Vec<T, N>::Constant(T(0.01));
  time_law_steps(state, c, y, kPeriod_s);
}

template <class Model>
void BM_NonadaptiveStep(benchmark::State& state) {
  run_steps<NonadaptiveController<Model>>(state, make_nonadaptive<Model>);
}
template <class Model>
void BM_AdaptiveStep(benchmark::State& state) {
  run_steps<AdaptiveController<Model>>(state, make_adaptive<Model>);
}

BENCHMARK(BM_NonadaptiveStep<OneLinkArm<float>>);
BENCHMARK(BM_NonadaptiveStep<OneLinkArm<double>>);
BENCHMARK(BM_NonadaptiveStep<TwoLinkPlanarArm<float>>);
BENCHMARK(BM_NonadaptiveStep<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_AdaptiveStep<OneLinkArm<float>>);
BENCHMARK(BM_AdaptiveStep<OneLinkArm<double>>);
BENCHMARK(BM_AdaptiveStep<TwoLinkPlanarArm<float>>);
BENCHMARK(BM_AdaptiveStep<TwoLinkPlanarArm<double>>);

}  // namespace
}  // namespace fj::bench
