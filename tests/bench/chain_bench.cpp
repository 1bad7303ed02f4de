// Serial arms from a URDF: the laws' step costs on the generic model for
// N = 2, 3 and 7 beside the hand-written two-link arm's (the plant's are in plant_bench.cpp).
// The two-link chain is the paper's arm built as a chain (tests/support/chain_cases.hpp; equal
// to TwoLinkPlanarArm to 1e-12), so BM_*<Chain<2>> against BM_*<TwoLinkPlanarArm> is the price
// of generality. Method: law_steps.hpp's loop, on a measurement 1e-3 rad off the reference at
// 0.5 s, moving with it.
#include <benchmark/benchmark.h>

#include "chain_cases.hpp"
#include "law_steps.hpp"

namespace fj::bench {
namespace {

constexpr double kPeriod_s = 1e-3;

template <int N>
using Chain = SerialChain<double, N>;

template <class Model>
Model arm() {
  if constexpr (std::is_same_v<Model, TwoLinkPlanarArm<double>>) {
    return TwoLinkPlanarArm<double>::from_physical({});
  } else {
    return test::elastic_arm<double, Model::kDof>();
  }
}

template <class Controller>
void run_steps(benchmark::State& state, Controller c) {
  using T = typename Controller::T;
  constexpr int N = Controller::N;
  JointMeasurement<T, N> y;
  const auto d = c.evaluate(y, T(0.5)).desired;
  y.ql_rad = d.q_rad + Vec<T, N>::Constant(T(1e-3));
  y.dql_rad_s = d.dq_rad_s;
  y.qm_rad = y.ql_rad + Vec<T, N>::Constant(T(0.01));
  y.dqm_rad_s = d.dq_rad_s;
  time_law_steps(state, c, y, kPeriod_s);
}

template <class Model>
void BM_ArmNonadaptiveStep(benchmark::State& state) {
  const Model m = arm<Model>();
  run_steps(state, NonadaptiveController<Model>(m, paper_trajectory<double>(), TrackingGains<double, 2>{},
                                                kPeriod_s));
}

template <class Model>
void BM_ArmAdaptiveStep(benchmark::State& state) {
  constexpr int N = Model::kDof;
  if constexpr (std::is_same_v<Model, TwoLinkPlanarArm<double>>) {
    const Model m = arm<Model>();
    InitialEstimates<double, N, Model::kParams> est;
    est.theta_hat = m.theta;
    est.J_hat = m.motor_inertia_kgm2;
    est.K_hat = m.stiffness_Nm_per_rad;
    run_steps(state, AdaptiveController<Model>(m, paper_trajectory<double>(), TrackingGains<double, N>{},
                                               AdaptationGains<double, N, Model::kParams>{}, est, kPeriod_s));
  } else {
    run_steps(state, test::make_chain_adaptive<double, N>(kPeriod_s));
  }
}

template <class Model>
void BM_ArmPassivityStep(benchmark::State& state) {
  constexpr int N = Model::kDof;
  if constexpr (std::is_same_v<Model, TwoLinkPlanarArm<double>>) {
    run_steps(state, PassivityBasedController<Model>(arm<Model>(), paper_trajectory<double>(),
                                                     PassivityBasedGains<double, N>{}, kPeriod_s));
  } else {
    run_steps(state, test::make_chain_passivity<double, N>(kPeriod_s));
  }
}

// adaptive_passivity from the true parameters, default gains (the chain default Gamma).
template <class Model>
void BM_ArmAdaptivePassivityStep(benchmark::State& state) {
  constexpr int N = Model::kDof;
  if constexpr (std::is_same_v<Model, TwoLinkPlanarArm<double>>) {
    const Model m = arm<Model>();
    AdaptivePassivityGains<double, N, Model::kParams> g;
    g.adaptation_gain = adaptive_passivity_default_gamma<Model>();
    g.theta_hat0 = m.theta;
    run_steps(state, AdaptivePassivityController<Model>(m, paper_trajectory<double>(), g, kPeriod_s));
  } else {
    run_steps(state, test::make_chain_adaptive_passivity<double, N>(kPeriod_s));
  }
}

BENCHMARK(BM_ArmNonadaptiveStep<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_ArmNonadaptiveStep<Chain<2>>);
BENCHMARK(BM_ArmAdaptiveStep<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_ArmAdaptiveStep<Chain<2>>);
BENCHMARK(BM_ArmAdaptiveStep<Chain<3>>);
BENCHMARK(BM_ArmAdaptiveStep<Chain<7>>);
BENCHMARK(BM_ArmPassivityStep<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_ArmPassivityStep<Chain<2>>);
BENCHMARK(BM_ArmPassivityStep<Chain<3>>);
BENCHMARK(BM_ArmPassivityStep<Chain<7>>);
BENCHMARK(BM_ArmAdaptivePassivityStep<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_ArmAdaptivePassivityStep<Chain<2>>);
BENCHMARK(BM_ArmAdaptivePassivityStep<Chain<3>>);
BENCHMARK(BM_ArmAdaptivePassivityStep<Chain<7>>);

}  // namespace
}  // namespace fj::bench
