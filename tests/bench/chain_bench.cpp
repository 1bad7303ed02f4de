// Serial arms from a URDF (issue 12, item 7): the generic model's plant and law costs for
// N = 2, 3 and 7 beside the hand-written two-link arm's. The two-link chain is the paper's arm
// built as a chain (tests/support/chain_cases.hpp; equal to TwoLinkPlanarArm to 1e-12), so
// BM_*<Chain2> against BM_*<TwoLinkPlanarArm> is the price of generality. Method as in
// plant_bench.cpp (derivative at a displaced state; RK4 steps of 0.1 ms) and controller_bench.cpp
// (one step per iteration at t = i * period, measurement off the reference, not fed back).
// Counter: heap allocations per call (must be 0).
#include <benchmark/benchmark.h>

#include "alloc_counter.hpp"
#include "chain_cases.hpp"
#include "fj/sim/plant.hpp"

namespace fj::bench {
namespace {

constexpr double kPlantStep_s = 1e-4;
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

template <class Model>
void BM_ArmPlantDerivative(benchmark::State& state) {
  const sim::Plant<Model> plant(arm<Model>(), sim::PlantOptions<double, Model::kDof>{});
  typename sim::Plant<Model>::State x;
  x.ql_rad.setConstant(0.3);
  x.qm_rad.setConstant(0.31);
  x.dql_rad_s.setConstant(0.5);
  const Vec<double, Model::kDof> tau_Nm = Vec<double, Model::kDof>::Constant(1.0);
  fj::test::NoHeapScope heap;
  for (auto _ : state) {
    benchmark::DoNotOptimize(x);
    const auto d = plant.derivative(x, tau_Nm);
    benchmark::DoNotOptimize(d);
  }
  report_allocations(state, "allocs_per_call", heap.allocations());
}

template <class Model>
void BM_ArmPlantRk4Step(benchmark::State& state) {
  const sim::Plant<Model> plant(arm<Model>(), sim::PlantOptions<double, Model::kDof>{});
  typename sim::Plant<Model>::State x;
  x.ql_rad.setConstant(0.3);
  x.qm_rad.setConstant(0.31);
  const Vec<double, Model::kDof> tau_Nm = Vec<double, Model::kDof>::Zero();
  fj::test::NoHeapScope heap;
  for (auto _ : state) {
    x = plant.step(x, tau_Nm, kPlantStep_s);
    benchmark::DoNotOptimize(x);
  }
  report_allocations(state, "allocs_per_call", heap.allocations());
  if (!x.finite()) state.SkipWithError("plant state became non-finite");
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
  std::size_t i = 0;
  std::size_t faults = 0;
  fj::test::NoHeapScope heap;
  for (auto _ : state) {
    const auto cmd = c.step(y, static_cast<T>(static_cast<double>(i % 1000) * kPeriod_s));
    benchmark::DoNotOptimize(cmd);
    faults += cmd.fault == StepFault::kNone ? 0u : 1u;
    ++i;
  }
  report_allocations(state, "allocs_per_call", heap.allocations());
  state.counters["fault_fraction"] =
      benchmark::Counter(static_cast<double>(faults), benchmark::Counter::kAvgIterations);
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

BENCHMARK(BM_ArmPlantDerivative<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_ArmPlantDerivative<Chain<2>>);
BENCHMARK(BM_ArmPlantDerivative<Chain<3>>);
BENCHMARK(BM_ArmPlantDerivative<Chain<7>>);
BENCHMARK(BM_ArmPlantRk4Step<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_ArmPlantRk4Step<Chain<2>>);
BENCHMARK(BM_ArmPlantRk4Step<Chain<3>>);
BENCHMARK(BM_ArmPlantRk4Step<Chain<7>>);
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

}  // namespace
}  // namespace fj::bench
