// Plant cost (host side, double): the derivative x' = f(x, tau) and one classic RK4 step (four
// derivatives), 1-link and 2-link, and the serial chains of 2, 3 and 7 joints.
// Method: the step benchmark integrates the
// unforced arm from a displaced state (h = 0.1 ms, the scenarios' plant step), so the state
// moves and the inertia solve sees changing matrices; the derivative benchmark evaluates at that
// same initial state. Counter: heap allocations per call (must be 0).
#include <benchmark/benchmark.h>

#include "alloc_counter.hpp"
#include "chain_cases.hpp"
#include "fj/model/one_link_arm.hpp"
#include "fj/model/two_link_planar_arm.hpp"
#include "fj/sim/plant.hpp"

namespace fj::bench {
namespace {

constexpr double kPlantStep_s = 1e-4;

template <class Model>
Model model();
template <>
TwoLinkPlanarArm<double> model() { return TwoLinkPlanarArm<double>::from_physical(TwoLinkPhysicalParams<double>()); }
template <>
OneLinkArm<double> model() { return OneLinkArm<double>::from_physical(OneLinkPhysicalParams<double>()); }
// Serial chains from chain_cases.hpp: the paper's arm as a chain (2), three_joint (3), iiwa14 (7).
template <>
SerialChain<double, 2> model() { return test::elastic_arm<double, 2>(); }
template <>
SerialChain<double, 3> model() { return test::elastic_arm<double, 3>(); }
template <>
SerialChain<double, 7> model() { return test::elastic_arm<double, 7>(); }

template <class Model>
sim::Plant<Model> make_plant() {
  const sim::PlantOptions<double, Model::kDof> options;
  return sim::Plant<Model>(model<Model>(), options);
}

template <class Model>
typename sim::Plant<Model>::State displaced_state() {
  typename sim::Plant<Model>::State x;
  x.ql_rad.setConstant(1.1);
  x.qm_rad.setConstant(1.2);
  return x;
}

template <class Model>
void BM_PlantDerivative(benchmark::State& state) {
  const auto plant = make_plant<Model>();
  const auto x = displaced_state<Model>();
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
void BM_PlantRk4Step(benchmark::State& state) {
  const auto plant = make_plant<Model>();
  auto x = displaced_state<Model>();
  const Vec<double, Model::kDof> tau_Nm = Vec<double, Model::kDof>::Zero();
  fj::test::NoHeapScope heap;
  for (auto _ : state) {
    x = plant.step(x, tau_Nm, kPlantStep_s);
    benchmark::DoNotOptimize(x);
  }
  report_allocations(state, "allocs_per_call", heap.allocations());
  if (!x.finite()) state.SkipWithError("plant state became non-finite");
}

BENCHMARK(BM_PlantDerivative<OneLinkArm<double>>);
BENCHMARK(BM_PlantDerivative<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_PlantRk4Step<OneLinkArm<double>>);
BENCHMARK(BM_PlantRk4Step<TwoLinkPlanarArm<double>>);
BENCHMARK(BM_PlantDerivative<SerialChain<double, 2>>);
BENCHMARK(BM_PlantDerivative<SerialChain<double, 3>>);
BENCHMARK(BM_PlantDerivative<SerialChain<double, 7>>);
BENCHMARK(BM_PlantRk4Step<SerialChain<double, 2>>);
BENCHMARK(BM_PlantRk4Step<SerialChain<double, 3>>);
BENCHMARK(BM_PlantRk4Step<SerialChain<double, 7>>);

}  // namespace
}  // namespace fj::bench
